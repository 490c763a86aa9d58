"""Benchmarks of the simulator: the radar's static fast path (issue 3), the
per-scene simulation cost of the evaluation (issue 6, ``simulate_eval_scene[...]``) and
the 4-frame moving captures of ``--moving-frames 4`` (issue 5,
``simulate_moving_frames[...]``).

``simulate_scene``: a 5,000-scatterer static scene for the full cascade (12 TX x 16 RX =
192 channels, 256 samples, 64 loops; TI's default profile), one frame with thermal noise
and int16 quantisation. Target: <= 2 s on the 2-core development machine. Baseline: the
literal sum of K x C x N complex exponentials on a 1/16 subset of the channels, scaled
up by 16 (what ``_sum_tones`` replaces: a finufft type-1 transform per channel for
static tones, series matrix products, direct or low-rank, for moving ones).
"""

from __future__ import annotations

import functools
import time

import numpy as np

from metamoran.radar.array import mmwcas_array
from metamoran.radar.config import PRESETS
from metamoran.sim.link_budget import DEFAULT_LINK_BUDGET
from metamoran.sim.radar_signal import quantize_int16, simulate_scene
from metamoran.sim.radar_signal.paths import _channel_tones
from metamoran.sim.scatterers import ScattererSet
from metamoran.sim.scene import Scene, SceneObject

try:
    from harness import median_cpu_seconds, median_seconds, record
except ImportError:  # run as a module from the repository root
    from benchmarks.harness import median_cpu_seconds, median_seconds, record

N_SCATTERERS = 5000
TARGET_S = 2.0


def _scene(rng: np.random.Generator) -> Scene:
    positions = np.column_stack([
        rng.uniform(-20, 20, N_SCATTERERS), rng.uniform(2, 14, N_SCATTERERS),
        rng.uniform(-1, 3, N_SCATTERERS)])
    amplitude = np.sqrt(10 ** rng.uniform(-3, 1, N_SCATTERERS)) * np.exp(
        2j * np.pi * rng.uniform(size=N_SCATTERERS))
    clutter = SceneObject(1, "building", scatterers=ScattererSet(positions, amplitude))
    return Scene(objects=(clutter,))


def _literal_subset_s(scene: Scene, config, array) -> float:
    """Seconds of the literal exponential sum over 12 of the 192 channels, x 16."""
    s = scene.objects[0].scatterers
    start = time.perf_counter()
    amplitude, omega, _ = _channel_tones(
        s.positions_m, s.velocities_mps, s.sqrt_rcs_m, array.tx_positions_m[:3],
        array.rx_positions_m[:4], config=config, budget=DEFAULT_LINK_BUDGET,
        delay_offset_s=np.zeros((3, 4)), gain=np.ones((3, 4)))
    n = np.arange(config.n_samples)
    amplitude = amplitude.reshape(len(s), -1).astype(np.complex64)
    omega = omega.reshape(len(s), -1)
    for c in range(amplitude.shape[1]):
        _ = amplitude[:, c] @ np.exp(1j * np.outer(omega[:, c], n)).astype(np.complex64)
    return (time.perf_counter() - start) * 16


def run() -> list[dict]:
    config = PRESETS["ti-default"]
    array = mmwcas_array()
    scene = _scene(np.random.default_rng(0))
    def once():
        return simulate_scene(scene, config=config, array=array, n_frames=1, seed=1,
                              occlusion_loss_db=0.0)

    median_s = median_seconds(once, repeat=5)
    cpu_start = time.process_time()
    once()
    cpu_s = time.process_time() - cpu_start  # all threads; robust to a loaded machine
    baseline_s = _literal_subset_s(scene, config, array)
    return [record("simulate_scene", median_s, baseline="literal exp sum (extrapolated)",
                   baseline_median_s=baseline_s, target_s=TARGET_S,
                   n_scatterers=N_SCATTERERS, channels=192, samples=config.n_samples,
                   loops=config.n_loops, cpu_s=cpu_s,
                   meets_target=bool(median_s <= TARGET_S))] + (
        _scene_simulation_records() + _moving_frames_records())


