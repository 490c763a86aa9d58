"""Within-2-m / gross / median / mean depth error of paired `metamoran eval` runs.

Usage: outcomes_summary.py OLD1 NEW1 [OLD2 NEW2 ...] (outcomes.json paths); pools the
pairs over the objects present in both (Session 10, notes/fusion-accuracy.md). Depth
scenes list their target only, so every object counted is a target.
"""
import json, sys
import numpy as np


def load(path):
    out = {}
    for o in json.load(open(path))["outcomes"]:
        if not o["ok"]:
            continue
        r = o["result"]; s = r["spec"]
        for ob in r["objects"]:
            if "status" not in ob or "depth_error_m" not in ob:
                continue  # moving / radar-only / reflectivity records
            out[(s["scenario"], s["seed"], s["index"], ob["id"])] = ob["depth_error_m"].get("metamoran")
    return out


def stats(d, keys):
    e = np.array([abs(d[k]) for k in keys if d[k] is not None])
    return (f"n={len(keys)} ranged {e.size} within 2 m {int((e <= 2).sum())} gross "
            f"{int((e > 2).sum())} median {np.median(e):.3f} mean {e.mean():.3f}")


old, new = {}, {}
for i in range(1, len(sys.argv), 2):
    old.update(load(sys.argv[i])); new.update(load(sys.argv[i + 1]))
keys = sorted(set(old) & set(new))
print("old", stats(old, keys)); print("new", stats(new, keys))
for scenario in sorted({k[0] for k in keys}):
    part = [k for k in keys if k[0] == scenario]
    print(f"  {scenario} old", stats(old, part)); print(f"  {scenario} new", stats(new, part))
