"""Moving detections and movers (``mover_groups``) per long-range-moving scene.

    python notes/long-range/mover_counts.py SEED START STEP
    # session 12: 1 0 3 (the cars), 1 1 3 (the walkers), 1 2 3 (the signs)
"""
import sys

from metamoran.eval.scene import simulated_scene_capture
from metamoran.fusion.moving import moving_objects

seed, start, step = (int(a) for a in sys.argv[1:4])
total_d = total_m = 0
for index in range(start, 90, step):
    capture = simulated_scene_capture({"scenario": "long-range-moving", "seed": seed,
                                       "index": index})
    (truth,) = capture.truth
    entries = moving_objects(capture)
    movers = {e["mover"] for e in entries}
    total_d += len(entries)
    total_m += len(movers)
    print(f"{index:2d} {truth.label:9s} {truth.depth_m:6.1f} m: {len(entries)} detections, "
          f"{len(movers)} movers", flush=True)
print(f"total: {total_d} detections, {total_m} movers")
