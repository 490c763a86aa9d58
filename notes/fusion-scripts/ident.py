"""Score seed-1 depth scenes with whichever metamoran is on PYTHONPATH; dump records (no timing).

Usage: PYTHONPATH=TREE/src python ident.py OUT.json N  (depth-los and depth-plos index < N);
run for two trees and compare the "records" of the two JSON files."""
import json, sys, time
from metamoran.eval.suite import paper_suite
from metamoran.eval.scene import simulated_scene_capture, score_capture
specs = [s for s in paper_suite(seed=1) if s["scenario"] in ("depth-los", "depth-plos") and s["index"] < int(sys.argv[2])]
out, cpu = [], {}
for s in specs:
    cap = simulated_scene_capture(s)
    t = time.process_time()
    r = score_capture(cap, scenario=s["scenario"], spec=s)
    cpu[f'{s["scenario"]}/{s["index"]}'] = time.process_time() - t
    r.pop("timing_s", None)
    out.append(r)
    print(s["scenario"], s["index"], round(cpu[f'{s["scenario"]}/{s["index"]}'], 2), flush=True)
json.dump({"records": out, "cpu_s": cpu}, open(sys.argv[1], "w"), indent=1, sort_keys=True, default=str)
