"""Dev-seed comparison of the 'object in front' closer-peak rule: current vs two-strongest."""
import sys, json, numpy as np
import metamoran.fusion.pipeline as pipe
import metamoran.fusion.occlusion as occ
from metamoran.sim.bundle import simulated_capture
from metamoran.fusion.pipeline import run_pipeline, PipelineOptions

orig = occ.choose_peak
def two_strongest(depths_m, power, occlusion, **kw):
    if not occlusion.unknown_occluders and occlusion.in_front_of and not occlusion.truncated:
        peaks = occ.candidate_peaks(depths_m, power)
        if peaks.size:
            strength = np.interp(peaks, depths_m, power)
            top = peaks[np.argsort(strength)[::-1][:2]]
            return float(top.min()), "closer of the two strongest peaks (object in front)"
    return orig(depths_m, power, occlusion, **kw)

rows = []
for item in sys.argv[2:]:
    scen, seed, idx = item.split(":")
    cap = simulated_capture(scen, seed=int(seed), index=int(idx), image=False)
    truth = {int(t.id): t for t in cap.truth}
    out = {}
    for name, fn in (("cur", orig), ("two", two_strongest)):
        pipe.choose_peak = fn
        res = run_pipeline(cap, options=PipelineOptions(object_ids=tuple(truth)))
        for o in res.objects:
            t = truth.get(int(o.id))
            if t is None: continue
            err = None if o.depth_m is None else float(o.depth_m - t.depth_m)
            out.setdefault(int(o.id), {"label": t.label, "truth": t.depth_m, "scen": item})[name] = (o.status, err, [n for n in o.notes if "peak" in n][-1:] )
    rows += list(out.values())
    print(item, [(v["label"], round(v["truth"],1), v["cur"][1] and round(v["cur"][1],2), v["two"][1] and round(v["two"][1],2), v["cur"][2]) for v in out.values()], flush=True)
json.dump(rows, open(sys.argv[1], "w"), default=str)
