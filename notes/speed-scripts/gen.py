import sys, pickle, os
from metamoran.eval.scene import simulated_scene_capture, scores_bystanders, _simulated_bystanders
for item in sys.argv[1:]:
    scen, idx = item.rsplit(':',1); idx=int(idx)
    pk = f"/tmp/wts/cap_{scen}_{idx}.pkl"
    if os.path.exists(pk): continue
    spec = {"scenario": scen, "seed": 0, "index": idx}
    capture = simulated_scene_capture(spec)
    bys = _simulated_bystanders(spec, capture) if scores_bystanders(spec) and capture.truth else None
    pickle.dump((capture, bys), open(pk,'wb'))
    print(item, os.path.getsize(pk)//1e6, 'MB', flush=True)
