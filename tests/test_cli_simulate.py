"""``metamoran simulate``: bundles on disk that the capture reader decodes."""

from __future__ import annotations

import json

import numpy as np

from metamoran.cli.main import main
from metamoran.constants import SPEED_OF_LIGHT_M_PER_S
from metamoran.io.capture import load_capture
from metamoran.radar.array import mmwcas_array


def _range_peak_m(capture, azimuth_deg):
    """Range of the strongest beamformed cell within the azimuth span ``azimuth_deg``."""
    cube = capture.radar_cube()
    tx, rx = mmwcas_array().azimuth_ula()
    config = capture.config
    chirp = cube.mean(axis=0)[tx, rx]
    spectrum = np.fft.fft(chirp * np.hanning(config.n_samples), axis=-1)
    image = np.abs(np.fft.fftshift(np.fft.fft(spectrum, n=256, axis=0), axes=0))
    # element x grows to the right and the IF phase is +2 pi f0 tau, so a target on the
    # right (positive azimuth) gives a phase falling along the array: negative FFT bins
    azimuth = -np.degrees(np.arcsin(2 * np.fft.fftshift(np.fft.fftfreq(256))))
    inside = (azimuth >= azimuth_deg[0] - 1) & (azimuth <= azimuth_deg[1] + 1)
    peak_bin = int(np.argmax(image[inside].max(axis=0)))
    return peak_bin * config.sample_rate_hz / config.n_samples / config.slope_hz_per_s \
        * SPEED_OF_LIGHT_M_PER_S / 2


def test_simulate_writes_count_bundles_that_load_back(tmp_path, capsys):
    assert main(["simulate", "radar-only", "--out", str(tmp_path), "--seed", "3",
                 "--count", "2", "--frames", "3"]) == 0
    bundles = sorted(p.name for p in tmp_path.iterdir())
    assert bundles == ["radar-only_3_0", "radar-only_3_1"]
    err = capsys.readouterr().err
    assert "simulate radar-only" in err  # tqdm progress on stderr
    for name in bundles:
        root = tmp_path / name
        radar_files = sorted(p.name for p in (root / "radar").iterdir())
        assert radar_files == sorted(
            [f"{chip}_0000_{kind}.bin" for chip in ("master", "slave1", "slave2", "slave3")
             for kind in ("data", "idx")] + [next(f for f in radar_files
                                                  if f.endswith(".mmwave.json"))])
        capture = load_capture(root)
        assert capture.frames.n_frames == 3 and capture.frame_index == 1
        assert capture.image is None  # radar-only: camera failure
        truth = capture.truth[0]
        # strongest return lies on the object, between its nearest point and 3 m behind
        peak_m = _range_peak_m(capture, truth.azimuth_deg)
        assert truth.depth_m - 0.2 <= peak_m <= truth.depth_m + 3.0
        bad = capture.frames.frame(0)
        assert np.all(bad[: capture.config.n_loops // 2] == 0)  # TDA2's bad first frame
        assert np.all(np.any(capture.frames.frame(2) != 0, axis=(1, 2, 3)))  # complete
    # the extra frame is what `run --moving-frames 2` integrates
    out = tmp_path / "run"
    assert main(["run", str(tmp_path / bundles[0]), "--out", str(out), "--no-figures",
                 "--moving-frames", "2"]) == 0
    assert json.loads((out / "result.json").read_text())["mode"] == "radar_only"


def test_simulate_depth_scene_has_camera_lidar_and_truth(tmp_path, capsys):
    assert main(["simulate", "depth-los", "--out", str(tmp_path), "--seed", "1"]) == 0
    root = tmp_path / "depth-los_1_0"
    assert capsys.readouterr().out.strip() == str(root)
    capture = load_capture(root)
    assert capture.image.shape == (1024, 1224, 3)
    assert capture.mono_depth_m.shape == (1024, 1224)
    assert capture.lidar_m.shape[1] == 3 and len(capture.lidar_m) > 1000
    labels = {inst.label for inst in capture.segmentation.instances}
    assert capture.truth[0].label in labels or len(labels) > 0
    manifest = json.loads((root / "capture.json").read_text())
    assert manifest["radar"]["frame"] == 1
    assert manifest["extrinsics"]["t_m"] == [0.0, 0.0, 0.15]


def test_simulate_refuses_unknown_scenario(tmp_path, capsys):
    assert main(["simulate", "bogus", "--out", str(tmp_path)]) == 2
    assert "bogus" in capsys.readouterr().err


def test_simulate_replaces_a_bundle_but_never_a_folder_holding_other_files(tmp_path, capsys):
    args = ["simulate", "radar-only", "--out", str(tmp_path), "--seed", "3", "--count", "2"]
    assert main(args) == 0  # and again: the same bundles are replaced
    first = tmp_path / "radar-only_3_0"
    manifest = (first / "capture.json").stat().st_ino
    assert main(args) == 0
    assert (first / "capture.json").stat().st_ino != manifest
    second = tmp_path / "radar-only_3_1"
    (second / "notes.txt").write_text("mine")
    (second / "result.json").write_text("{}")
    before = {p.name: p.stat().st_ino for p in first.iterdir()}
    capsys.readouterr()
    assert main(args) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"metamoran: error: {second}: existing folder of the bundle (expected "
                   "absent or only a capture bundle's files (it is replaced), found also "
                   "notes.txt, result.json: move them or write the bundle elsewhere)"]
    assert {p.name: p.stat().st_ino for p in first.iterdir()} == before  # checked first
    assert (second / "notes.txt").read_text() == "mine"
    assert load_capture(second).truth is not None
