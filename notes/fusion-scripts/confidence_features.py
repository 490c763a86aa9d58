"""Per-object features of the pipeline's depth choice and whether the depth is gross
(> 2 m off), for every segmented car / person / sign (targets and bystanders):

confidence_features.py OUT.json SCENARIO:SEED:INDEX ...   (PYTHONPATH=src)
"""
import json
import math
import sys

import numpy as np
from scipy.signal import find_peaks

from metamoran.fusion.geometry import mask_cut_by_frame
from metamoran.fusion.pipeline import PipelineOptions, run_pipeline
from metamoran.sim.bundle import object_truth, simulated_capture
from metamoran.sim.scenarios import make_scene

KINDS = ("car", "person", "stop sign")
RULES = ("strongest peak", "closer peak", "farther peak", "peak behind the occluder",
         "strongest unexplained peak")


def rule_of(notes):
    for note in reversed(notes):
        for rule in RULES:
            if note.startswith(rule):
                return rule
    return "other"


def runner_up_ratio(mf, depth_m, apart_m):
    """Largest raw-P(d) local maximum more than ``apart_m`` from the chosen depth, over
    P(d) at the chosen depth."""
    p = mf.power
    k = int(np.argmin(np.abs(mf.depths_m - depth_m)))
    peaks, _ = find_peaks(np.concatenate(([0.0], p, [0.0])))
    peaks = peaks - 1
    far = peaks[np.abs(mf.depths_m[peaks] - depth_m) > apart_m]
    if far.size == 0 or p[k] <= 0:
        return 0.0
    return float(p[far].max() / p[k])


rows = []
for item in sys.argv[2:]:
    scen, seed, idx = item.split(":")
    cap = simulated_capture(scen, seed=int(seed), index=int(idx), image=False)
    scene = make_scene(scen, seed=int(seed), index=int(idx))
    t_mid = cap.truth[0].extra["time_s"]
    masks = {inst.id: inst.mask for inst in cap.segmentation.instances}
    res = run_pipeline(cap, options=PipelineOptions())
    by_id = {int(o.id): o for o in res.objects}
    resolution = cap.config.range_resolution_m
    for obj in scene.objects:
        if obj.label not in KINDS or obj.instance_id not in masks:
            continue
        if mask_cut_by_frame(masks[obj.instance_id]):
            continue
        o = by_id.get(obj.instance_id)
        if o is None or o.status != "ok":
            continue
        t = object_truth(scene, obj, time_s=t_mid)
        mf = o.diagnostics["matched_filter"]
        occ = o.diagnostics["occlusion"]
        mono = o.monocular_depth_m
        rows.append({
            "item": item, "id": obj.instance_id, "label": obj.label,
            "target": bool(obj.of_interest), "truth": t.depth_m,
            "err": float(o.depth_m - t.depth_m), "confidence": o.confidence,
            "z": float(o.diagnostics["score"]), "rule": rule_of(o.notes),
            "truncated": bool(occ.truncated),
            "log_depth_over_mono": math.log(o.depth_m / mono) if mono else 0.0,
            "mono_over_passband": (mono or 0.0) / cap.config.if_passband_range_m,
            "runner_up": runner_up_ratio(mf, o.depth_m, 3 * resolution),
            "depth_m": o.depth_m, "resolution_m": resolution,
        })
    print(item, flush=True)
json.dump(rows, open(sys.argv[1], "w"), indent=1)
