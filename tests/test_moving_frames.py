"""The frame-integrating moving detector (metamoran.fusion.moving.frames) and its plumbing:
consecutive frames through ``detect_moving``, the pipeline, the simulator and the CLIs."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fixtures.point_targets import PointTarget, point_target_cube
from metamoran.errors import InputError
from metamoran.fusion.moving import MovingDetection, detect_moving, moving_to_json
from metamoran.fusion.moving.frames import _frame_integrated_threshold, _frame_maxima
from metamoran.fusion.pipeline import PipelineOptions, run_pipeline
from metamoran.radar.array import mmwcas_array
from metamoran.radar.config import PRESETS
from metamoran.sim.bundle import simulated_capture

ARRAY = mmwcas_array()
CONFIG = PRESETS["range-320m"].with_(n_loops=16)  # 70 cm bins to 357 m, short frames

WEAK_AMPLITUDE = 0.0042
"""IF amplitude of the weak walker-speed target: 12.8 dB refined single-frame SNR (34.4 dB
at 0.05, scaled), between the two-frame statistic's 12.1 dB a frame and the coherent
cell's 13.6 dB threshold, so one frame finds it in about half of the noise draws."""


def _frames(amplitude, velocity_mps, n_frames, *, seed, range_m=200.0, azimuth_deg=5.0):
    """``n_frames`` consecutive frames of one point mover, the target advanced by its
    velocity times the frame period from each frame to the next, independent noise."""
    rng = np.random.default_rng(seed)
    az = math.radians(azimuth_deg)
    direction = np.array([math.sin(az), math.cos(az), 0.0])
    frames = []
    for f in range(n_frames):
        start_m = direction * (range_m + velocity_mps * f * CONFIG.frame_period_s)
        target = PointTarget(tuple(start_m), velocity_mps, amplitude)
        frames.append(point_target_cube(CONFIG, ARRAY, [target], noise_std=1.0, rng=rng))
    return np.stack(frames)


def test_frame_maxima_equal_the_literal_maximum_over_open_rows():
    rng = np.random.default_rng(0)
    powers = rng.exponential(size=(9, 5, 7)).astype(np.float32)
    open_rows = np.array([0, 1, 1, 0, 1, 1, 1, 0, 1], bool)
    np.testing.assert_array_equal(_frame_maxima(powers, open_rows),
                                  powers[open_rows].max(axis=0))


def test_threshold_holds_the_false_alarm_rate_of_summed_maxima():
    """Monte Carlo of the noise-only statistic: F = 2 frames, each the largest of 40
    Exp(1); the exceedance count at pfa = 1e-3 over 400 000 draws is binomial
    (mean 400, sd 20) and the threshold is exact up to its 0.01 grid rounding."""
    rng = np.random.default_rng(5)
    n_draws, pfa = 400_000, 1e-3
    statistic = sum(rng.exponential(size=(n_draws, 40)).max(axis=1) for _ in range(2))
    tau = _frame_integrated_threshold(pfa, n_frames=2, n_hypotheses=40)
    count = int(np.sum(statistic > tau))
    assert 400 - 5 * 20 <= count <= 400 + 4 * 20


def test_noise_only_frames_give_no_detection():
    rng = np.random.default_rng(12)
    shape = (2, CONFIG.n_loops, ARRAY.n_tx, ARRAY.n_rx, CONFIG.n_samples)
    for _ in range(2):
        noise = (rng.standard_normal(shape) + 1j * rng.standard_normal(shape)).astype(
            np.complex64)
        assert detect_moving(noise, CONFIG, ARRAY) == []


def test_two_frames_find_a_walker_speed_mover_one_frame_misses():
    """Noise draws 0 and 3 (of 8 tried: one frame found 4, two frames 6, four frames 7)."""
    for seed in (0, 3):
        frames = _frames(WEAK_AMPLITUDE, 1.4, 2, seed=seed)
        assert detect_moving(frames[0], CONFIG, ARRAY) == []
        (det,) = detect_moving(frames, CONFIG, ARRAY)
        assert det.frames_integrated == 2 and not det.doppler_integrated
        assert abs(det.range_m - 200.0) < 0.35  # half a range bin
        assert abs(math.degrees(det.azimuth_rad) - 5.0) < 0.3  # a fifth of the beam
        assert abs(det.velocity_mps - 1.4) < CONFIG.velocity_resolution_mps  # m right
        assert det.elevation_rad == 0.0 and det.snr_db > 13.0


