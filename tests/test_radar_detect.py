"""Acceptance of the detection chain on closed-form point targets (issue 2).

Targets: range error <= 0.25 range bin, azimuth error <= 0.2 deg within +/-45 deg,
radial velocity error <= 0.5 Doppler bin, with several moving and static targets at
once; two equal targets 2 deg apart at the same range resolved.
"""

import numpy as np
import pytest

from fixtures.point_targets import PointTarget, point_target_cube, position_at_m
from metamoran.radar.array import mmwcas_array
from metamoran.radar.config import PRESETS
from metamoran.radar.detect import Detection, detect_targets

CONFIG = PRESETS["ti-default"]
ARRAY = mmwcas_array()
FRAME_CENTRE_S = 0.5 * CONFIG.n_loops * CONFIG.loop_period_s


def _target(range_m, azimuth_deg, *, elevation_deg=0.0, velocity_mps=0.0, amplitude=1.0):
    az, el = np.deg2rad(azimuth_deg), np.deg2rad(elevation_deg)
    position = range_m * np.array([np.cos(el) * np.sin(az), np.cos(el) * np.cos(az), np.sin(el)])
    return PointTarget(tuple(position), velocity_mps, amplitude)


def _truth(target):
    """Range, azimuth, elevation at the frame centre and radial velocity."""
    p = position_at_m(target, FRAME_CENTRE_S)
    range_m = float(np.linalg.norm(p))
    radial_mps = float(np.dot(target.velocity_vector_mps(), p) / range_m)
    return (range_m, float(np.arctan2(p[0], p[1])),
            float(np.arctan2(p[2], np.hypot(p[0], p[1]))), radial_mps)


TARGETS = [
    _target(3.1, 5.0),
    _target(5.3, -44.0, velocity_mps=0.9),
    _target(7.7, 30.0),
    _target(9.4, 12.5, velocity_mps=-1.3),
    _target(11.2, 44.5, velocity_mps=-0.6, amplitude=0.8),
    _target(13.6, -20.0, velocity_mps=1.5),
    _target(12.4, -3.3),
]


@pytest.fixture(scope="module")
def scene_detections():
    rng = np.random.default_rng(11)
    cube = point_target_cube(CONFIG, ARRAY, TARGETS, noise_std=4.0, rng=rng)
    return detect_targets(cube, CONFIG, ARRAY)


def _match(detections, truth):
    range_m = truth[0]
    return min(detections, key=lambda d: abs(d.range_m - range_m) + abs(d.azimuth_rad - truth[1]))


def test_acceptance_range_azimuth_velocity(scene_detections):
    assert len(scene_detections) == len(TARGETS)  # no misses, no false alarms
    range_bin_m = CONFIG.range_resolution_m
    doppler_bin_mps = CONFIG.velocity_resolution_mps
    worst = np.zeros(3)
    for target in TARGETS:
        truth = _truth(target)
        found = _match(scene_detections, truth)
        errors = np.array([
            abs(found.range_m - truth[0]) / range_bin_m,
            abs(np.rad2deg(found.azimuth_rad - truth[1])),
            abs(found.velocity_mps - truth[3]) / doppler_bin_mps,
        ])
        worst = np.maximum(worst, errors)
        assert errors[0] <= 0.25, (truth, found)
        assert errors[1] <= 0.2, (truth, found)
        assert errors[2] <= 0.5, (truth, found)
        assert abs(np.rad2deg(found.elevation_rad)) < 2.0
        assert 15.0 < found.snr_db < 45.0
    print("worst range bins, azimuth deg, Doppler bins:", worst)


def test_two_equal_targets_2deg_apart_are_resolved():
    targets = [_target(8.2, 17.0), _target(8.2, 19.0)]
    rng = np.random.default_rng(12)
    cube = point_target_cube(CONFIG, ARRAY, targets, noise_std=4.0, rng=rng)
    detections = detect_targets(cube, CONFIG, ARRAY)
    assert len(detections) == 2
    azimuth_deg = sorted(np.rad2deg(d.azimuth_rad) for d in detections)
    np.testing.assert_allclose(azimuth_deg, [17.0, 19.0], atol=0.3)
    assert all(abs(d.range_m - 8.2) < 0.25 * CONFIG.range_resolution_m for d in detections)


def test_elevation_from_the_elevation_rows():
    targets = [_target(6.0, -15.0, elevation_deg=9.0), _target(10.0, 25.0, elevation_deg=-6.0)]
    rng = np.random.default_rng(13)
    cube = point_target_cube(CONFIG, ARRAY, targets, noise_std=2.0, rng=rng)
    detections = detect_targets(cube, CONFIG, ARRAY)
    assert len(detections) == 2
    for target in targets:
        truth = _truth(target)
        found = _match(detections, truth)
        assert abs(np.rad2deg(found.elevation_rad - truth[2])) < 1.0
        # azimuth, not sin(az) cos(el), is reported
        assert abs(np.rad2deg(found.azimuth_rad - truth[1])) < 0.2


