"""CPU seconds to simulate a 4-frame long-range-moving walker scene at 200 m (seeds 1-3).

    python notes/sim-radar-scripts/walker_sim_cost.py
"""
import time
import numpy as np
from metamoran.sim.scenarios import make_scene, scene_config
from metamoran.sim.radar_signal import simulate_scene
ts=[]
for seed in (1,2,3):
    scene = make_scene("long-range-moving", seed=seed, label="person", distance_m=200.0)
    config = scene_config(scene)
    t=time.process_time()
    simulate_scene(scene, config=config, n_frames=4, seed=0)
    ts.append(time.process_time()-t)
print("cpu s per 4-frame walker scene", np.round(ts,2), "median", np.median(ts))
