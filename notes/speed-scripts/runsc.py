import sys, time, pickle, json, types
import metamoran, metamoran.fusion.pipeline.run as RUN
from metamoran.eval.scene import score_capture
RUN.time = types.SimpleNamespace(perf_counter=time.process_time)
out = sys.argv[1]; scenes = sys.argv[2:]
res = {"src": metamoran.__file__}
def one(item):
    scen, idx = item.rsplit(':',1); idx=int(idx)
    capture, bys = pickle.load(open(f"/tmp/wts/cap_{scen}_{idx}.pkl",'rb'))
    spec={"scenario":scen,"seed":0,"index":idx}
    t=time.process_time()
    rec=score_capture(capture, scenario=scen, spec=spec, bystanders=bys)
    cpu=time.process_time()-t
    timing=rec.pop("timing_s", {})
    return rec, timing, cpu
one("depth-los:5")  # warm-up: lazy imports
for item in scenes:
    rec, timing, cpu = one(item)
    res[item] = {"record": json.dumps(rec, sort_keys=True), "timing": timing, "cpu": cpu}
json.dump(res, open(out,'w'))
