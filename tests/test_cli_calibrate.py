"""``metamoran calibrate radar | camera | extrinsics`` end to end through the CLI."""

from __future__ import annotations

import json
import math
import shutil

import cv2
import numpy as np
import pytest
import scipy.io

from metamoran.calib.camera import CameraCalibration, write_camera_json
from metamoran.cli.main import main
from metamoran.io.bundle import write_capture_bundle
from metamoran.io.capture import validate_json
from metamoran.io.radar_calibration import read_radar_calibration, write_radar_calibration
from metamoran.radar.calibration import estimate_calibration
from test_calibration_camera import HEIGHT as CAM_HEIGHT
from test_calibration_camera import SQUARE_M, TRUE_DIST, TRUE_K, _BoardRenderer, _random_poses
from test_calibration_camera import WIDTH as CAM_WIDTH
from test_calibration_extrinsics import DIST as EXT_DIST
from test_calibration_extrinsics import TRUE_R, TRUE_T_M, _scene
from test_calibration_extrinsics import K as EXT_K
from test_calibration_radar import CAL_CONFIG, _mismatched, _small_ti_mat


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
    _one_error_line(capsys, "--target-range-m")
    bogus = tmp_path / "x.mat"
    bogus.write_bytes(b"garbage" * 20)
    assert main(["calibrate", "radar", str(bogus), "--out", str(out)]) == 2
    _one_error_line(capsys, str(bogus))
    assert not out.exists()


def _no_work(*args, **kwargs):
    raise AssertionError("the source was read before the options were checked")


@pytest.mark.parametrize("option, value, says", [
    ("--interp", "0", "--interp (expected an integer >= 1, found 0)"),
    ("--interp", "-3", "--interp (expected an integer >= 1, found -3)"),
    ("--target-range-m", "nan", "--target-range-m (expected a finite number >= 2, found nan)"),
    ("--target-range-m", "inf", "--target-range-m (expected a finite number >= 2, found inf)"),
    ("--target-range-m", "1", "--target-range-m (expected a finite number >= 2, found 1)"),
    ("--frame", "-1", "--frame (expected an integer >= 0, found -1)"),
    ("--sample-rate-hz", "0", "--sample-rate-hz (expected a finite number > 0, found 0)"),
])
@pytest.mark.parametrize("kind", ["capture", "mat"])
def test_radar_options_are_refused_by_name_before_any_work(reflector_capture, tmp_path, capsys,
                                                           monkeypatch, kind, option, value,
                                                           says):
    monkeypatch.setattr("metamoran.io.capture.load_capture", _no_work)
    monkeypatch.setattr("metamoran.radar.calibration.calibration_from_ti_mat", _no_work)
    source = reflector_capture[0] if kind == "capture" else _small_ti_mat(tmp_path / "c.mat")
    out = tmp_path / "cal.json"
    assert main(["calibrate", "radar", str(source), "--out", str(out), option, value]) == 2
    assert _one_error_line(capsys) == f"metamoran: error: {says}"
    assert not out.exists()


