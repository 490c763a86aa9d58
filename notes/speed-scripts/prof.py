import sys, time, pickle, cProfile, pstats, os
from metamoran.eval.scene import simulated_scene_capture, score_capture, scores_bystanders, _simulated_bystanders
scen, idx = sys.argv[1], int(sys.argv[2])
spec = {"scenario": scen, "seed": 0, "index": idx}
pk = f"/tmp/wts/cap_{scen}_{idx}.pkl"
t=time.process_time()
if os.path.exists(pk):
    capture, bys = pickle.load(open(pk,'rb'))
else:
    capture = simulated_scene_capture(spec)
    bys = _simulated_bystanders(spec, capture) if scores_bystanders(spec) and capture.truth else None
    pickle.dump((capture, bys), open(pk,'wb'))
print('sim cpu', time.process_time()-t)
# warm
if len(sys.argv) > 3:
    score_capture(capture, scenario=scen, spec=spec, bystanders=bys)
pr = cProfile.Profile(time.process_time)
t=time.process_time()
pr.enable()
rec = score_capture(capture, scenario=scen, spec=spec, bystanders=bys)
pr.disable()
print('score cpu', time.process_time()-t, rec['timing_s'])
pr.dump_stats(f"/tmp/wts/prof_{scen}_{idx}.prof")
s = pstats.Stats(pr); s.sort_stats('cumulative').print_stats(45)
s.sort_stats('tottime').print_stats(30)
