"""Depth errors for *every* segmented car / person / stop sign of simulated scenes,
not only the scene's target (truth.json holds the target only; the others' truth is
computed here with sim.bundle.object_truth).

bystanders.py OUT.json SCENARIO:SEED:INDEX ...   (PYTHONPATH=src)
Objects whose mask touches the image border are skipped (their truth would need the
in-view part only).
"""
import json
import sys

import numpy as np

from metamoran.fusion.pipeline import PipelineOptions, run_pipeline
from metamoran.sim.bundle import object_truth, simulated_capture
from metamoran.sim.scenarios import make_scene

KINDS = ("car", "person", "stop sign")


def touches_border(mask):
    return bool(mask[0].any() or mask[-1].any() or mask[:, 0].any() or mask[:, -1].any())


rows = []
for item in sys.argv[2:]:
    scen, seed, idx = item.split(":")
    cap = simulated_capture(scen, seed=int(seed), index=int(idx), image=False)
    scene = make_scene(scen, seed=int(seed), index=int(idx))
    t_mid = cap.truth[0].extra.get("time_s", 0.0) if cap.truth else 0.0
    masks = {inst.id: inst.mask for inst in cap.segmentation.instances}
    res = run_pipeline(cap, options=PipelineOptions())
    by_id = {int(o.id): o for o in res.objects}
    for obj in scene.objects:
        if obj.label not in KINDS or obj.instance_id not in masks:
            continue
        if touches_border(masks[obj.instance_id]):
            continue
        t = object_truth(scene, obj, time_s=t_mid)
        o = by_id.get(obj.instance_id)
        rows.append({
            "item": item, "id": obj.instance_id, "label": obj.label,
            "target": bool(obj.of_interest), "truth": t.depth_m, "los": bool(t.los),
            "visible": t.extra["visible_fraction"],
            "passband_range_m": cap.config.if_passband_range_m,
            "status": None if o is None else o.status,
            "mono": None if o is None else o.monocular_depth_m,
            "confidence": None if o is None else o.confidence,
            "window_m": None if o is None or "matched_filter" not in o.diagnostics else [float(o.diagnostics["matched_filter"].depths_m[0]), float(o.diagnostics["matched_filter"].depths_m[-1])],
            "err": None if o is None or o.depth_m is None else float(o.depth_m - t.depth_m),
            "why": [] if o is None else list(o.notes),
        })
    print(item, flush=True)
json.dump(rows, open(sys.argv[1], "w"), indent=1)
