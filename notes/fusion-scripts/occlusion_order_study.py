"""Occlusion ordering of the target vs each adjacent instance: monocular median vs the
image's base cue (Session 9) and its ground-contact cue, the lowest rows (Session 20),
against the true z-depth (notes/fusion-accuracy.md). Summaries:
occlusion_order_summary.py and ground_contact_order_summary.py.

PYTHONPATH=src occlusion_order_study.py OUT.json scenario:seed:i0-i1 ..."""
import json, sys
import numpy as np
from scipy import ndimage
import metamoran.sim.camera as cam
from metamoran.sim.bundle import simulated_capture
stash = {}
orig = cam.render
def render(*a, **k):
    f = orig(*a, **k); stash["frame"] = f; return f
cam.render = render

def base_columns(upper, lower, px=4):
    """Columns where ``lower`` has a pixel within px rows under ``upper``'s lowest pixel."""
    cols = np.flatnonzero(upper.any(axis=0))
    n = 0
    H = upper.shape[0]
    for c in cols:
        r = np.flatnonzero(upper[:, c])[-1]
        if lower[r + 1 : min(H, r + 1 + px), c].any():
            n += 1
    return n

def inside_lines(outer, inner, axis):
    """Lines (columns for axis=0, rows for axis=1) where ``inner`` has a pixel strictly
    between ``outer``'s first and last pixel."""
    o = outer if axis == 0 else outer.T
    i = inner if axis == 0 else inner.T
    n = 0
    for c in np.flatnonzero(o.any(axis=0) & i.any(axis=0)):
        rows = np.flatnonzero(o[:, c])
        if i[rows[0] + 1 : rows[-1], c].any():
            n += 1
    return n

def bottoms(mask):
    """(lowest row, 90th percentile of the per-column lowest rows), -1 if empty."""
    if not mask.any():
        return -1, -1.0
    cols = np.flatnonzero(mask.any(axis=0))
    per_col = mask.shape[0] - 1 - np.argmax(mask[::-1, cols], axis=0)
    return int(per_col.max()), float(np.percentile(per_col, 90))

def med(mask, depth):
    v = depth[mask]; v = v[np.isfinite(v)]
    return float(np.median(v)) if v.size else float("nan")

rows = []
for spec in sys.argv[2:]:
    scen, seed, rng_ = spec.split(":")
    i0, i1 = map(int, rng_.split("-"))
    for idx in range(i0, i1 + 1):
        cap = simulated_capture(scen, seed=int(seed), index=idx, image=False, lidar=False)
        z = stash["frame"].z_depth_m
        imap = stash["frame"].instance_map
        insts = cap.segmentation.instances
        tid = cap.truth[0].id
        t = next((i for i in insts if i.id == tid), None)
        if t is None: continue
        grown = ndimage.binary_dilation(t.mask, iterations=3)
        t_true = med(imap == tid, z); t_mono = med(t.mask, cap.mono_depth_m)
        tb, tb90 = bottoms(t.mask); tbt, _ = bottoms(imap == tid)
        for o in insts:
            if o.id == tid or not np.any(grown & o.mask): continue
            o_true = med(imap == o.id, z); o_mono = med(o.mask, cap.mono_depth_m)
            ob, ob90 = bottoms(o.mask); obt, _ = bottoms(imap == o.id)
            rows.append(dict(scene=f"{scen}:{seed}:{idx}", target=t.label, other=o.label, oid=int(o.id),
                             t_true=t_true, o_true=o_true, t_mono=t_mono, o_mono=o_mono,
                             other_under_target=base_columns(t.mask, o.mask),
                             target_under_other=base_columns(o.mask, t.mask),
                             t_cols=int(t.mask.any(axis=0).sum()),
                             o_in_t_v=inside_lines(t.mask, o.mask, 0), o_in_t_h=inside_lines(t.mask, o.mask, 1),
                             t_in_o_v=inside_lines(o.mask, t.mask, 0), t_in_o_h=inside_lines(o.mask, t.mask, 1),
                             height_px=int(t.mask.shape[0]), t_bottom=tb, o_bottom=ob,
                             t_bottom90=tb90, o_bottom90=ob90, t_bottom_true=tbt, o_bottom_true=obt))
json.dump(rows, open(sys.argv[1], "w"))
print(len(rows))
