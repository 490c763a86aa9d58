"""``metamoran calibrate radar | camera | extrinsics`` end to end through the CLI."""

from __future__ import annotations

import json
import math

import cv2
import numpy as np
import pytest
import scipy.io

from metamoran.calib.camera import CameraCalibration, write_camera_json
from metamoran.cli.main import main
from metamoran.io.bundle import write_capture_bundle
from metamoran.io.capture import validate_json
from metamoran.io.radar_calibration import read_radar_calibration
from metamoran.radar.calibration import estimate_calibration
from test_calibration_camera import HEIGHT as CAM_HEIGHT
from test_calibration_camera import SQUARE_M, TRUE_DIST, TRUE_K, _BoardRenderer, _random_poses
from test_calibration_camera import WIDTH as CAM_WIDTH
from test_calibration_extrinsics import DIST as EXT_DIST
from test_calibration_extrinsics import TRUE_R, TRUE_T_M, _scene
from test_calibration_extrinsics import K as EXT_K
from test_calibration_radar import CAL_CONFIG, _mismatched


def _one_error_line(capsys, *needles):
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and err.startswith("metamoran: error: ")
    for needle in needles:
        assert needle in err
    return err


# --- radar ----------------------------------------------------------------------------------


def test_radar_from_ti_mat(shared_data_dir, tmp_path, capsys):
    mat = shared_data_dir / "ti-cascade-calibration" / "ti_calibrateResults_high.mat"
    out = tmp_path / "radar_calibration.json"
    assert main(["calibrate", "radar", str(mat), "--out", str(out)]) == 0
    captured = capsys.readouterr()
    assert "reference TX12/RX1" in captured.out
    # TI's own MIMO example file: most channels peaked away from the reflector
    assert captured.err.startswith("metamoran calibrate radar: warning: 117 of 192 channels "
                                   "peak more than 0.10 m from the reference (TX1/RX2, ")
    doc = json.loads(out.read_text())
    validate_json(doc, "radar_calibration", path=out)  # the I/O schema agrees
    ti = scipy.io.loadmat(mat, squeeze_me=True, struct_as_record=False)["calibResult"]
    np.testing.assert_array_equal(np.array(doc["range_bin"]), ti.RangeMat.astype(int) - 1)


def test_radar_from_ti_txbf_mat_has_every_channel_on_the_reflector(shared_data_dir, tmp_path,
                                                                    capsys):
    mat = shared_data_dir / "ti-cascade-calibration" / "ti_txbf_calibrateResults_high.mat"
    assert main(["calibrate", "radar", str(mat), "--out", str(tmp_path / "c.json")]) == 0
    captured = capsys.readouterr()
    assert "bin offsets -1..0" in captured.out and captured.err == ""


@pytest.fixture(scope="module")
def reflector_capture(tmp_path_factory):
    """An MMWCAS capture bundle (int16 ADC words) of a mismatched corner reflector at 5 m."""
    rng = np.random.default_rng(21)
    mismatch = {"amplitude": rng.uniform(0.5, 1.5, (12, 16)),
                "phase_rad": rng.uniform(-np.pi, np.pi, (12, 16)),
                "delay_bins": rng.uniform(-3, 3, (12, 16))}
    frames = np.stack([
        _mismatched(CAL_CONFIG, np.array([0.0, 5.0, 0.0]), mismatch, rng) for _ in range(2)
    ]) * 2000.0
    frames = np.round(frames.real) + 1j * np.round(frames.imag)
    root = tmp_path_factory.mktemp("reflector") / "capture"
    write_capture_bundle(root, config=CAL_CONFIG, frames=frames, frame_index=1)
    return root, frames


def test_radar_from_capture(reflector_capture, tmp_path, capsys):
    root, frames = reflector_capture
    out = tmp_path / "cal.json"
    assert main(["calibrate", "radar", str(root), "--out", str(out), "--frame", "0"]) == 0
    assert capsys.readouterr().err == ""  # delays of +-3 zero-padded bins: no warning
    calibration = read_radar_calibration(out)
    expected = estimate_calibration(frames[0].astype(np.complex64), CAL_CONFIG)
    np.testing.assert_array_equal(calibration.range_bin, expected.range_bin)
    np.testing.assert_allclose(calibration.peak_value, expected.peak_value, rtol=1e-5)
    assert calibration.n_samples == CAL_CONFIG.n_samples


def test_radar_errors_are_one_line(reflector_capture, tmp_path, capsys):
    root, _ = reflector_capture
    out = tmp_path / "cal.json"
    assert main(["calibrate", "radar", str(root), "--out", str(out), "--frame", "5"]) == 2
    _one_error_line(capsys, str(root), "--frame")
    assert main(["calibrate", "radar", str(root), "--out", str(out),
                 "--target-range-m", "1"]) == 2
    _one_error_line(capsys, "target_range_m")
    bogus = tmp_path / "x.mat"
    bogus.write_bytes(b"garbage" * 20)
    assert main(["calibrate", "radar", str(bogus), "--out", str(out)]) == 2
    _one_error_line(capsys, str(bogus))
    assert not out.exists()


