"""Depth errors with the size prior on or off: size_prior_compare.py OUT on|off SCENARIO:SEED:INDEX ... (PYTHONPATH=src)."""
import sys, json
from metamoran.sim.bundle import simulated_capture
from metamoran.fusion.pipeline import run_pipeline, PipelineOptions
rows = []
for item in sys.argv[3:]:
    scen, seed, idx = item.split(":")
    cap = simulated_capture(scen, seed=int(seed), index=int(idx), image=False)
    truth = {int(t.id): t for t in cap.truth}
    res = run_pipeline(cap, options=PipelineOptions(object_ids=tuple(truth), size_prior=sys.argv[2] == "on"))
    for o in res.objects:
        t = truth.get(int(o.id))
        if t is None: continue
        rows.append({"item": item, "label": t.label, "truth": t.depth_m, "status": o.status,
                     "mono": o.monocular_depth_m, "bounds": o.diagnostics.get("span_bounds_m"),
                     "err": None if o.depth_m is None else float(o.depth_m - t.depth_m),
                     "why": [n for n in o.notes if "peak" in n][-1:]})
json.dump(rows, open(sys.argv[1], "w"))
