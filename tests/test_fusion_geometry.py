"""Pixel -> radar geometry, spans, the elevation-0 row, contour robustness."""

from __future__ import annotations

import numpy as np

from metamoran.fusion.contour import extract_contour
from metamoran.fusion.geometry import (
    angular_span,
    azimuth_elevation,
    elevation_zero_rows,
    pixels_to_radar_points,
)
from metamoran.types import CameraModel, Extrinsics

CAMERA = CameraModel(K=np.array([[700.0, 0, 319.5], [0, 700.0, 255.5], [0, 0, 1]]),
                     dist=np.array([-0.05, 0.01, 0.0, 0.0, 0.0]), width=640, height=512)
ROTATION = np.array([[1.0, 0, 0], [0, 0, 1], [0, -1, 0]])
EXTRINSICS = Extrinsics(ROTATION, np.array([0.0, 0.0, 0.15]))


def _project(points_radar_m: np.ndarray) -> np.ndarray:
    import cv2

    cam = EXTRINSICS.radar_to_camera(points_radar_m)
    uv, _ = cv2.projectPoints(cam, np.zeros(3), np.zeros(3), CAMERA.K, CAMERA.dist)
    return uv.reshape(-1, 2), cam[:, 2]


def test_pixel_to_radar_round_trip_with_distortion():
    points = np.array([[3.0, 20.0, -0.5], [-6.0, 35.0, 1.0], [0.2, 4.0, 0.0]])
    uv, depth_z = _project(points)
    back = pixels_to_radar_points(uv, depth_z, CAMERA, EXTRINSICS)
    np.testing.assert_allclose(back, points, atol=1e-6)


def test_span_uses_parallax():
    """A 15 cm sideways camera offset shifts a 3 m object's span by ~2.9 degrees."""
    shifted = Extrinsics(ROTATION, np.array([0.15, 0.0, 0.0]))
    mask = np.zeros((512, 640), bool)
    mask[200:300, 300:340] = True
    depth = np.full(mask.shape, 3.0)
    centred = angular_span(mask, depth, CAMERA, EXTRINSICS)
    offset = angular_span(mask, depth, CAMERA, shifted)
    shift_deg = np.degrees(centred.centre_rad - offset.centre_rad)
    assert 2.7 <= abs(shift_deg) <= 3.0


def test_elevation_zero_row_is_not_the_centre_row():
    """Camera 15 cm above the radar: at 5 m, radar elevation 0 is ~21 px below centre."""
    mask = np.zeros((512, 640), bool)
    mask[150:400, 310:330] = True
    depth = np.full(mask.shape, 5.0)
    rows = elevation_zero_rows(mask, depth, CAMERA, EXTRINSICS)
    best_row = rows[320][0][0]
    assert 270 <= best_row <= 282  # 255.5 + 700 * 0.15 / 5 = 276.5
    point = pixels_to_radar_points(np.array([[320, best_row]]), np.array([5.0]), CAMERA,
                                   EXTRINSICS)
    assert abs(np.degrees(azimuth_elevation(point)[1][0])) < 0.1


def test_contour_reference_is_robust_to_smeared_edges():
    """Edge columns smeared onto a 60 m background must not pull the reference."""
    mask = np.zeros((512, 640), bool)
    mask[240:300, 250:390] = True
    depth = np.full(mask.shape, 30.0)
    depth[:, 250:256] = 60.0  # smeared edge
    depth[:, 384:390] = 8.0  # smeared toward a foreground object
    rng = np.random.default_rng(0)
    depth = depth * (1 + 0.01 * rng.standard_normal(depth.shape))
    contour = extract_contour(mask, depth, CAMERA, EXTRINSICS, label="car")
    assert abs(contour.reference_range_m - 30.0) < 0.3
    assert not contour.inlier[np.linalg.norm(contour.points_m, axis=1) < 10].any()


def _sign_plate_with_smeared_edges(*, background_m: float = 40.0, plate_m: float = 6.4):
    """A flat plate above radar elevation 0 (its bottom row is the row nearest it) in a
    monocular depth map blurred across its boundary (Gaussian, sigma 3 px), as a
    monocular network blurs depth discontinuities."""
    from scipy.ndimage import gaussian_filter

    mask = np.zeros((512, 640), bool)
    mask[150:261, 290:351] = True
    depth = gaussian_filter(np.where(mask, plate_m, background_m), sigma=3.0)
    return mask, depth


def test_contour_reads_the_mask_interior_not_its_smeared_boundary():
    """The band nearest elevation 0 lies on the plate's bottom edge; reading it (the
    paper's literal row, no edge margin) puts most contour points one class extent behind
    the reference: the d* bias of a sign. The nearest-surface reading and the edge margin
    each avoid it."""
    mask, depth = _sign_plate_with_smeared_edges()
    plate_range_m = float(np.linalg.norm(pixels_to_radar_points(
        np.array([[320.0, 250.0]]), np.array([6.4]), CAMERA, EXTRINSICS)))
    for options in ({}, {"rows": "elevation_zero"}):
        contour = extract_contour(mask, depth, CAMERA, EXTRINSICS, label="stop sign",
                                  **options)
        assert abs(contour.reference_range_m - plate_range_m) < 0.05
        assert np.all(np.abs(contour.offsets_m[contour.inlier]) < 0.1)
        assert np.all(contour.rows < 261)
    edge = extract_contour(mask, depth, CAMERA, EXTRINSICS, label="stop sign",
                           rows="elevation_zero", edge_margin_px=0)
    assert np.median(np.abs(edge.offsets_m[edge.inlier])) > 0.3 or \
        abs(edge.reference_range_m - plate_range_m) > 0.3


def test_contour_is_the_nearest_surface_over_all_heights():
    """A car-like profile: body (front face at 20 m) below radar elevation 0, cabin 1 m
    behind it above. The radar's elevation-0 channels see both heights, and depth is the
    nearest surface, so the contour reads the body, not the elevation-0 row's cabin."""
    mask = np.zeros((512, 640), bool)
    mask[230:300, 200:440] = True
    depth = np.where(np.arange(512)[:, None] < 268, 21.0, 20.0) * np.ones((1, 640))
    # camera 15 cm above the radar: elevation 0 at 20 m is row 255.5 + 700 * 0.15 / 20
    nearest = extract_contour(mask, depth, CAMERA, EXTRINSICS, label="car")
    literal = extract_contour(mask, depth, CAMERA, EXTRINSICS, label="car",
                              rows="elevation_zero")
    body_range_m = np.linalg.norm(pixels_to_radar_points(
        np.column_stack([nearest.columns, nearest.rows]).astype(float),
        np.full(nearest.columns.size, 20.0), CAMERA, EXTRINSICS), axis=1)
    assert np.all(nearest.rows >= 268)  # body rows
    np.testing.assert_allclose(nearest.range_m, body_range_m, atol=0.01)
    assert literal.reference_range_m > nearest.reference_range_m + 0.8
