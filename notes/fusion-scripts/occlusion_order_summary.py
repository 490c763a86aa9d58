"""Summary of occlusion_order_study.py rows: monocular ordering vs the true order by |ln ratio|.

occlusion_order_summary.py ROWS.json [...]   (notes/fusion-accuracy.md, Session 9)
"""
import json, sys
import numpy as np
rows = sum((json.load(open(p)) for p in sys.argv[1:]), [])
def rel(t, o, frac=0.03):
    gap = max(0.3, frac * t)
    return "front" if o < t - gap else "behind" if o > t + gap else "same"
print(len(rows))
lr = np.array([np.log(r["o_mono"] / r["t_mono"]) for r in rows])
truth = np.array([rel(r["t_true"], r["o_true"]) for r in rows])
for lo, hi in [(0.03, 0.1), (0.1, 0.2), (0.2, 0.3), (0.3, 0.5), (0.5, 9)]:
    sel = (lr > lo) & (lr <= hi)
    print(f"mono says behind, ln ratio {lo}-{hi}: n={sel.sum()} truth behind {np.sum(truth[sel]=='behind')} front {np.sum(truth[sel]=='front')}  carts {sum(1 for r,s in zip(rows,sel) if s and r['other']=='cart')}")
    sel = (lr < -lo) & (lr >= -hi)
    print(f"mono says front,  ln ratio {lo}-{hi}: n={sel.sum()} truth front {np.sum(truth[sel]=='front')} behind {np.sum(truth[sel]=='behind')}  carts {sum(1 for r,s in zip(rows,sel) if s and r['other']=='cart')}")
# true log ratio of carts
c = [np.log(r["o_true"]/r["t_true"]) for r in rows if r["other"]=="cart"]
print("cart true ln ratio quantiles", np.round(np.quantile(c,[0.1,0.5,0.9]),3))
lm = [np.log(r["t_mono"]/r["t_true"]) for r in rows]
print("target mono log error sd", np.std(lm).round(3))
