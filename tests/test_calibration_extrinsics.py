"""Radar-camera extrinsics from synthetic corner-reflector correspondences."""

from __future__ import annotations

import json
import math

import cv2
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from metamoran.calib.camera import project_points
from metamoran.calib.extrinsics import (
    MeasurementNoise,
    ReflectorPairs,
    calibrate_extrinsics,
    radar_points_m,
    read_extrinsics_json,
    read_pairs_json,
    write_extrinsics_json,
)
from metamoran.errors import InputError

K = np.array([[1000.0, 0.0, 612.0], [0.0, 1000.0, 512.0], [0.0, 0.0, 1.0]])
DIST = np.array([-0.1, 0.02, 0.0, 0.0, 0.0])
WIDTH, HEIGHT = 1224, 1024
# CAPTURE_FORMAT.md's example mounting (camera 15 cm above the radar, looking along y),
# misaligned by (1, -2, 0.5) degrees and a few cm.
TRUE_R = Rotation.from_rotvec(np.radians([1.0, -2.0, 0.5])).as_matrix() @ np.array(
    [[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]]
)
TRUE_T_M = np.array([0.02, -0.01, 0.15])
NOISE = MeasurementNoise()  # 3 cm, 0.15 deg, 1 deg, 0.5 px, 1 cm height


def _undistort(uv):
    """Normalised camera coordinates of pixels, iterated to 1e-14."""
    criteria = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 100, 1e-14)
    return cv2.undistortPoints(uv.reshape(-1, 1, 2), K, DIST, R=np.eye(3), P=np.eye(3),
                               criteria=criteria).reshape(-1, 2)


def _scene(rng, *, n_inliers=10, n_outliers=2, with_heights=False):
    """Reflectors spread over the image at 1.5-20 m; noisy radar and pixel measurements.

    Outliers are wrong associations: the pixel of another object 40-150 px away, or a
    multipath radar return 1-2 m too far.
    """
    n = n_inliers + n_outliers
    uv = np.column_stack([rng.uniform(60, WIDTH - 60, n), rng.uniform(60, HEIGHT - 60, n)])
    rays = _undistort(uv)
    rays = np.column_stack([rays, np.ones(n)])
    rays /= np.linalg.norm(rays, axis=1, keepdims=True)
    depth_m = np.exp(rng.uniform(np.log(1.5), np.log(20.0), n))
    points_radar = (rays * depth_m[:, None]) @ TRUE_R.T + TRUE_T_M
    np.testing.assert_allclose(  # the scene is consistent with the camera model
        project_points((points_radar - TRUE_T_M) @ TRUE_R, K, DIST), uv, atol=1e-6
    )
    x, y, z = points_radar.T
    range_m = np.linalg.norm(points_radar, axis=1) + rng.normal(0, NOISE.range_m, n)
    azimuth = np.arctan2(x, y) + rng.normal(0, NOISE.azimuth_rad, n)
    elevation = np.arctan2(z, np.hypot(x, y)) + rng.normal(0, NOISE.elevation_rad, n)
    pixels = uv + rng.normal(0, NOISE.pixel_px, (n, 2))
    heights = z + rng.normal(0, NOISE.height_m, n) if with_heights else None
    for k in range(n_inliers, n):
        if k % 2 == 0:
            angle = rng.uniform(0, 2 * np.pi)
            pixels[k] += rng.uniform(40, 150) * np.array([np.cos(angle), np.sin(angle)])
        else:
            range_m[k] += rng.uniform(1.0, 2.0)
    return ReflectorPairs(range_m, azimuth, elevation, pixels, heights)


def _errors(calibration):
    rotation_error = Rotation.from_matrix(calibration.rotation @ TRUE_R.T).as_rotvec()
    return np.degrees(rotation_error), calibration.translation_m - TRUE_T_M


@pytest.fixture(scope="module")
def runs_with_heights():
    results = []
    for seed in range(6):
        pairs = _scene(np.random.default_rng(seed), with_heights=True)
        results.append(calibrate_extrinsics(pairs, K, DIST, noise=NOISE))
    return results


def test_with_measured_heights_meets_0p2deg_2cm(runs_with_heights):
    # 10 reflectors + 2 outliers, 6 independent scenes: every true pair kept, the wrong
    # pixel association (index 10) always rejected, median errors below 0.2 deg and 2 cm,
    # every error within 3.5 sigma of the reported uncertainty. The multipath outlier
    # (index 11, range 1-2 m long) moves its projection by only the parallax of the 15 cm
    # baseline, mostly vertically where the elevation noise is large: it is rejected
    # when that shows and harmless when it does not.
    rotation_deg, translation_cm = [], []
    for calibration in runs_with_heights:
        assert set(range(10)) <= set(calibration.inliers) and 10 not in calibration.inliers
        rotation_error, translation_error = _errors(calibration)
        rotation_deg.append(np.linalg.norm(rotation_error))
        translation_cm.append(100 * np.linalg.norm(translation_error))
        assert np.all(np.abs(rotation_error) < 3.5 * calibration.rotation_std_deg)
        assert np.all(np.abs(translation_error) < 3.5 * calibration.translation_std_m)
        assert 0.5 < calibration.rms_whitened < 1.5
    assert np.median(rotation_deg) < 0.2
    assert np.median(translation_cm) < 2.0