def test_static_removal_keeps_movers_and_noise_gives_nothing():
    # The mover is 30 dB weaker than the static reflector (paper Sec. 10.2: movers found
    # by Doppler ~20 dB below the static clutter).
    targets = [_target(4.0, 0.0, amplitude=31.6), _target(9.0, -12.0, velocity_mps=0.7)]
    rng = np.random.default_rng(14)
    cube = point_target_cube(CONFIG, ARRAY, targets, noise_std=4.0, rng=rng)
    movers = detect_targets(cube, CONFIG, ARRAY, remove_static=True)
    assert len(movers) == 1 and movers[0].velocity_mps == pytest.approx(0.7, abs=0.03)
    assert len(detect_targets(cube, CONFIG, ARRAY, cfar_method="os")) == 2
    noise = point_target_cube(CONFIG, ARRAY, [], noise_std=4.0, rng=rng)
    assert detect_targets(noise, CONFIG, ARRAY) == []


def test_detection_json_and_bad_input():
    d = Detection(range_m=1.0, azimuth_rad=np.pi / 4, elevation_rad=0.0, velocity_mps=-1.0,
                  snr_db=20.0)
    assert d.to_json_dict() == {"range_m": 1.0, "azimuth_deg": 45.0, "elevation_deg": 0.0,
                                "velocity_mps": -1.0, "snr_db": 20.0}
    with pytest.raises(ValueError, match="does not match"):
        detect_targets(np.zeros((4, 12, 16, 256), np.complex64), CONFIG, ARRAY)
    with pytest.raises(ValueError, match="complex"):
        detect_targets(np.zeros((64, 12, 16, 256)), CONFIG, ARRAY)


def test_long_range_preset_far_targets():
    # The 60 m bucket of the paper (11.6 cm bins): other slope, rate and sample count.
    config = PRESETS["range-60m"].with_(n_loops=32)
    frame_centre_s = 0.5 * config.n_loops * config.loop_period_s
    v_mps = 0.4 * config.max_velocity_mps
    targets = [_target(24.0, -7.0), _target(51.5, 16.0, velocity_mps=v_mps)]
    rng = np.random.default_rng(15)
    cube = point_target_cube(config, ARRAY, targets, noise_std=2.0, rng=rng)
    detections = detect_targets(cube, config, ARRAY)
    assert len(detections) == 2
    for target in targets:
        p = position_at_m(target, frame_centre_s)
        range_m, azimuth_rad = np.linalg.norm(p), np.arctan2(p[0], p[1])
        found = min(detections, key=lambda d: abs(d.range_m - range_m))
        assert abs(found.range_m - range_m) <= 0.25 * config.range_resolution_m
        assert abs(np.rad2deg(found.azimuth_rad - azimuth_rad)) <= 0.2
        radial = np.asarray(target.velocity_mps, float)
        assert abs(found.velocity_mps - radial) <= 0.5 * config.velocity_resolution_mps


@pytest.mark.parametrize("remove_static", [False, True])
def test_fast_range_doppler_stage_equals_the_public_chain(remove_static):
    from metamoran.radar import detect as detect_module
    from metamoran.radar.processing import (
        doppler_fft,
        range_doppler_map,
        range_fft,
        remove_static_clutter,
    )

    config = CONFIG.with_(n_loops=16, n_samples=64, ramp_end_time_s=20e-6)
    rng = np.random.default_rng(16)
    shape = (16, 12, 16, 64)
    cube = (rng.standard_normal(shape) + 1j * rng.standard_normal(shape)).astype(np.complex64)
    cube += 3.0  # a static component for the removal to take out
    expected, _, _ = range_doppler_map(cube, config, remove_static=remove_static)
    for workers in (None, 2):
        spectrum, power = detect_module._range_doppler_power(
            cube, range_window="hann", doppler_window="hann", remove_static=remove_static,
            workers=workers)
        np.testing.assert_allclose(power, expected, rtol=1e-4, atol=1e-3 * expected.max())
    literal = doppler_fft(range_fft(remove_static_clutter(cube) if remove_static else cube))
    cells_d, cells_k = np.array([3, 0, 15]), np.array([5, 63, 20])  # fftshifted Doppler
    vectors = detect_module._doppler_vectors(spectrum, (cells_d - 8) % 16, cells_k)
    np.testing.assert_allclose(vectors, literal[cells_d, :, :, cells_k], rtol=1e-4, atol=1e-3)
