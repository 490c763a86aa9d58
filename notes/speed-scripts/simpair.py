# paired simulate CPU + cube hashes; run in one process per version
import sys, time, hashlib, json
import numpy as np
import metamoran
from metamoran.eval.scene import simulated_scene_capture
out=sys.argv[1]; items=sys.argv[2:]
simulated_scene_capture({"scenario":"long-range-moving","seed":0,"index":5})  # warm-up
res={"src":metamoran.__file__}
for it in items:
    scen, idx = it.rsplit(':',1)
    spec={"scenario":scen,"seed":0,"index":int(idx)}
    t=time.process_time(); cap=simulated_scene_capture(spec); cpu=time.process_time()-t
    cube=cap.radar_cube()
    res[it]={"cpu":cpu,"hash":hashlib.sha256(np.ascontiguousarray(cube).tobytes()).hexdigest()[:16]}
json.dump(res,open(out,'w'))
