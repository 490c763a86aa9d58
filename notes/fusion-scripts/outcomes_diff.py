"""Per-object depth-error changes between two `metamoran eval` runs (outcomes.json OLD NEW [threshold m]).

Session 10 (notes/fusion-accuracy.md): lists objects whose |error| changed by more than the
threshold (0.3 m), or that became ranged / unranged, with "better" / "worse"."""
import json, sys
import numpy as np
def load(p):
    out = {}
    for o in json.load(open(p))["outcomes"]:
        if not o["ok"]: continue
        r = o["result"]; s = r["spec"]
        for ob in r["objects"]:
            if "status" not in ob or "depth_error_m" not in ob: continue  # moving / radar-only records
            out[(s["scenario"], s["seed"], s["index"], ob["id"])] = (ob["status"], ob["depth_error_m"].get("metamoran"), ob["label"], ob["truth_depth_m"])
    return out
a, b = load(sys.argv[1]), load(sys.argv[2])
thr = float(sys.argv[3]) if len(sys.argv) > 3 else 0.3
better = worse = 0
for k in sorted(set(a) & set(b)):
    (sa, ea, lab, t), (sb, eb, _, _) = a[k], b[k]
    if (ea is None) != (eb is None) or (ea is not None and abs(abs(ea) - abs(eb)) > thr):
        tag = "?"
        if ea is not None and eb is not None: tag = "better" if abs(eb) < abs(ea) else "worse"
        better += tag == "better"; worse += tag == "worse"
        print(k, lab, round(t, 1), sa, ea and round(ea, 2), "->", sb, eb and round(eb, 2), tag)
def summ(d):
    e = np.array([abs(v[1]) for v in d.values() if v[1] is not None])
    return f"n={e.size} median {np.median(e):.3f} mean {e.mean():.3f}"
print("old", summ(a)); print("new", summ(b)); print("better", better, "worse", worse)
