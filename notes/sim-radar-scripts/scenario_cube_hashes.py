"""SHA-256 of the radar cubes of one scene of every scenario, as the evaluation simulates
them (1, 2 and 4 frames), plus a mismatched, partly empty, frame-selected
``simulate_frames`` call: run on two code versions to check that a refactor of the
simulator changes nothing.

    PYTHONPATH=src python notes/sim-radar-scripts/scenario_cube_hashes.py
"""
import hashlib

import numpy as np

from metamoran.eval.scene import simulated_scene_capture
from metamoran.sim.radar_signal import random_channel_mismatch, scene_scatterers, simulate_frames
from metamoran.sim.scenarios import SCENARIOS, make_scene, scene_config

for scenario in SCENARIOS:
    spec = {"scenario": scenario, "seed": 3, "index": 1}
    for frames in (1, 2, 4):
        spec["moving_frames"] = frames
        capture = simulated_scene_capture(spec)
        cube = capture.radar_cube() if frames == 1 else capture.radar_cubes(frames)
        digest = hashlib.sha256(np.ascontiguousarray(cube).tobytes()).hexdigest()
        print(scenario, frames, digest[:16], flush=True)
scene = make_scene("long-range-moving", seed=2, label="person", distance_m=120.0)
config = scene_config(scene)
cube = simulate_frames(scene_scatterers(scene), config=config, n_frames=3,
                       rng=np.random.default_rng(5),
                       mismatch=random_channel_mismatch(np.random.default_rng(6)),
                       empty_leading_loops=(32, 0, 0), keep_frames=(2, 0))
print("simulate_frames", hashlib.sha256(cube.tobytes()).hexdigest()[:16])
