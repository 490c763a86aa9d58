"""Camera intrinsics from checkerboards rendered at known intrinsics and distortion."""

from __future__ import annotations

import json

import cv2
import numpy as np
import pytest

from metamoran.calib.camera import (
    CameraCalibration,
    board_points_m,
    calibrate_camera,
    find_board_corners,
    project_points,
    read_camera_json,
    write_camera_json,
)
from metamoran.errors import InputError

WIDTH, HEIGHT = 640, 480
TRUE_K = np.array([[610.0, 0.0, 322.4], [0.0, 605.0, 238.7], [0.0, 0.0, 1.0]])
TRUE_DIST = np.array([-0.28, 0.09, 0.0012, -0.0008, -0.01])
BOARD = (9, 6)  # inner corners (cols, rows)
SQUARE_M = 0.03
SUPERSAMPLE = 6  # per axis, on pixels that straddle an edge


class _BoardRenderer:
    """Inverse-mapping renderer of a planar checkerboard through a distorted camera.

    Every pixel's ray is found by undistorting its centre (``cv2.undistortPoints``,
    iterated to 1e-14); the ray hits the board plane at a known pose; the board's
    albedo there is looked up. Pixels whose 3x3 neighbourhood is not uniform are
    re-sampled on a SUPERSAMPLE^2 sub-grid (rays interpolated to first order from the
    neighbouring centres) and averaged: area anti-aliasing where it matters.
    """

    def __init__(self, K, dist, width, height):
        self.width, self.height = width, height
        u, v = np.meshgrid(np.arange(width, dtype=float), np.arange(height, dtype=float))
        pixels = np.stack([u.ravel(), v.ravel()], axis=-1).reshape(-1, 1, 2)
        criteria = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 100, 1e-14)
        normalised = cv2.undistortPoints(
            pixels, K, dist, R=np.eye(3), P=np.eye(3), criteria=criteria
        ).reshape(height, width, 2)
        self.rays = np.concatenate([normalised, np.ones((height, width, 1))], axis=-1)
        self.d_du = np.gradient(normalised, axis=1)
        self.d_dv = np.gradient(normalised, axis=0)
        # the inverse map must be exact: project the rays back
        back = project_points(self.rays, K, dist)
        assert np.abs(back - np.stack([u, v], axis=-1)).max() < 1e-6

    @staticmethod
    def _albedo(rays, rotation, translation):
        """Board albedo (1 white, 0 black, 0.45 background) where ``rays`` hit the board."""
        normal = rotation[:, 2]
        distance = (normal @ translation) / (rays @ normal)
        board = (distance[..., None] * rays - translation) @ rotation  # board-frame points
        x, y = board[..., 0] / SQUARE_M, board[..., 1] / SQUARE_M
        cols, rows = BOARD
        checker = (np.floor(x) + np.floor(y)) % 2 != 0  # square (0,0) below-right of corner 0
        inside = (x >= -1) & (x < cols) & (y >= -1) & (y < rows)
        margin = (x >= -2) & (x < cols + 1) & (y >= -2) & (y < rows + 1)
        value = np.where(inside, checker.astype(float), np.where(margin, 1.0, 0.45))
        return np.where(distance > 0, value, 0.45)

    def render(self, rotation, translation, rng, *, noise_dn=1.5):
        coarse = self._albedo(self.rays, rotation, translation)
        neighbourhood_max = cv2.dilate(coarse.astype(np.float32), np.ones((3, 3)))
        neighbourhood_min = cv2.erode(coarse.astype(np.float32), np.ones((3, 3)))
        rows, cols = np.nonzero(neighbourhood_max != neighbourhood_min)
        offsets = (np.arange(SUPERSAMPLE) + 0.5) / SUPERSAMPLE - 0.5
        du, dv = np.meshgrid(offsets, offsets)
        centre = self.rays[rows, cols, :2][:, None, :]
        sub = (centre + du.reshape(1, -1, 1) * self.d_du[rows, cols][:, None, :]
               + dv.reshape(1, -1, 1) * self.d_dv[rows, cols][:, None, :])
        sub_rays = np.concatenate([sub, np.ones(sub.shape[:2] + (1,))], axis=-1)
        image = coarse.copy()
        image[rows, cols] = self._albedo(sub_rays, rotation, translation).mean(axis=1)
        image = 25.0 + 205.0 * image + rng.normal(0.0, noise_dn, image.shape)
        return np.clip(np.round(image), 0, 255).astype(np.uint8)


def _random_poses(n_views, rng):
    """Board poses (R, t) with the whole board plus its margin inside the image."""
    cols, rows = BOARD
    outline = np.array([[-2, -2, 0], [cols + 1, -2, 0], [-2, rows + 1, 0],
                        [cols + 1, rows + 1, 0]], dtype=float) * SQUARE_M
    centre = np.array([(cols - 1) / 2, (rows - 1) / 2, 0.0]) * SQUARE_M
    poses = []
    while len(poses) < n_views:
        angles = np.radians(rng.uniform([-40, -40, -25], [40, 40, 25]))
        rotation = cv2.Rodrigues(angles)[0]
        z_m = rng.uniform(0.45, 0.75)
        aim = np.array([rng.uniform(-0.25, 0.25) * z_m, rng.uniform(-0.18, 0.18) * z_m, z_m])
        translation = aim - rotation @ centre
        corners = project_points(outline @ rotation.T + translation, TRUE_K, TRUE_DIST)
        if (corners.min() > 5 and corners[:, 0].max() < WIDTH - 5
                and corners[:, 1].max() < HEIGHT - 5):
            poses.append((rotation, translation))
    return poses


