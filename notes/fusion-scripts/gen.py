import pickle, sys, time
from metamoran.eval.suite import paper_suite
from metamoran.eval.scene import simulated_scene_capture
specs = [s for s in paper_suite(seed=1) if s["scenario"] in ("depth-los", "depth-plos") and s["index"] < 6]
out = []
for s in specs:
    t = time.perf_counter()
    cap = simulated_scene_capture(s)
    out.append((s, cap))
    print(s, round(time.perf_counter() - t, 1), flush=True)
    pickle.dump(out, open("/tmp/clut/caps.pkl", "wb"))
