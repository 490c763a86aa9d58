"""Summary of occlusion_order_study.py rows: the order of each adjacent pair by the
monocular medians (assess_occlusion's rule) and by the ground-contact cue, against the
true order of the renderer's z-depth medians (notes/fusion-accuracy.md, session 20).

ground_contact_order_summary.py ROWS.json [...]   (rows of occlusion_order_study.py)"""
import json, sys
from collections import Counter
import numpy as np
rows = sum((json.load(open(p)) for p in sys.argv[1:]), [])
GROUND = {"car", "person", "cart"}

def rel(t, o, frac=0.03):
    gap = max(0.3, frac * t)
    return "front" if o < t - gap else "behind" if o > t + gap else "same"

def ground(r, margin, key="bottom"):
    t, o = r[f"t_{key}"], r[f"o_{key}"]
    if r["target"] not in GROUND or r["other"] not in GROUND:
        return None
    if max(t, o) >= r["height_px"] - 1:   # cut by the image's lower border
        return None
    return "front" if o > t + margin else "behind" if o < t - margin else "same"

def score(name, calls):
    c = Counter((call, truth) for call, truth in calls)
    right = c[("front", "front")] + c[("behind", "behind")]
    wrong = c[("front", "behind")] + c[("behind", "front")]
    print(f"  {name:28s} right {right:4d} wrong {wrong:4d} unordered {sum(v for (a, _), v in c.items() if a == 'same'):4d}"
          f"  (front->behind {c[('front','behind')]}, behind->front {c[('behind','front')]}, ordered-but-same {c[('front','same')] + c[('behind','same')]})")

for group, sel in [("all pairs", lambda r: True),
                   ("ground-standing pairs", lambda r: r["target"] in GROUND and r["other"] in GROUND),
                   ("cart pairs", lambda r: r["other"] == "cart"),
                   ("car or person with a cart", lambda r: r["other"] == "cart" and r["target"] != "stop sign"),
                   ("stop sign with a cart", lambda r: r["target"] == "stop sign" and r["other"] == "cart")]:
    rs = [r for r in rows if sel(r)]
    print(f"{group}: {len(rs)} pairs, true order {dict(Counter(rel(r['t_true'], r['o_true']) for r in rs))}")
    truth = [rel(r["t_true"], r["o_true"]) for r in rs]
    score("monocular medians", zip([rel(r["t_mono"], r["o_mono"]) for r in rs], truth))
    for m in (0, 1, 2, 4):
        calls = [ground(r, m) for r in rs]
        score(f"ground cue, margin {m} px", [(c, t) for c, t in zip(calls, truth) if c is not None])
    calls = [ground(r, 2, "bottom90") for r in rs]
    score("ground cue p90, margin 2 px", [(c, t) for c, t in zip(calls, truth) if c is not None])
    calls = [ground(r, 2, "bottom_true") for r in rs]
    score("ground cue, true masks, 2 px", [(c, t) for c, t in zip(calls, truth) if c is not None])
    # the combined rule (assess_occlusion): the cue where it orders, the medians elsewhere
    comb = []
    for r, t in zip(rs, truth):
        g = ground(r, 1)
        comb.append((g if g in ("front", "behind") else rel(r["t_mono"], r["o_mono"]), t))
    score("cue (1 px), else monocular", comb)
