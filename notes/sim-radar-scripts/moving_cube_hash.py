"""SHA-256 of the 2-frame cubes of a long-range-moving person (seed 1) and car (seed 2)
scene at 150 m: run on two code versions to check that a refactor changes nothing.

    python notes/sim-radar-scripts/moving_cube_hash.py   # session 12: 11898be4...fee9
"""
import hashlib, sys
import numpy as np
from metamoran.sim.scenarios import make_scene, scene_config
from metamoran.sim.radar_signal import simulate_scene
h = hashlib.sha256()
for seed, label in ((1, "person"), (2, "car")):
    scene = make_scene("long-range-moving", seed=seed, label=label, distance_m=150.0)
    cube = simulate_scene(scene, config=scene_config(scene), n_frames=2, seed=0)
    h.update(np.ascontiguousarray(cube).tobytes())
print(h.hexdigest())
