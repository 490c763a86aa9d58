"""occluder_trace.py OUT ITEMS...: for objects chosen by "peak behind the occluder", the occluder ranging (own columns or whole contour), the strongest peak and the truth (PYTHONPATH=src)."""
import sys, json, numpy as np
import metamoran.fusion.pipeline as P
import metamoran.fusion.occlusion as O
from metamoran.sim.bundle import simulated_capture
state = {}
orig_outside = P._outside_span
def outside(contour, span):
    out = orig_outside(contour, span)
    state.setdefault("cols", []).append(out is not contour)
    return out
P._outside_span = outside
orig_choose = O.choose_peak
def choose(depths, power, occlusion, **kw):
    d, why = orig_choose(depths, power, occlusion, **kw)
    state["best"] = float(depths[int(np.argmax(power))]); state["occ"] = kw.get("occluder")
    return d, why
P.choose_peak = choose
rows = []
for item in sys.argv[2:]:
    scen, seed, idx = item.split(":")
    cap = simulated_capture(scen, seed=int(seed), index=int(idx), image=False)
    truth = {int(t.id): t for t in cap.truth}
    state.clear()
    res = P.run_pipeline(cap, options=P.PipelineOptions(object_ids=tuple(truth)))
    for o in res.objects:
        t = truth.get(int(o.id))
        if t is None or o.depth_m is None: continue
        why = [n for n in o.notes if "peak" in n][-1:]
        if why and why[0].startswith("peak behind the occluder"):
            rows.append({"item": item, "label": t.label, "truth": t.depth_m, "chosen": o.depth_m,
                         "best": state.get("best"), "occ": state.get("occ"), "cols": state.get("cols")})
json.dump(rows, open(sys.argv[1], "w"))
