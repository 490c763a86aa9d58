"""Summarise bystanders.py output: bystanders_summary.py ROWS.json [...]"""
import json
import sys

import numpy as np

rows = [r for path in sys.argv[1:] for r in json.load(open(path))]
for target in (True, False):
    for label in ("car", "person", "stop sign", None):
        sel = [r for r in rows if r["target"] == target and (label is None or r["label"] == label)]
        if not sel:
            continue
        err = np.array([abs(r["err"]) for r in sel if r["err"] is not None])
        big = int((err > 2.0).sum())
        print(f"{'target' if target else 'other ':6s} {label or 'all':9s} n={len(sel):3d} ranged={len(err):3d} "
              f"median={np.median(err) if len(err) else float('nan'):.3f} mean={err.mean() if len(err) else float('nan'):.2f} "
              f">2m={big}")
