import sys, time, cProfile, pstats
from metamoran.eval.scene import simulated_scene_capture
scen, idx = sys.argv[1], int(sys.argv[2])
simulated_scene_capture({"scenario": scen, "seed": 0, "index": int(sys.argv[3]) if len(sys.argv)>3 else idx})  # warm (imports, finufft)
pr = cProfile.Profile(time.process_time)
t=time.process_time()
pr.enable()
cap = simulated_scene_capture({"scenario": scen, "seed": 0, "index": idx})
pr.disable()
print('sim cpu', time.process_time()-t)
s = pstats.Stats(pr); s.sort_stats('cumulative').print_stats(40)
s.sort_stats('tottime').print_stats(25)
