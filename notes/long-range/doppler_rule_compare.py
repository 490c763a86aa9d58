"""Old vs new Doppler-depth rule on one pipeline run per scene (session 19).

compare_rules.py OUT.json OFFSET_M|none SCENARIO:SEED:INDEX ...
OFFSET_M: a walker added that far behind the target (negative: in front), as
notes/long-range/mover_behind_static.py does; 'none': the scene as it is.
Rows: every segmented car/person/sign with truth: final depth/status under each rule.
"""
import copy
import json
import sys

import numpy as np

import metamoran.fusion.association as assoc
import metamoran.sim.bundle as bundle
from metamoran.fusion.pipeline import run_pipeline
from metamoran.sim import scenarios
from metamoran.sim.scene import Scene

offset = sys.argv[2]
original_make_scene = scenarios.make_scene


def with_walker(name, *, seed, index=0, **kwargs):
    scene = original_make_scene(name, seed=seed, index=index, **kwargs)
    target = next(o for o in scene.objects if o.instance_id == scene.meta["target_id"])
    centre = np.asarray(target.scatterers.positions_m).reshape(-1, 3).mean(axis=0)
    direction = centre[:2] / np.linalg.norm(centre[:2])
    xy = centre[:2] + float(offset) * direction
    rng = np.random.default_rng([int(seed), int(index), 777])
    walker = scenarios._build(
        scenarios.obj_builders.make_person, max(o.instance_id for o in scene.objects) + 1,
        scenarios._ground_point(*xy), lam=bundle.scene_config(scene).wavelength_m, rng=rng,
        yaw_rad=float(np.arctan2(direction[0], direction[1])),
        velocity_mps=1.4 * np.array([direction[0], direction[1], 0.0]), of_interest=False)
    return Scene(scene.objects + (walker,), ground_z_m=scene.ground_z_m, name=scene.name,
                 meta=scene.meta)


if offset != "none":
    bundle.make_scene = with_walker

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
    for old, new in zip(captured["old"], captured["new"]):
        t = truths.get(int(old.id))
        if t is None or old.label not in ("car", "person", "stop sign"):
            continue
        row = {"item": item, "id": int(old.id), "label": old.label, "truth_m": t.depth_m,
               "moving": bool(t.moving), "of_interest": int(old.id) == int(cap.truth[0].id),
               "old": [old.status, old.depth_m, old.confidence],
               "new": [new.status, new.depth_m, new.confidence],
               "static": new.diagnostics.get("static_choice") or old.diagnostics.get("static_choice")}
        rows.append(row)
        if row["old"] != row["new"]:
            print("CHANGED", row, flush=True)
    print(item, flush=True)
json.dump(rows, open(sys.argv[1], "w"), indent=1, default=float)