def test_radar_frame_of_a_mat_is_refused_before_reading_it(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr("metamoran.radar.calibration.calibration_from_ti_mat", _no_work)
    mat = _small_ti_mat(tmp_path / "c.mat")
    assert main(["calibrate", "radar", str(mat), "--out", str(tmp_path / "o.json"),
                 "--frame", "0"]) == 2
    _one_error_line(capsys, f"{mat}: --frame (expected only with a capture directory")


def test_radar_data_dependent_errors_name_the_options(reflector_capture, tmp_path, capsys):
    root, _ = reflector_capture
    out = tmp_path / "cal.json"
    assert main(["calibrate", "radar", str(root), "--out", str(out),
                 "--target-range-m", "40"]) == 2  # the capture's spectrum ends near 15 m
    _one_error_line(capsys, f"{root}: --target-range-m + 2 m (search window end) (expected <=")
    mat = _small_ti_mat(tmp_path / "c.mat", Sampling_Rate_sps=8e6)
    assert main(["calibrate", "radar", str(mat), "--out", str(out),
                 "--sample-rate-hz", "9e6"]) == 2
    _one_error_line(capsys, f"{mat}: params.Sampling_Rate_sps vs --sample-rate-hz")
    assert not out.exists()


def test_radar_errors_of_the_capture_keep_their_field_names(reflector_capture, tmp_path,
                                                            capsys):
    root = tmp_path / "capture"
    shutil.copytree(reflector_capture[0], root)
    calibration = estimate_calibration(reflector_capture[1][0].astype(np.complex64), CAL_CONFIG)
    doc = json.loads(write_radar_calibration(root / "radar_calibration.json",
                                             calibration).read_text())
    doc["interp"] = 0  # the capture's own calibration file, not the --interp option
    (root / "radar_calibration.json").write_text(json.dumps(doc))
    manifest = json.loads((root / "capture.json").read_text())
    manifest["radar"]["calibration"] = "radar_calibration.json"
    (root / "capture.json").write_text(json.dumps(manifest))
    assert main(["calibrate", "radar", str(root), "--out", str(tmp_path / "c.json")]) == 2
    err = _one_error_line(capsys, "radar_calibration.json", "interp")
    assert "--interp" not in err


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


@pytest.mark.parametrize("value", ["nan", "inf", "0", "-0.03"])
def test_camera_square_must_be_a_finite_positive_number(board_files, tmp_path, capsys, value):
    out = tmp_path / "camera.json"
    assert main(["calibrate", "camera", *map(str, board_files[:3]), "--board", "9x6",
                 "--square-m", value, "--out", str(out)]) == 2
    assert _one_error_line(capsys) == (
        f"metamoran: error: --square-m (expected a finite number > 0, found {value})")
    assert main(["calibrate", "camera", *map(str, board_files[:3]), "--board", "9x1",
                 "--square-m", "0.03", "--out", str(out)]) == 2
    _one_error_line(capsys, "--board (expected COLSxROWS inner corners, each >= 2")
    assert not out.exists()


def test_camera_refuses_a_view_given_twice(board_files, tmp_path, capsys, monkeypatch):
    out = tmp_path / "camera.json"
    base = ["--board", "9x6", "--square-m", str(SQUARE_M), "--out", str(out)]
    first = board_files[0]
    monkeypatch.chdir(first.parent)  # the same file again, spelt relative
    assert main(["calibrate", "camera", str(first), str(board_files[1]), first.name,
                 *base]) == 2
    _one_error_line(capsys, f"error: {first.name}: board view (expected each view once, found "
                    "the same file given again)")
    copy = tmp_path / "copy.png"
    copy.write_bytes(first.read_bytes())
    assert main(["calibrate", "camera", str(first), str(board_files[1]), str(copy),
                 *base]) == 2
    _one_error_line(capsys, f"{copy}: board view (expected each view once, found the same "
                    f"pixels as {first})")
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


def _extrinsics_inputs(tmp_path, *, width=1224, height=1024):
    """The test scene's pairs, its PAIRS.json and a camera.json of ``width x height``."""
    pairs = _scene(np.random.default_rng(0), with_heights=True)
    pairs_path = tmp_path / "PAIRS.json"
    _write_pairs(pairs_path, pairs)
    camera = write_camera_json(tmp_path / "camera.json", CameraCalibration(
        K=EXT_K, dist=EXT_DIST, width=width, height=height, rms_px=0.1))
    return pairs, pairs_path, camera


def test_extrinsics_cli(tmp_path, capsys):
    _, pairs_path, camera = _extrinsics_inputs(tmp_path)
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


def test_extrinsics_pairs_file_of_another_shape(tmp_path, capsys):
    _, pairs_path, camera = _extrinsics_inputs(tmp_path)
    pairs_path.write_text(json.dumps(json.loads(pairs_path.read_text())["pairs"]))  # no wrap
    out = tmp_path / "e.json"
    assert main(["calibrate", "extrinsics", str(pairs_path), "--camera", str(camera),
                 "--out", str(out)]) == 2
    _one_error_line(capsys, f'{pairs_path}: document (expected an object {{"pairs": [...]}}, '
                    'found array [{"range_m"')
    assert main(["calibrate", "extrinsics", str(pairs_path), "--camera", str(camera),
                 "--out", str(out), "--range-sigma-m", "inf"]) == 2
    assert _one_error_line(capsys) == (
        "metamoran: error: --range-sigma-m (expected a finite number > 0, found inf)")
    assert not out.exists()


def test_extrinsics_pixels_outside_the_cameras_image(tmp_path, capsys):
    pairs, pairs_path, small = _extrinsics_inputs(tmp_path, width=640, height=480)
    first = int(np.flatnonzero((pairs.pixel_uv > [639.5, 479.5]).any(axis=1))[0])
    out = tmp_path / "e.json"
    assert main(["calibrate", "extrinsics", str(pairs_path), "--camera", str(small),
                 "--out", str(out)]) == 2
    _one_error_line(capsys, f"{pairs_path}: pairs[{first}].pixel_uv (expected a pixel of the "
                    "camera's 640x480 image")
    assert not out.exists()