def _scene_simulation_records() -> list[dict]:
    """CPU seconds to produce one scene's capture for the evaluation, per scenario.

    Measured: :func:`metamoran.eval.scene.simulated_scene_capture` (in memory, frame 1,
    camera products only where scored, no RGB shading unless the pipeline reads it).
    Baseline: what the evaluation did before, ``simulate_capture`` into a temporary
    bundle, ``load_capture`` and reading frame 1. CPU time (``time.process_time``,
    single-threaded BLAS expected) in a warm process (imports and per-camera caches
    done), mean over scene indices 0 and 1.
    """
    import tempfile
    from pathlib import Path

    from metamoran.eval.scene import simulated_scene_capture
    from metamoran.io.capture import load_capture
    from metamoran.sim.bundle import simulate_capture
    from metamoran.sim.scenarios import SCENARIOS

    def eval_path(spec):
        simulated_scene_capture(spec).radar_cube()

    def bundle_path(spec):
        with tempfile.TemporaryDirectory(prefix="bench-sim-") as tmp:
            bundle = simulate_capture(spec["scenario"], Path(tmp) / "b", seed=spec["seed"],
                                      index=spec["index"])
            load_capture(bundle).radar_cube()

    def cpu_s(fn, spec):
        start = time.process_time()
        fn(spec)
        return time.process_time() - start

    eval_path({"scenario": "depth-los", "seed": 0, "index": 5})  # warm-up
    bundle_path({"scenario": "depth-los", "seed": 0, "index": 5})
    records = []
    for scenario in SCENARIOS:
        specs = [{"scenario": scenario, "seed": 0, "index": i} for i in (0, 1)]
        fast = float(np.mean([cpu_s(eval_path, s) for s in specs]))
        slow = float(np.mean([cpu_s(bundle_path, s) for s in specs]))
        records.append(record(f"simulate_eval_scene[{scenario}]", fast,
                              baseline="simulate_capture bundle + load_capture",
                              baseline_median_s=slow, clock="process_time (CPU s)",
                              target_s=1.2 if scenario.startswith("depth") else None,
                              n_scenes=len(specs)))
    return records


def _moving_frames_records() -> list[dict]:
    """CPU seconds of a 4-frame ``long-range-moving`` cube (walker and car at 200 m, seed
    1), from the scene to the (frames, loops, tx, rx, samples) array the detector takes.

    Measured: ``simulate_scene(n_frames=4)`` (quantised in place) and
    :meth:`metamoran.types.Capture.radar_cubes` over its frames (one preallocated array).
    Baseline: the same samples the way session 13 made them, a quantised copy of the
    float cube (:func:`quantize_int16`) and ``np.stack`` of the frames' copies. The two
    give identical bytes (checked first, which also warms both paths up). CPU time,
    median of 3.
    """
    from metamoran.sim.scenarios import make_scene, scene_config

    records = []
    for label in ("person", "car"):
        scene = make_scene("long-range-moving", seed=1, label=label, distance_m=200.0)
        config = scene_config(scene)
        measured = functools.partial(_frames_in_one_array, scene, config)
        baseline = functools.partial(_frames_stacked_from_a_quantised_copy, scene, config)
        if measured().tobytes() != baseline().tobytes():
            raise AssertionError(f"4-frame {label} cubes differ between the two paths")
        records.append(record(
            f"simulate_moving_frames[{label}]", median_cpu_seconds(measured, repeat=3, warmup=0),
            baseline="quantised copy + np.stack (session 13)",
            baseline_median_s=median_cpu_seconds(baseline, repeat=3, warmup=0),
            clock="process_time (CPU s)", frames=4, distance_m=200.0))
    return records


def _frames_in_one_array(scene, config) -> np.ndarray:
    from pathlib import Path

    from metamoran.sim.bundle import SimulatedFrames
    from metamoran.types import Capture

    cube = simulate_scene(scene, config=config, n_frames=4, seed=0)
    capture = Capture(root=Path("<benchmark>"), config=config, array=mmwcas_array(),
                      frames=SimulatedFrames(cube, (0, 1, 2, 3), 4), frame_index=0)
    return capture.radar_cubes(4)


def _frames_stacked_from_a_quantised_copy(scene, config) -> np.ndarray:
    cube = quantize_int16(simulate_scene(scene, config=config, n_frames=4, seed=0,
                                         quantize=False))
    return np.stack([frame.copy() for frame in cube])
