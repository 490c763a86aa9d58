import sys, numpy as np
import metamoran.fusion.pipeline as pipe
import metamoran.fusion.occlusion as occ
from metamoran.sim.bundle import simulated_capture
from metamoran.fusion.pipeline import run_pipeline, PipelineOptions
log = {}
orig_assess = occ.assess_occlusion
def assess(target, instances, mono, **kw):
    a = orig_assess(target, instances, mono, **kw)
    by_id = {i.id: i for i in instances}
    log["mono"] = (occ._median_depth(target.mask, mono),
                   [(by_id[b].label, round(occ._median_depth(by_id[b].mask, mono), 1)) for b in a.in_front_of])
    return a
orig_choose = occ.choose_peak
def choose(depths, power, occlusion, **kw):
    d, why = orig_choose(depths, power, occlusion, **kw)
    if "object in front" in why:
        peaks = occ.candidate_peaks(depths, power)
        log["peaks"] = [(round(p, 2), round(float(np.interp(p, depths, power) / power.max()), 2)) for p in peaks]
        log["best"] = float(depths[np.argmax(power)])
    return d, why
pipe.assess_occlusion = assess; pipe.choose_peak = choose
for item in sys.argv[1:]:
    scen, seed, idx = item.split(":")
    cap = simulated_capture(scen, seed=int(seed), index=int(idx), image=False)
    truth = {int(t.id): t for t in cap.truth}
    log.clear()
    res = run_pipeline(cap, options=PipelineOptions(object_ids=tuple(truth)))
    for o in res.objects:
        t = truth[int(o.id)]
        print(item, t.label, "truth %.1f chosen %.1f" % (t.depth_m, o.depth_m or -1), "mono_obj %.1f" % log["mono"][0], "behind", log["mono"][1], "best %.1f" % log.get("best", -1), "peaks", log.get("peaks"), flush=True)