# --- camera ---------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def board_files(tmp_path_factory):
    rng = np.random.default_rng(5)
    renderer = _BoardRenderer(TRUE_K, TRUE_DIST, CAM_WIDTH, CAM_HEIGHT)
    folder = tmp_path_factory.mktemp("boards")
    paths = []
    for index, (rotation, translation) in enumerate(_random_poses(5, rng)):
        paths.append(folder / f"board_{index:02d}.png")
        cv2.imwrite(str(paths[-1]), renderer.render(rotation, translation, rng))
    return paths


def test_camera_cli(board_files, tmp_path, capsys):
    out = tmp_path / "camera.json"
    argv = ["calibrate", "camera", *map(str, board_files), "--board", "9x6",
            "--square-m", str(SQUARE_M), "--out", str(out)]
    assert main(argv) == 0
    assert "RMS" in capsys.readouterr().out
    doc = json.loads(out.read_text())
    assert set(doc) == {"K", "dist", "width", "height", "rms_px"}
    assert (doc["width"], doc["height"]) == (CAM_WIDTH, CAM_HEIGHT)
    assert abs(doc["K"][0][0] / TRUE_K[0, 0] - 1) < 0.01 and doc["rms_px"] < 0.3
    assert len(doc["dist"]) == 5


def test_camera_cli_errors(board_files, tmp_path, capsys):
    out = tmp_path / "camera.json"
    broken = tmp_path / "broken.png"
    broken.write_bytes(b"not an image")
    base = ["--square-m", str(SQUARE_M), "--out", str(out)]
    files = [*map(str, board_files[:3])]
    assert main(["calibrate", "camera", str(broken), *files, "--board", "9x6", *base]) == 2
    _one_error_line(capsys, str(broken), "image")
    assert main(["calibrate", "camera", *files, "--board", "8x6", *base]) == 2
    _one_error_line(capsys, str(board_files[0]), "checkerboard")
    assert main(["calibrate", "camera", *files, "--board", "nine", *base]) == 2
    _one_error_line(capsys, "--board")
    assert not out.exists()


# --- extrinsics -----------------------------------------------------------------------------


def _write_pairs(path, pairs):
    doc = {"pairs": [
        {"range_m": float(r), "azimuth_deg": math.degrees(a), "elevation_deg": math.degrees(e),
         "pixel_uv": [float(u), float(v)], "height_m": float(h)}
        for r, a, e, (u, v), h in zip(pairs.range_m, pairs.azimuth_rad, pairs.elevation_rad,
                                      pairs.pixel_uv, pairs.height_m, strict=True)
    ]}
    path.write_text(json.dumps(doc))


def test_extrinsics_cli(tmp_path, capsys):
    pairs = _scene(np.random.default_rng(0), with_heights=True)
    pairs_path = tmp_path / "PAIRS.json"
    _write_pairs(pairs_path, pairs)
    camera = write_camera_json(tmp_path / "camera.json", CameraCalibration(
        K=EXT_K, dist=EXT_DIST, width=1224, height=1024, rms_px=0.1))
    out = tmp_path / "extrinsics.json"
    assert main(["calibrate", "extrinsics", str(pairs_path), "--camera", str(camera),
                 "--out", str(out)]) == 0
    assert "inliers" in capsys.readouterr().out
    doc = json.loads(out.read_text())
    assert {"R", "t_m", "rms_px", "inliers"} <= set(doc)
    assert 10 not in doc["inliers"] and set(range(10)) <= set(doc["inliers"])
    rotation = np.array(doc["R"])
    angle = np.degrees(np.arccos(np.clip((np.trace(rotation @ TRUE_R.T) - 1) / 2, -1, 1)))
    assert angle < 0.3 and np.linalg.norm(np.array(doc["t_m"]) - TRUE_T_M) < 0.03
    # the capture.json "extrinsics" object of the I/O contract accepts R and t_m as written
    assert np.allclose(rotation @ rotation.T, np.eye(3), atol=1e-9)


def test_extrinsics_cli_errors(tmp_path, capsys):
    pairs_path = tmp_path / "PAIRS.json"
    pairs_path.write_text(json.dumps({"pairs": [{"range_m": 3.0}]}))
    camera = write_camera_json(tmp_path / "camera.json", CameraCalibration(
        K=EXT_K, dist=EXT_DIST, width=1224, height=1024, rms_px=0.1))
    out = tmp_path / "e.json"
    assert main(["calibrate", "extrinsics", str(pairs_path), "--camera", str(camera),
                 "--out", str(out)]) == 2
    _one_error_line(capsys, str(pairs_path), "pairs[0].azimuth_deg")
    assert main(["calibrate", "extrinsics", str(pairs_path), "--camera", str(camera),
                 "--out", str(out), "--elevation-sigma-deg", "0"]) == 2
    _one_error_line(capsys, "--elevation-sigma-deg")
    assert not out.exists()