@pytest.fixture(scope="module")
def board_views():
    rng = np.random.default_rng(11)
    renderer = _BoardRenderer(TRUE_K, TRUE_DIST, WIDTH, HEIGHT)
    poses = _random_poses(12, rng)
    return [renderer.render(r, t, rng) for r, t in poses], poses


def test_intrinsics_recovered_from_rendered_boards(board_views):
    images, _ = board_views
    calibration = calibrate_camera(images, board_size=BOARD, square_m=SQUARE_M)
    K = calibration.K
    assert (calibration.width, calibration.height) == (WIDTH, HEIGHT)
    assert abs(K[0, 0] / TRUE_K[0, 0] - 1) < 0.005
    assert abs(K[1, 1] / TRUE_K[1, 1] - 1) < 0.005
    assert abs(K[0, 2] / TRUE_K[0, 2] - 1) < 0.005
    assert abs(K[1, 2] / TRUE_K[1, 2] - 1) < 0.005
    assert calibration.rms_px < 0.3
    # the radial distortion profile is recovered over the radii the boards covered
    _, poses = board_views
    covered = np.concatenate([
        (board_points_m(BOARD, SQUARE_M) @ r.T + t) for r, t in poses
    ])
    radius = np.linspace(0, np.hypot(covered[:, 0] / covered[:, 2],
                                     covered[:, 1] / covered[:, 2]).max(), 50)

    def radial_scale(dist):
        k1, k2, _, _, k3 = dist
        return 1 + k1 * radius**2 + k2 * radius**4 + k3 * radius**6

    profile_error = radial_scale(calibration.dist) - radial_scale(TRUE_DIST)
    assert np.abs(profile_error).max() < 0.002


def test_detected_corners_match_projection(board_views):
    images, poses = board_views
    rotation, translation = poses[0]
    truth = project_points(board_points_m(BOARD, SQUARE_M) @ rotation.T + translation,
                           TRUE_K, TRUE_DIST)
    found = find_board_corners(images[0], BOARD)
    # OpenCV may start the ordering from either end of a 9 x 6 board
    error = min(np.abs(found - truth).max(), np.abs(found[::-1] - truth).max())
    assert error < 0.25


def test_board_not_found_names_the_image(tmp_path, board_views):
    images, _ = board_views
    blank = np.full((HEIGHT, WIDTH), 128, np.uint8)
    with pytest.raises(InputError, match=r"image\[2\]: checkerboard"):
        calibrate_camera([images[0], images[1], blank], board_size=BOARD, square_m=SQUARE_M)
    # files: the bad one first, so that no good view is searched before it fails
    path = tmp_path / "blank.png"
    cv2.imwrite(str(path), blank)
    good = []
    for i in range(2):
        good.append(tmp_path / f"view{i}.png")
        cv2.imwrite(str(good[-1]), images[i])
    with pytest.raises(InputError, match=f"{path}: checkerboard"):
        calibrate_camera([path, *good], board_size=BOARD, square_m=SQUARE_M)
    broken = tmp_path / "broken.png"
    broken.write_bytes(b"\x89PNG not really")
    with pytest.raises(InputError, match=f"{broken}: image"):
        calibrate_camera([broken, *good], board_size=BOARD, square_m=SQUARE_M)


def test_bad_arguments(board_views):
    images, _ = board_views
    with pytest.raises(InputError, match="number of board views"):
        calibrate_camera(images[:2], board_size=BOARD, square_m=SQUARE_M)
    for square_m in (0.0, float("nan"), float("inf")):
        with pytest.raises(InputError, match=r"^square_m \(expected a finite number > 0"):
            calibrate_camera(images, board_size=BOARD, square_m=square_m)
    with pytest.raises(InputError, match="image size"):
        calibrate_camera([images[0], images[1], images[2][:200]], board_size=BOARD,
                         square_m=SQUARE_M)


def test_a_view_given_twice_is_refused_before_any_board_is_searched(board_views, monkeypatch):
    import metamoran.calib.camera as camera

    images, _ = board_views

    def no_search(*args, **kwargs):
        raise AssertionError("a board was searched before the views were checked")

    monkeypatch.setattr(camera, "find_board_corners", no_search)
    with pytest.raises(InputError, match=r"^image\[3\]: board view \(expected each view once, "
                       r"found the same pixels as image\[1\]\)"):
        calibrate_camera([images[0], images[1], images[2], images[1].copy()],
                         board_size=BOARD, square_m=SQUARE_M)


def test_project_points_matches_opencv():
    rng = np.random.default_rng(3)
    points = rng.uniform([-1, -1, 2], [1, 1, 5], (50, 3))
    ours = project_points(points, TRUE_K, TRUE_DIST)
    theirs, _ = cv2.projectPoints(points, np.zeros(3), np.zeros(3), TRUE_K, TRUE_DIST)
    np.testing.assert_allclose(ours, theirs.reshape(-1, 2), atol=1e-9)


def test_camera_json_round_trip(tmp_path):
    calibration = CameraCalibration(K=TRUE_K, dist=TRUE_DIST, width=WIDTH, height=HEIGHT,
                                    rms_px=0.12)
    path = write_camera_json(tmp_path / "camera.json", calibration)
    doc = json.loads(path.read_text())
    assert set(doc) == {"K", "dist", "width", "height", "rms_px"}
    back = read_camera_json(path)
    np.testing.assert_array_equal(back.K, TRUE_K)
    np.testing.assert_array_equal(back.dist, TRUE_DIST)
    assert (back.width, back.height, back.rms_px) == (WIDTH, HEIGHT, 0.12)
    assert back.camera_model.K is back.K
    doc["K"] = [[1, 0], [0, 1]]
    path.write_text(json.dumps(doc))
    with pytest.raises(InputError, match=f"{path}: K"):
        read_camera_json(path)