def test_radar_elevation_alone_is_consistent_with_its_bound():
    # Without measured heights the 1 deg elevation sets pitch and the vertical offset:
    # the estimate is as good as the Cramer-Rao bound says, which is several tenths of a
    # degree with 10 reflectors (see docs/calibration.md).
    normalised = []
    for seed in range(4):
        pairs = _scene(np.random.default_rng(100 + seed), n_outliers=1)
        calibration = calibrate_extrinsics(pairs, K, DIST, noise=NOISE)
        assert set(calibration.inliers) >= set(range(9))
        assert 10 not in calibration.inliers
        rotation_error, translation_error = _errors(calibration)
        normalised.extend(rotation_error / calibration.rotation_std_deg)
        normalised.extend(translation_error / calibration.translation_std_m)
        assert calibration.rotation_std_deg[0] > 0.2  # pitch: elevation-limited
        assert calibration.rotation_std_deg[2] < calibration.rotation_std_deg[0]
    # the reported sigmas are honest: normalised errors have RMS ~ 1
    assert 0.4 < np.sqrt(np.mean(np.square(normalised))) < 1.8


def test_noise_free_is_exact():
    rng = np.random.default_rng(3)
    uv = np.column_stack([rng.uniform(60, WIDTH - 60, 8), rng.uniform(60, HEIGHT - 60, 8)])
    rays = np.column_stack([_undistort(uv),
                            np.ones(8)])
    points = (rays / np.linalg.norm(rays, axis=1, keepdims=True) * rng.uniform(2, 10, (8, 1)))
    points_radar = points @ TRUE_R.T + TRUE_T_M
    x, y, z = points_radar.T
    pairs = ReflectorPairs(np.linalg.norm(points_radar, axis=1), np.arctan2(x, y),
                           np.arctan2(z, np.hypot(x, y)), uv)
    calibration = calibrate_extrinsics(pairs, K, DIST)
    rotation_error, translation_error = _errors(calibration)
    assert np.abs(rotation_error).max() < 1e-5 and np.abs(translation_error).max() < 1e-6
    np.testing.assert_allclose(radar_points_m(pairs.range_m, pairs.azimuth_rad,
                                              pairs.elevation_rad), points_radar, atol=1e-12)


def test_too_few_pairs():
    pairs = _scene(np.random.default_rng(0), n_inliers=3, n_outliers=0)
    with pytest.raises(InputError, match="reflector pairs"):
        calibrate_extrinsics(pairs, K, DIST)


def test_pixels_outside_the_image_are_refused_by_pair():
    pairs = _scene(np.random.default_rng(0))
    calibrate_extrinsics(pairs, K, DIST, image_size=(1224, 1024))  # all inside
    outside = (pairs.pixel_uv > [639.5, 479.5]).any(axis=1)
    first = int(np.flatnonzero(outside)[0])
    u, v = pairs.pixel_uv[first]
    with pytest.raises(InputError) as error:
        calibrate_extrinsics(pairs, K, DIST, image_size=(640, 480))
    assert str(error.value).startswith(
        f"pairs[{first}].pixel_uv (expected a pixel of the camera's 640x480 image "
        f"(u -0.5..639.5, v -0.5..479.5; is camera.json this camera's?), found "
        f"[{u:g}, {v:g}] ({int(outside.sum())} of {len(pairs)} pairs outside))")


@pytest.mark.parametrize("doc, says", [
    ([{"range_m": 3.0}], 'document (expected an object {"pairs": [...]}, found array '
                         '[{"range_m": 3.0}])'),
    ({"reflectors": []}, "pairs (expected present, found missing)"),
    ({"pairs": "none"}, "pairs (expected an array of reflector objects, found string 'none')"),
])
def test_pairs_json_of_another_shape_says_what_it_found(tmp_path, doc, says):
    path = tmp_path / "PAIRS.json"
    path.write_text(json.dumps(doc))
    with pytest.raises(InputError) as error:
        read_pairs_json(path)
    assert str(error.value) == f"{path}: {says}"


def test_pairs_json_and_extrinsics_json(tmp_path, runs_with_heights):
    pairs = _scene(np.random.default_rng(0), with_heights=True)
    doc = {"pairs": [
        {"range_m": float(r), "azimuth_deg": math.degrees(a), "elevation_deg": math.degrees(e),
         "pixel_uv": [float(u), float(v)], "height_m": float(h)}
        for r, a, e, (u, v), h in zip(pairs.range_m, pairs.azimuth_rad, pairs.elevation_rad,
                                      pairs.pixel_uv, pairs.height_m, strict=True)
    ]}
    doc["pairs"][3].pop("height_m")
    path = tmp_path / "PAIRS.json"
    path.write_text(json.dumps(doc))
    back = read_pairs_json(path)
    np.testing.assert_allclose(back.azimuth_rad, pairs.azimuth_rad, rtol=1e-12)
    assert np.isnan(back.height_m[3]) and np.isfinite(back.height_m[4])
    out = write_extrinsics_json(tmp_path / "extrinsics.json", runs_with_heights[0])
    written = json.loads(out.read_text())
    assert {"R", "t_m", "rms_px", "inliers"} <= set(written)
    extrinsics = read_extrinsics_json(out)
    np.testing.assert_allclose(extrinsics.rotation, runs_with_heights[0].rotation)
    doc["pairs"][2]["pixel_uv"] = [1.0]
    path.write_text(json.dumps(doc))
    with pytest.raises(InputError, match=r"pairs\[2\]\.pixel_uv \(expected \[u, v\], found "
                       r"array \[1\.0\]\)"):
        read_pairs_json(path)
    doc["pairs"][1]["range_m"] = "12"  # a string is shown as it is in the file
    path.write_text(json.dumps(doc))
    with pytest.raises(InputError, match=r"pairs\[1\]\.range_m \(expected number, found "
                       r"string '12'\)"):
        read_pairs_json(path)
