"""samples_diff.py OLD/results.json NEW/results.json: the depth targets of two published eval runs (`results.json` `samples`, no per-scene outcomes), paired by
(scenario, label, truth depth)."""
import json, sys
import numpy as np
def load(p):
    out = {}
    for s in json.load(open(p))["samples"]:
        if "depth_error_m" not in s or s["scenario"] not in ("depth-los", "depth-plos"):
            continue
        out[(s["scenario"], s["label"], round(s["truth_depth_m"], 4))] = (s["status"], s["depth_error_m"].get("metamoran"))
    return out
a, b = load(sys.argv[1]), load(sys.argv[2])
keys = sorted(set(a) & set(b)); print("paired", len(keys), "of", len(a), len(b))
def stats(d, ks):
    e = np.array([abs(d[k][1]) for k in ks if d[k][1] is not None])
    return f"ranged {e.size} within 2 m {int((e <= 2).sum())} gross {int((e > 2).sum())} median {np.median(e):.3f} mean {e.mean():.3f}"
for scen in (None, "depth-los", "depth-plos"):
    ks = [k for k in keys if scen is None or k[0] == scen]
    print(scen or "all", "old", stats(a, ks)); print(scen or "all", "new", stats(b, ks))
better = worse = 0
for k in keys:
    (sa, ea), (sb, eb) = a[k], b[k]
    if (ea is None) != (eb is None) or (ea is not None and abs(abs(ea) - abs(eb)) > 0.3):
        tag = "?" if ea is None or eb is None else ("better" if abs(eb) < abs(ea) else "worse")
        better += tag == "better"; worse += tag == "worse"
        print(" ", k, sa, ea and round(ea, 2), "->", sb, eb and round(eb, 2), tag)
print("better", better, "worse", worse)
