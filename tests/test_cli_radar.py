"""``metamoran radar`` on capture bundles written through the project's I/O writers."""

import json

import numpy as np
import pytest

from fixtures.point_targets import PointTarget, point_target_cube
from metamoran.cli.main import main
from metamoran.radar.array import mmwcas_array
from metamoran.radar.config import PRESETS
from metamoran.types import RadarCalibration

bundle = pytest.importorskip("metamoran.io.bundle")

CONFIG = PRESETS["ti-default"]
ARRAY = mmwcas_array()
TARGETS = [  # (range m, azimuth deg, radial velocity m/s)
    (6.0, -12.0, 0.0),
    (10.5, 20.0, 1.1),
]


def _frames(n_frames=2):
    rng = np.random.default_rng(21)
    targets = [
        PointTarget((r * np.sin(np.deg2rad(az)), r * np.cos(np.deg2rad(az)), 0.0), v, 40.0)
        for r, az, v in TARGETS
    ]
    frames = [point_target_cube(CONFIG, ARRAY, targets, noise_std=150.0, rng=rng)
              for _ in range(n_frames)]
    return np.rint(np.stack(frames).astype(np.complex128))  # int16-valued ADC counts


@pytest.fixture(scope="module")
def capture_dir(tmp_path_factory):
    identity = RadarCalibration(
        slope_hz_per_s=CONFIG.slope_hz_per_s, sample_rate_hz=CONFIG.sample_rate_hz,
        target_range_m=5.0, interp=5, reference=(11, 0),
        range_bin=np.full((12, 16), 10), peak_value=np.ones((12, 16), complex),
    )
    out = tmp_path_factory.mktemp("cli") / "capture"
    return bundle.write_capture_bundle(out, config=CONFIG, frames=_frames(),
                                       calibration=identity, frame_index=1)


def test_json_output_is_exactly_the_contract(capture_dir, capsys):
    assert main(["radar", str(capture_dir), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert list(doc) == ["detections"]
    assert len(doc["detections"]) == len(TARGETS)
    for entry in doc["detections"]:
        assert list(entry) == ["range_m", "azimuth_deg", "elevation_deg", "velocity_mps",
                               "snr_db"]
    found = sorted((d["range_m"], d["azimuth_deg"], d["velocity_mps"])
                   for d in doc["detections"])
    for (r, az, v), (r_found, az_found, v_found) in zip(TARGETS, found, strict=True):
        assert abs(r_found - r) < 0.05  # includes the 1.1 m/s mover's half-frame travel
        assert abs(az_found - az) < 0.2
        assert abs(v_found - v) < 0.5 * CONFIG.velocity_resolution_mps


def test_table_plot_and_frame_option(capture_dir, tmp_path, capsys):
    plot = tmp_path / "ra.png"
    assert main(["radar", str(capture_dir), "--frame", "0", "--plot", str(plot)]) == 0
    out = capsys.readouterr().out
    assert "frame 0 (calibrated), 2 detection(s)" in out
    assert "range_m" in out and "azimuth_deg" in out
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not list(tmp_path.glob("*.tmp*"))
    assert main(["radar", str(capture_dir), "--static-removal", "--json"]) == 0
    movers = json.loads(capsys.readouterr().out)["detections"]
    assert len(movers) == 1 and movers[0]["velocity_mps"] == pytest.approx(1.1, abs=0.05)


def test_bad_frame_is_a_one_line_error(capture_dir, capsys):
    assert main(["radar", str(capture_dir), "--frame", "7"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("metamoran: error:") and "frame" in err and "\n" not in err


def test_plot_format_follows_the_suffix(capture_dir, tmp_path, capsys):
    plot = tmp_path / "ra.JPG"  # a raster format: a vector one takes seconds to write
    assert main(["radar", str(capture_dir), "--plot", str(plot)]) == 0
    assert plot.read_bytes().startswith(b"\xff\xd8\xff")  # JPEG, not PNG bytes
    assert [p.name for p in tmp_path.iterdir()] == [plot.name]  # no temporary file left


def _no_work(*args, **kwargs):
    raise AssertionError("the capture was read before --plot was checked")


def test_plot_folder_must_exist(capture_dir, tmp_path, capsys, monkeypatch):
    monkeypatch.setattr("metamoran.io.capture.load_capture", _no_work)
    plot = tmp_path / "absent" / "ra.png"
    assert main(["radar", str(capture_dir), "--plot", str(plot)]) == 2
    err = capsys.readouterr().err.strip()
    assert err == (f"metamoran: error: {plot}: --plot folder (expected an existing folder, "
                   f"found {plot.parent} does not exist)")
    assert not plot.parent.exists()


def test_plot_suffix_must_be_a_format_matplotlib_writes(capture_dir, tmp_path, capsys,
                                                        monkeypatch):
    monkeypatch.setattr("metamoran.io.capture.load_capture", _no_work)
    for name, found in (("ra.txt", ".txt"), ("ra", "none")):
        assert main(["radar", str(capture_dir), "--plot", str(tmp_path / name)]) == 2
        err = capsys.readouterr().err.strip()
        assert err.startswith(f"metamoran: error: {tmp_path / name}: --plot suffix (expected "
                              "an image format: ") and "\n" not in err
        assert ".pdf" in err and ".png" in err and ".svg" in err and ".pgf" not in err
        assert err.endswith(f", found {found})")
    assert list(tmp_path.iterdir()) == []
