"""Per object of the bystander depth scenes (every car, person and sign ranged): the size
floor (span_depth_bounds_m) against the configuration's search reach, with truth, status
and depth (notes/fusion-accuracy.md, Session 9).

PYTHONPATH=src size_floor_study.py OUT.json depth-los:SEED depth-plos:SEED ...
"""
import json, sys
import numpy as np
import metamoran.fusion.pipeline as P
from metamoran.sim.bundle import simulated_capture
from metamoran.eval.scene import BYSTANDER_SCENE_EVERY
rec = {}
orig = P._span_bounds
def hooked(capture, target, occlusion):
    b = orig(capture, target, occlusion); rec[target.instance.id] = b; return b
P._span_bounds = hooked
rows = []
out = sys.argv[1]
for spec in sys.argv[2:]:
    scen, seed = spec.split(":")
    for idx in range(0, 73, BYSTANDER_SCENE_EVERY):
        cap = simulated_capture(scen, seed=int(seed), index=idx, image=False, lidar=False)
        ids = tuple(t.id for t in cap.truth)
        rec.clear()
        res = P.run_pipeline(cap, options=P.PipelineOptions(object_ids=ids))
        reach = 0.98 * cap.config.max_range_m
        truth = {t.id: t for t in cap.truth}
        for o in res.objects:
            t = truth.get(o.id)
            if t is None: continue
            b = rec.get(o.id)
            rows.append(dict(scene=f"{scen}:{seed}:{idx}", label=t.label, truth=t.depth_m, status=o.status,
                             depth=o.depth_m, floor=None if b is None else b[0], reach=reach,
                             passband=cap.config.if_passband_range_m, conf=o.confidence,
                             target=(t.id == cap.truth[0].id)))
        json.dump(rows, open(out, "w"))
print(len(rows))
