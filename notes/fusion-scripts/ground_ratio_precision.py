"""ground_ratio_precision.py STUDY.json [HORIZON_ROW]: how well the lowest rows of a car or
person and of a cart before it give their depth ratio (notes/fusion-accuracy.md, session
21). STUDY.json: rows of occlusion_order_study.py (depth-plos); the horizon row defaults
to 511.5, the principal row of the level simulated camera. For each pair with the cart
nearer (renderer's nearest-surface depths), neither mask at the image's lower border and
both below the horizon: (v_cart - v_h) / (v_object - v_h) over the true ratio
z_object / z_cart, minus 1, on the segmented masks and on the renderer's true masks."""
import json
import sys

import numpy as np

rows = json.load(open(sys.argv[1]))
horizon_row = float(sys.argv[2]) if len(sys.argv) > 2 else 511.5
for label in ("car", "person"):
    segmented, true_masks = [], []
    for r in rows:
        if r["other"] != "cart" or r["target"] != label or not r["o_near"] < r["t_near"]:
            continue
        if max(r["o_bottom"], r["t_bottom"]) >= r["height_px"] - 1:
            continue
        if min(r["o_bottom"], r["t_bottom"]) <= horizon_row:
            continue
        ratio = r["t_near"] / r["o_near"]
        segmented.append((r["o_bottom"] - horizon_row) / (r["t_bottom"] - horizon_row) / ratio - 1)
        true_masks.append((r["o_bottom_true"] - horizon_row)
                          / (r["t_bottom_true"] - horizon_row) / ratio - 1)
    for name, errors in (("segmented", segmented), ("true masks", true_masks)):
        e = np.array(errors)
        print(f"{label}-cart, {len(e)} pairs, {name}: median {np.median(e):+.3f}, "
              f"10-90 % {np.percentile(e, 10):+.3f} to {np.percentile(e, 90):+.3f}")
