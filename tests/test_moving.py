"""Doppler detection of moving objects (metamoran.fusion.moving, .association)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fixtures.point_targets import PointTarget, point_target_cube
from metamoran.fusion.association import (
    apply_doppler_depths,
    associate_moving,
    azimuth_half_beamwidth_rad,
)
from metamoran.fusion.moving import (
    MovingDetection,
    detect_moving,
    moving_to_json,
    pan_tilt_rad,
)
from metamoran.fusion.result import ObjectResult, PipelineResult, result_to_json
from metamoran.radar.array import mmwcas_array
from metamoran.radar.config import PRESETS

ARRAY = mmwcas_array()
CONFIG_320M = PRESETS["range-320m"].with_(n_loops=16)  # 60 cm bins to 320 m, short frame


def _direction(azimuth_deg: float, elevation_deg: float = 0.0) -> np.ndarray:
    az, el = math.radians(azimuth_deg), math.radians(elevation_deg)
    return np.array([math.sin(az) * math.cos(el), math.cos(az) * math.cos(el), math.sin(el)])


def _target(range_m, azimuth_deg, velocity_mps, amplitude, elevation_deg=0.0):
    return PointTarget(
        tuple(_direction(azimuth_deg, elevation_deg) * range_m), velocity_mps, amplitude
    )


def _alias_residual_mps(velocity_mps: float, config) -> float:
    span = 2 * config.max_velocity_mps
    return velocity_mps - span * round(velocity_mps / span)


@pytest.fixture(scope="module")
def multi_target_scene():
    """Five movers (aliasing integers -4..+4), two static reflectors 20 dB stronger."""
    v_max = CONFIG_320M.max_velocity_mps
    movers = [  # (range, azimuth, velocity = 2 m v_max + fraction of v_max)
        (100.0, -20.0, 2 * -4 * v_max - 0.55 * v_max),
        (150.0, -8.0, 2 * -2 * v_max - 0.8 * v_max),
        (200.0, 3.0, 2 * -1 * v_max + 0.5 * v_max),
        (250.0, 12.0, 2 * 1 * v_max + 0.65 * v_max),
        (300.0, 25.0, 2 * 4 * v_max + 0.75 * v_max),
    ]
    for _, _, v in movers:  # keep clear of the zero-Doppler bin and the bin edges
        assert 0.3 * v_max < abs(_alias_residual_mps(v, CONFIG_320M)) < 0.9 * v_max
    amplitude = 0.02
    targets = [_target(r, az, v, amplitude) for r, az, v in movers]
    targets += [_target(180.0, 3.0, 0.0, 10 * amplitude), _target(60.0, -5.0, 0.0, 10 * amplitude)]
    cube = point_target_cube(
        CONFIG_320M, ARRAY, targets, noise_std=1.0, rng=np.random.default_rng(7)
    )
    return movers, cube


def test_detects_every_aliased_mover_and_no_static_clutter(multi_target_scene):
    movers, cube = multi_target_scene
    detections = detect_moving(cube, CONFIG_320M, ARRAY)
    assert len(detections) == len(movers)
    for range_m, azimuth_deg, velocity_mps in movers:
        det = min(detections, key=lambda d: abs(d.range_m - range_m))
        assert abs(det.range_m - range_m) < 0.3  # under half a range bin
        assert abs(math.degrees(det.azimuth_rad) - azimuth_deg) < 0.2
        assert abs(det.velocity_mps - velocity_mps) < 0.1  # aliasing integer right
        assert abs(math.degrees(det.elevation_rad)) < 3.0
        assert det.snr_db > 15.0


def test_without_ambiguity_resolution_velocity_stays_aliased(multi_target_scene):
    movers, cube = multi_target_scene
    detections = detect_moving(cube, CONFIG_320M, ARRAY, resolve_ambiguity=False)
    det = min(detections, key=lambda d: abs(d.range_m - 300.0))
    assert abs(det.velocity_mps - _alias_residual_mps(movers[-1][2], CONFIG_320M)) < 0.1
    assert abs(det.velocity_mps) <= CONFIG_320M.max_velocity_mps


def test_elevation_and_range_doppler_coupling_at_300m():
    """A car at 300 m, 4 deg up, 10 m/s: range corrected by v f0 / S (15 cm here)."""
    target = _target(300.0, -4.0, 10.0, 0.05, elevation_deg=4.0)
    cube = point_target_cube(CONFIG_320M, ARRAY, [target], noise_std=1.0,
                             rng=np.random.default_rng(3))
    (det,) = detect_moving(cube, CONFIG_320M, ARRAY)
    assert abs(det.range_m - 300.0) < 0.15
    assert abs(math.degrees(det.elevation_rad) - 4.0) < 2.0
    assert abs(det.velocity_mps - 10.0) < 0.1


def test_noise_only_frames_give_no_detection():
    rng = np.random.default_rng(11)
    for _ in range(2):
        shape = (CONFIG_320M.n_loops, ARRAY.n_tx, ARRAY.n_rx, CONFIG_320M.n_samples)
        noise = (rng.standard_normal(shape) + 1j * rng.standard_normal(shape)).astype(
            np.complex64
        )
        assert detect_moving(noise, CONFIG_320M, ARRAY) == []


def test_bad_cube_shape_is_rejected():
    with pytest.raises(ValueError, match="radar cube shape"):
        detect_moving(np.zeros((2, 12, 16, 8), np.complex64), CONFIG_320M, ARRAY)


def test_pan_tilt_from_offset_camera_and_json_keys():
    det = MovingDetection(range_m=300.0, azimuth_rad=math.radians(10.0),
                          elevation_rad=math.radians(1.0), velocity_mps=-8.0, snr_db=12.0)
    pan, tilt = pan_tilt_rad(det)
    assert pan == pytest.approx(math.radians(10.0))
    assert tilt == pytest.approx(math.radians(1.0))
    camera_m = np.array([0.0, 0.0, 0.15])  # 15 cm above the radar
    _, tilt_offset = pan_tilt_rad(det, camera_position_m=camera_m)
    expected = math.atan2(det.position_m[2] - 0.15, math.hypot(*det.position_m[:2]))
    assert tilt_offset == pytest.approx(expected)
    near = MovingDetection(40.0, 0.0, 0.0, 2.0, 20.0)
    entries = moving_to_json([det, near], camera_position_m=camera_m)
    assert set(entries[0]) >= {"range_m", "azimuth_deg", "velocity_mps", "snr_db",
                               "pan_deg", "tilt_deg", "elevation_deg"}
    assert "pan_deg" not in entries[1]
    assert entries[0]["azimuth_deg"] == pytest.approx(10.0)
    doc = result_to_json(PipelineResult("fusion", [], moving=entries))
    from metamoran.fusion.result import validate_result_json

    validate_result_json(doc)


def _det(range_m, azimuth_deg, snr_db=10.0):
    return MovingDetection(range_m, math.radians(azimuth_deg), 0.0, 5.0, snr_db)


def test_association_by_azimuth_overlap_one_to_one():
    half_beam = azimuth_half_beamwidth_rad(CONFIG_320M, ARRAY)
    assert math.degrees(half_beam) == pytest.approx(0.67, abs=0.03)
    spans = [(math.radians(-3), math.radians(-1)), (math.radians(4), math.radians(6))]
    detections = [_det(120, 5.0), _det(90, -3.5), _det(95, -2.0, snr_db=30), _det(50, 20.0)]
    matches = associate_moving(detections, spans)
    assert [(m.instance_index, m.detection_index) for m in matches] == [(0, 2), (1, 0)]
    # with a coarse depth the closer-in-range detection wins over the stronger one
    matches = associate_moving(detections, spans, expected_depth_m=[88.0, None])
    assert matches[0].detection_index == 1
    assert associate_moving(detections, [(math.radians(30), math.radians(31))]) == []


def test_doppler_depth_fills_objects_the_static_path_missed():
    objects = [
        ObjectResult(1, "car", "not_found", azimuth_deg=(-3.0, -1.0)),
        ObjectResult(2, "person", "ok", depth_m=12.0, azimuth_deg=(4.0, 6.0)),
    ]
    applied = apply_doppler_depths(objects, [_det(95.0, -2.0), _det(13.0, 5.0)])
    assert [m.instance_index for m in applied] == [0]
    assert objects[0].status == "ok" and objects[0].depth_m == pytest.approx(95.0)
    assert "Doppler" in objects[0].notes[0]
    assert objects[1].depth_m == 12.0  # already ranged by the static path: untouched


def _point_sweep_simulator(amplitude_at_100m: float):
    """A car-like point mover whose IF amplitude falls as 1 / R^2 (radar equation)."""

    def simulate(label, range_m, seed):
        from metamoran.fusion.moving import SweepCapture

        target = _target(range_m, 4.0, -7.0, amplitude_at_100m * (100.0 / range_m) ** 2)
        cube = point_target_cube(CONFIG_320M, ARRAY, [target], noise_std=1.0,
                                 rng=np.random.default_rng(seed))
        return SweepCapture(cube, CONFIG_320M, ARRAY, truth_range_m=range_m,
                            truth_azimuth_rad=math.radians(4.0), truth_velocity_mps=-7.0)

    return simulate


def test_coarse_range_sweep_follows_the_radar_equation(tmp_path):
    from metamoran.fusion.moving import sweep_detection_range
    from metamoran.fusion.moving_figures import plot_range_doppler, plot_snr_vs_range

    simulate = _point_sweep_simulator(0.045)
    sweeps = sweep_detection_range([100.0, 200.0, 300.0], labels=("car",), seeds=(1,),
                                   simulate=simulate)
    car = sweeps["car"]
    assert car.detected[:, 0].tolist() == [True, True, False]
    assert car.max_detection_range_m == 200.0
    snr = car.median_snr_db()
    assert snr[0] - snr[1] == pytest.approx(40 * math.log10(2.0), abs=1.5)  # R^-4 in power
    assert np.all(car.median_abs_range_error_m()[:2] < 0.3)
    assert car.to_dict()["max_detection_range_m"] == 200.0
    figure = plot_snr_vs_range(sweeps, tmp_path / "dop_longrange.png")
    assert figure.stat().st_size > 10_000
    frame = simulate("car", 200.0, 1)
    detections = detect_moving(frame.cube, frame.config, frame.array)
    rd = plot_range_doppler(frame.cube, frame.config, frame.array, detections,
                            tmp_path / "range_doppler.png")
    assert rd.stat().st_size > 10_000
