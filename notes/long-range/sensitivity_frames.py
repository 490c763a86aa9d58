"""Cache the frames of the Session 4 sensitivity check (notes/long-range.md, Session 4).

Usage (from the tree root)::

    PYTHONPATH=src python notes/long-range/sensitivity_frames.py OUTDIR

Writes one pickle per frame: full ``long-range-moving`` scenes through
``fusion.moving.sweep._scenario_simulator`` (what ``sweep_detection_range`` simulates by default)
for the person every 10 m 150-260 m, the car at 300/305/310 m and the stop sign at
298/305 m, seeds 1 and 2; and 30 noise-only range-320m frames (the scene's radar preset,
no objects, thermal noise + int16 quantisation, seeds 101-130).
"""

from __future__ import annotations

import pickle
import sys
import time
from pathlib import Path

from metamoran.fusion.moving.sweep import _scenario_simulator
from metamoran.radar.array import mmwcas_array
from metamoran.sim.radar_signal import simulate_scene
from metamoran.sim.scenarios import make_scene, scene_config

JOBS = (
    [("person", float(r)) for r in range(150, 261, 10)]
    + [("car", r) for r in (300.0, 305.0, 310.0)]
    + [("stop sign", r) for r in (298.0, 305.0)]
)


def main(out_dir: str) -> None:
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    simulate = _scenario_simulator("long-range-moving")
    array = mmwcas_array()
    for seed in range(101, 131):
        path = out / f"noise_{seed}.pkl"
        if path.exists():
            continue
        scene = make_scene("long-range-moving", seed=seed, label="person", distance_m=200.0)
        config = scene_config(scene)
        empty = type(scene)(objects=(), ground_z_m=scene.ground_z_m, meta=scene.meta)
        cube = simulate_scene(empty, config=config, array=array, n_frames=1, seed=seed)[0]
        with open(path, "wb") as handle:
            pickle.dump(dict(cube=cube, config=config, array=array, seed=seed), handle)
        print("noise", seed, config.n_loops, config.n_samples, flush=True)
    for label, range_m in JOBS:
        for seed in (1, 2):
            path = out / f"{label.replace(' ', '_')}_{range_m:g}_{seed}.pkl"
            if path.exists():
                continue
            t0 = time.process_time()
            frame = simulate(label, range_m, seed)
            with open(path, "wb") as handle:
                pickle.dump(frame, handle)
            print(label, range_m, seed, f"{time.process_time() - t0:.1f} s", flush=True)


if __name__ == "__main__":
    main(sys.argv[1])
