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


def test_frames_the_recorder_left_zero_give_no_detection_and_no_warning():
    """A lost frame is left zero (a TDA2 card's incomplete first frame): nothing to
    detect, and no 0 / 0 in the normalised powers, alone or beside a noise frame."""
    import warnings

    shape = (CONFIG_320M.n_loops, ARRAY.n_tx, ARRAY.n_rx, CONFIG_320M.n_samples)
    zero = np.zeros(shape, np.complex64)
    rng = np.random.default_rng(12)
    noise = (rng.standard_normal(shape) + 1j * rng.standard_normal(shape)).astype(np.complex64)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert detect_moving(zero, CONFIG_320M, ARRAY) == []
        assert detect_moving(np.stack([zero, noise]), CONFIG_320M, ARRAY) == []
        assert detect_moving(np.stack([noise, zero]), CONFIG_320M, ARRAY) == []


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
    from metamoran.fusion.moving.figures import plot_range_doppler, plot_snr_vs_range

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


def _literal_beam_powers(spectrum, config, array):
    """Reference for ``_beam_powers``: one placement and FFT per aliasing integer.

    For every Doppler bin and aliasing integer the channels are TDM-corrected with the
    full velocity ``v_measured + 2 m v_max``, summed per virtual azimuth position and
    FFT-ed over the positions; the per-beam maximum over ``m`` is kept.
    """
    from metamoran.radar.processing import tx_slot_delays_s

    grid = array.virtual_grid_index
    row0 = [t for t in range(array.n_tx) if np.all(grid[t, :, 1] == 0)]
    positions = grid[..., 0] - min(grid[t, :, 0].min() for t in row0)
    n_fft = int(2 ** math.ceil(math.log2(positions.max() + 1)))
    n_doppler, n_tx, n_rx, n_range = spectrum.shape
    delays_s = tx_slot_delays_s(config, n_tx)
    n_slots = len(config.tx_order)
    best = np.zeros((n_doppler, n_range, n_fft))
    for d in range(n_doppler):
        measured = (d - n_doppler // 2) * config.velocity_resolution_mps
        for m in range(-(n_slots // 2), n_slots - n_slots // 2):
            velocity = measured + 2 * m * config.max_velocity_mps
            phase = np.exp(-4j * np.pi * velocity * delays_s / config.wavelength_m)
            ula = np.zeros((n_fft, n_range), dtype=complex)
            for t in range(n_tx):
                for r in range(n_rx):
                    ula[positions[t, r]] += spectrum[d, t, r] * phase[t]
            power = np.abs(np.fft.fft(ula, axis=0)) ** 2
            best[d] = np.maximum(best[d], power.T)
    return best


def test_fast_beam_powers_equal_the_literal_computation(multi_target_scene):
    from metamoran.fusion.moving import detection_map
    from metamoran.fusion.moving.beams import _beam_powers
    from metamoran.radar.processing import doppler_fft, range_fft, remove_static_clutter

    _, cube = multi_target_scene
    spectrum = doppler_fft(remove_static_clutter(range_fft(cube[..., :64], window="boxcar")),
                           window="boxcar")
    config = CONFIG_320M.with_(n_samples=64)
    fast = _beam_powers(spectrum, config, ARRAY)
    literal = _literal_beam_powers(spectrum, config, ARRAY)
    assert fast.shape == literal.shape
    assert np.max(np.abs(fast - literal)) < 1e-5 * literal.max()
    power, velocity_mps, range_m = detection_map(cube, CONFIG_320M, ARRAY)
    assert power.shape == (CONFIG_320M.n_loops, CONFIG_320M.n_samples)


def _doppler_spread_target(per_bin_snr: float, n_lines: int, rng_seed: int):
    """A walker-like target: ``n_lines`` on-bin Doppler lines at one position.

    Each line's amplitude gives it ``per_bin_snr`` coherent SNR over one beam:
    ``|A|^2 n_samples n_loops n_channels / noise_std^2`` (range, Doppler and channel
    gains of a point target on its bin, rectangular windows).
    """
    config = CONFIG_320M
    gain = config.n_samples * config.n_loops * ARRAY.n_tx * ARRAY.n_rx
    amplitude = math.sqrt(per_bin_snr / gain)
    rng = np.random.default_rng(rng_seed)
    step = config.velocity_resolution_mps
    lines = [
        _target(150.0, 5.0, (j + 1) * step, amplitude * np.exp(2j * np.pi * rng.uniform()))
        for j in range(n_lines)
    ]
    return point_target_cube(config, ARRAY, lines, noise_std=1.0, rng=rng)


def test_doppler_integration_finds_a_spread_target_the_coherent_detector_misses():
    # 12 lines of nominal 10 dB each (about 7.3 dB after the range-straddle and beam-
    # scalloping losses of 150 m / 5 deg): every cell ~6 dB under the coherent threshold
    # (13.2 dB for this frame); summed energy ~65 over the 15-bin window's noise mean
    # of 46.5 and threshold 78.7 (std of the noise sum 4.8)
    cube = _doppler_spread_target(per_bin_snr=10.0, n_lines=12, rng_seed=21)
    assert detect_moving(cube, CONFIG_320M, ARRAY, integrate_doppler=False) == []
    (det,) = detect_moving(cube, CONFIG_320M, ARRAY)
    assert det.doppler_integrated
    assert abs(det.range_m - 150.0) < CONFIG_320M.range_resolution_m
    assert abs(math.degrees(det.azimuth_rad) - 5.0) < 0.5
    nominal_db = 10 * math.log10(12 * 10.0)
    assert nominal_db - 4.5 < det.snr_db < nominal_db + 1.0


def test_integrated_statistic_of_noise_stays_under_its_threshold():
    """Noise-only frames: the largest integrated sum is below the derived threshold."""
    from metamoran.fusion.moving.beams import (
        _beam_noise_power,
        _beam_powers,
        _channel_noise_power,
    )
    from metamoran.fusion.moving.coherent import _allowed_cells
    from metamoran.fusion.moving.integrated import _harmonic_number
    from metamoran.radar.cfar import max_exponential_sum_threshold
    from metamoran.radar.processing import doppler_fft, range_fft, remove_static_clutter

    config = CONFIG_320M
    rng = np.random.default_rng(5)
    shape = (config.n_loops, ARRAY.n_tx, ARRAY.n_rx, config.n_samples)
    n_window = config.n_loops - 1
    tau = max_exponential_sum_threshold(0.01 / (config.n_samples * 128), n_integrated=n_window,
                                        n_max=12)
    for _ in range(3):
        noise = (rng.standard_normal(shape) + 1j * rng.standard_normal(shape)) / math.sqrt(2)
        spectrum = doppler_fft(remove_static_clutter(range_fft(noise, window="boxcar")),
                               window="boxcar")
        n_channels = ARRAY.n_tx * ARRAY.n_rx
        powers = _beam_powers(spectrum, config, ARRAY)
        beam_noise = _beam_noise_power(powers, 12)
        # the two noise estimates agree (beam-power median vs channel-power median)
        ratio = beam_noise / (n_channels * _channel_noise_power(spectrum))
        assert np.median(ratio) == pytest.approx(1.0, abs=0.02)
        powers /= beam_noise[None, :, None]
        allowed = _allowed_cells(powers.shape[:2], config, min_range_m=1.0,
                                 zero_doppler_guard_bins=0)
        sums = (powers * allowed.any(axis=1)[:, None, None]).sum(axis=0)
        # the noise model holds: mean of the sum = K * H_12 (max of 12 Exp(1) per bin)
        assert np.mean(sums) == pytest.approx(n_window * _harmonic_number(12), rel=0.03)
        assert sums[allowed.any(axis=0)].max() < tau


def _ranged(depth_m, azimuth_deg, confidence, *, window=(5.0, 150.0), label="car"):
    obj = ObjectResult(1, label, "ok", depth_m=depth_m, azimuth_deg=azimuth_deg,
                       confidence=confidence, monocular_depth_m=depth_m)
    dense = np.array([[0.0, depth_m, 0.0], [0.5, depth_m + 1.0, 0.0]])
    obj.points_m = dense
    obj.diagnostics.update({"search_window_m": window, "dense_m": dense})
    return obj


def test_a_weak_static_depth_gives_way_to_the_mover_in_its_span():
    from metamoran.fusion.association import DOPPLER_DEPTH_CONFIDENCE, STATIC_CONFIDENCE_KEPT

    obj = _ranged(44.0, (-9.0, -7.0), STATIC_CONFIDENCE_KEPT - 0.2)
    applied = apply_doppler_depths([obj], [_det(56.3, -8.3, snr_db=40.0)])
    assert len(applied) == 1 and obj.status == "ok" and obj.depth_m == pytest.approx(56.3)
    assert obj.confidence == DOPPLER_DEPTH_CONFIDENCE
    assert "the static path, blind to movers, gave 44.00 m" in obj.notes[-1]
    assert obj.diagnostics["static_choice"]["depth_m"] == 44.0
    # the static depth image moved radially by the 12.3 m, its shape kept
    np.testing.assert_allclose(np.linalg.norm(obj.points_m, axis=1),
                               np.hypot([0.0, 0.5], [44.0, 45.0]) + 12.3)


def test_a_confident_static_depth_or_a_detection_outside_the_window_is_kept():
    from metamoran.fusion.association import STATIC_CONFIDENCE_KEPT

    confident = _ranged(44.0, (-9.0, -7.0), STATIC_CONFIDENCE_KEPT)
    outside = _ranged(44.0, (-9.0, -7.0), 0.3, window=(30.0, 50.0))
    same = _ranged(55.0, (-9.0, -7.0), 0.3)  # within a car's extent: one reflector
    for obj in (confident, outside, same):
        before = obj.depth_m
        assert apply_doppler_depths([obj], [_det(56.3, -8.3)]) == []
        assert obj.depth_m == before and obj.notes == []


def test_one_mover_several_doppler_lines_is_taken_by_one_object():
    from metamoran.fusion.moving import mover_groups

    walker = [_det(50.0, 2.0, snr_db=20.0), _det(50.4, 2.3, snr_db=18.0),
              _det(49.8, 1.9, snr_db=15.0)]
    movers = mover_groups(walker, CONFIG_320M, ARRAY)
    assert len(set(movers)) == 1
    assert len(set(mover_groups([*walker, _det(60.0, 2.0)], CONFIG_320M, ARRAY))) == 2

    def objects():
        return [ObjectResult(1, "person", "not_found", azimuth_deg=(1.5, 2.5)),
                ObjectResult(2, "car", "not_found", azimuth_deg=(1.0, 3.5))]

    first, second = objects()
    applied = apply_doppler_depths([first, second], walker, movers=movers)
    assert len(applied) == 1 and [first.status, second.status].count("ok") == 1
    first, second = objects()  # without the movers each line is a mover of its own
    assert len(apply_doppler_depths([first, second], walker)) == 2
    with pytest.raises(ValueError, match="movers has 2 entries for 3 detections"):
        apply_doppler_depths(objects(), walker, movers=movers[:2])


@pytest.mark.slow
def test_a_moving_car_in_view_is_ranged_by_doppler_not_by_the_clutter_behind():
    from metamoran.fusion.pipeline import run_pipeline
    from metamoran.sim.bundle import simulated_capture

    capture = simulated_capture("long-range-moving", seed=41, index=0, image=False)
    (truth,) = capture.truth
    (obj,) = run_pipeline(capture).objects
    assert truth.moving and obj.id == truth.id and obj.status == "ok"
    static_m = obj.diagnostics["static_choice"]["depth_m"]
    assert abs(static_m - truth.depth_m) > 5.0  # the zero-Doppler data holds no mover
    assert abs(obj.depth_m - truth.depth_m) < 1.0
    assert obj.notes[-1].startswith("depth from Doppler detection")
