"""Old vs new Doppler-depth rule on one pipeline run per scene (session 19).

compare_rules.py OUT.json OFFSET_M|none SCENARIO:SEED:INDEX ...
OFFSET_M: a walker added that far behind the target (negative: in front), by
notes/long-range/mover_behind_static.py's walker_added; 'none': the scene as it is.
Rows: every segmented car/person/sign with truth: final depth/status under each rule.
Needs session19-nearer-mover.patch applied (its ``nearer_mover_replaces`` keyword).
"""
import copy
import json
import sys
from pathlib import Path

import metamoran.fusion.association as assoc
import metamoran.sim.bundle as bundle
from metamoran.fusion.pipeline import run_pipeline
from metamoran.sim import scenarios

sys.path.insert(0, str(Path(__file__).resolve().parent))
from mover_behind_static import walker_added  # noqa: E402  (the walker of session 8)

offset = sys.argv[2]
if offset != "none":
    bundle.make_scene = walker_added(scenarios.make_scene, float(offset))

original_apply = assoc.apply_doppler_depths
captured = {}


def capturing(objects, detections, **kw):
    for name, flag in (("old", False), ("new", True)):
        copies = copy.deepcopy(objects)
        original_apply(copies, detections, nearer_mover_replaces=flag, **kw)
        captured[name] = copies
    return original_apply(objects, detections, nearer_mover_replaces=False, **kw)


assoc.apply_doppler_depths = capturing
rows = []
for item in sys.argv[3:]:
    scen, seed, idx = item.split(":")
    captured.clear()
    cap = bundle.simulated_capture(scen, seed=int(seed), index=int(idx), image=False)
    truths = {int(t.id): t for t in cap.truth or ()}
    if offset == "none":
        truths.update({int(t.id): t for t in bundle.bystander_truths(
            scen, seed=int(seed), index=int(idx))})
    run_pipeline(cap)
    if not captured:
        continue
    for old, new in zip(captured["old"], captured["new"], strict=True):
        t = truths.get(int(old.id))
        if t is None or old.label not in ("car", "person", "stop sign"):
            continue
        row = {"item": item, "id": int(old.id), "label": old.label, "truth_m": t.depth_m,
               "moving": bool(t.moving), "of_interest": int(old.id) == int(cap.truth[0].id),
               "old": [old.status, old.depth_m, old.confidence],
               "new": [new.status, new.depth_m, new.confidence],
               "static": (new.diagnostics.get("static_choice")
                          or old.diagnostics.get("static_choice"))}
        rows.append(row)
        if row["old"] != row["new"]:
            print("CHANGED", row, flush=True)
    print(item, flush=True)
json.dump(rows, open(sys.argv[1], "w"), indent=1, default=float)
