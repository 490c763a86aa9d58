import cProfile, pstats, sys, time, pickle
from metamoran.eval.scene import score_capture
caps = pickle.load(open("/tmp/clut/caps.pkl", "rb"))
sel = [int(x) for x in sys.argv[1].split(",")]
s, c = caps[sel[0]]
score_capture(c, scenario=s["scenario"], spec=s)
pr = cProfile.Profile(time.process_time); pr.enable()
for k in sel[1:]:
    s, c = caps[k]
    rec = score_capture(c, scenario=s["scenario"], spec=s)
pr.disable()
pr.dump_stats("/tmp/clut/prof.out")
