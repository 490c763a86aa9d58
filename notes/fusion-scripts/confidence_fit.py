"""Fit / test a logistic model of P(depth within 2 m) on confidence_features.py rows.

confidence_fit.py fit OUT_MODEL.json TRAIN.json [...]
confidence_fit.py test MODEL.json TEST.json [...]
"""
import json
import math
import sys

import numpy as np
from sklearn.linear_model import LogisticRegression
from sklearn.metrics import brier_score_loss, roc_auc_score

from metamoran.fusion.confidence import CONFIDENCE_FEATURES

RULES = ("closer peak", "farther peak", "peak behind the occluder",
         "strongest unexplained peak", "other")
LABELS = ("person", "stop sign")
NAMES = (["log_z", "truncated", "abs_log_depth_over_mono", "mono_beyond_passband",
          "runner_up"] + [f"rule={r}" for r in RULES] + [f"label={x}" for x in LABELS])
GROSS_M = 2.0
SOURCE = ("scikit-learn LogisticRegression (C=1) on simulated development captures only: "
          "depth-los seeds 41 and 43, depth-plos seeds 42 and 44 (index 0-35), "
          "long-range-static seeds 41 and 43 (index 0-14); every segmented car, person and "
          "stop sign ranged ok whose mask is not cut by the image edge (targets and the "
          "others in view), gross = |error| > 2 m; notes/fusion-scripts/"
          "confidence_features.py and confidence_fit.py fit (notes/fusion-accuracy.md, "
          "Session 7)")
assert tuple(NAMES) == CONFIDENCE_FEATURES


def features(r):
    return [math.log(max(r["z"], 1.0)), float(r["truncated"]),
            abs(r["log_depth_over_mono"]), float(r["mono_over_passband"] > 1.0),
            min(r["runner_up"], 2.0)] + [float(r["rule"] == x) for x in RULES] + [
            float(r["label"] == x) for x in LABELS]


def load(paths):
    rows = [r for p in paths for r in json.load(open(p))]
    X = np.array([features(r) for r in rows])
    y = np.array([abs(r["err"]) <= GROSS_M for r in rows])
    return rows, X, y


def report(name, y, p, rows):
    t = np.array([r["target"] for r in rows])
    for sel, who in ((np.ones_like(t), "all"), (t, "targets"), (~t, "others")):
        if sel.sum() and len(set(y[sel])) > 1:
            yy, pp = y[sel], p[sel]
            low = pp < 0.5
            print(f"  {name} {who:7s} n={sel.sum():4d} gross={int((~yy).sum()):3d} "
                  f"AUC={roc_auc_score(~yy, -pp):.3f}  p<0.5: gross {int((low & ~yy).sum())}"
                  f" good {int((low & yy).sum())}")


mode, model_path, *data = sys.argv[1:]
rows, X, y = load(data)
if mode == "fit":
    fit = LogisticRegression(C=1.0, max_iter=2000).fit(X, y)
    json.dump({"format": "metamoran.depth_confidence", "version": 1,
               "model": "confidence = P(|d* - d| <= 2 m) = 1 / (1 + exp(-(coef . x + "
                        "intercept))), x = metamoran.fusion.confidence.choice_features",
               "features": NAMES, "coef": [round(c, 6) for c in fit.coef_[0].tolist()],
               "intercept": round(float(fit.intercept_[0]), 6), "n_train": int(len(y)),
               "n_gross": int((~y).sum()), "source": SOURCE}, open(model_path, "w"), indent=1)
    for n, c in zip(NAMES, fit.coef_[0]):
        print(f"  {n:32s} {c:+.3f}")
    print("  intercept", round(float(fit.intercept_[0]), 3))
    p = fit.predict_proba(X)[:, 1]
else:
    m = json.load(open(model_path))
    p = 1 / (1 + np.exp(-(X @ np.array(m["coef"]) + m["intercept"])))
report("model", y, p, rows)
# the confidence before the model: the logistic of the z-score around 6
old = np.array([1 / (1 + math.exp(-min(r["z"] - 6.0, 700.0) / 2)) for r in rows])
report("old conf", y, old, rows)
for name, q in (("model", p), ("old conf", old)):
    bins = np.digitize(q, [0.25, 0.5, 0.75, 0.9])
    cells = [f"[{k}] n={int((bins == k).sum())} pred {q[bins == k].mean():.2f} obs "
             f"{y[bins == k].mean():.2f}" for k in range(5) if (bins == k).any()]
    print(f"  {name}: Brier {brier_score_loss(y, q):.3f}; " + "; ".join(cells))