def test_a_mover_one_frame_finds_is_not_reported_again():
    """Draw 1: the single-frame detection stands alone, with the same values."""
    frames = _frames(WEAK_AMPLITUDE, 1.4, 2, seed=1)
    (alone,) = detect_moving(frames[0], CONFIG, ARRAY)
    assert detect_moving(frames, CONFIG, ARRAY) == [alone]


def test_a_fast_car_migrating_between_frames_gives_one_detection():
    """30 m/s: 3 m (4.3 range bins) between the frames; the frame-integrated peaks on
    its path are the coherent detection's."""
    frames = _frames(0.05, 30.0, 2, seed=2, range_m=250.0, azimuth_deg=-12.0)
    single = detect_moving(frames[0], CONFIG, ARRAY)
    assert len(single) == 1
    assert detect_moving(frames, CONFIG, ARRAY) == single


def test_frames_axis_shape_is_checked():
    with pytest.raises(ValueError, match="radar cube shape"):
        detect_moving(np.zeros((2, 2, 12, 16, 8), np.complex64), CONFIG, ARRAY)
    with pytest.raises(ValueError, match="radar cube shape"):
        detect_moving(np.zeros((1, 1, 16, 12, 16, 8), np.complex64), CONFIG, ARRAY)


def test_json_marks_frame_integrated_detections_only():
    one = MovingDetection(200.0, 0.1, 0.0, 1.4, 14.0)
    two = MovingDetection(230.0, 0.1, 0.0, 1.4, 14.0, frames_integrated=2)
    first, second = moving_to_json([one, two])
    assert "frames_integrated" not in first and second["frames_integrated"] == 2


def test_pipeline_moving_frames_must_be_held_by_the_capture():
    capture = simulated_capture("radar-only", seed=1, index=0, lidar=False)
    with pytest.raises(InputError, match=r"radar frames .*expected frames 1\.\.2"):
        run_pipeline(capture, options=PipelineOptions(moving_frames=2))
    with pytest.raises(ValueError, match="moving_frames"):
        PipelineOptions(moving_frames=0)


def test_more_simulated_frames_leave_frames_0_and_1_bit_identical():
    two = simulated_capture("long-range-moving", seed=1, index=3, camera=False, lidar=False,
                            frames=(0, 1))
    three = simulated_capture("long-range-moving", seed=1, index=3, camera=False,
                              lidar=False, frames=(0, 1, 2), n_frames=3)
    for index in (0, 1):
        np.testing.assert_array_equal(two.frames.frame(index), three.frames.frame(index))
    assert three.frames.n_frames == 3 and three.config.n_frames == 3
    assert not np.array_equal(three.frames.frame(1), three.frames.frame(2))
    np.testing.assert_array_equal(three.radar_cubes(2)[1], three.frames.frame(2))


@pytest.mark.slow
def test_evaluation_scene_walker_at_241_m_is_found_only_with_four_frames():
    """Development seed 1, scene 64 of ``long-range-moving``: a walker at 241.5 m, in the
    1 m radar's two-ray lobe beyond its 181-216 m fade, its gait swinging through the
    frames (notes/long-range.md, session 12). One frame misses it; four frames (0.4 s)
    find it within a range bin and inside its span."""
    from metamoran.eval.scene import evaluate_scene

    spec = {"scenario": "long-range-moving", "seed": 1, "index": 64}
    (one,) = evaluate_scene(spec)["objects"]
    (four,) = evaluate_scene({**spec, "moving_frames": 4})["objects"]
    assert one["label"] == "person" and abs(one["truth_depth_m"] - 241.5) < 0.1
    assert not one["detected"]
    assert four["detected"] and abs(four["range_error_m"]) < 0.7
