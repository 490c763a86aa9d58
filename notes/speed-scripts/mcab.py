import importlib.util, time, numpy as np, sys
import metamoran.sim.radar_signal.moving as M
import metamoran.sim.radar_signal.frames as F
spec = importlib.util.spec_from_file_location("metamoran.sim.radar_signal._moving_old", "/tmp/wts/old/src/metamoran/sim/radar_signal/moving.py")
OLD = importlib.util.module_from_spec(spec); spec.loader.exec_module(OLD)
from metamoran.eval.scene import simulated_scene_capture
calls=[]
orig=F._moving_chirps if hasattr(F,'_moving_chirps') else None
def grab(*a, **k):
    calls.append((a,k)); return M._moving_chirps(*a, **k)
F._moving_chirps = grab
for idx in (0,1,2):
    simulated_scene_capture({"scenario":"long-range-moving","seed":0,"index":idx})
print(len(calls), 'calls')
for j,(a,k) in enumerate(calls):
    to=[];tn=[]
    for rep in range(3):
        t=time.process_time(); x=OLD._moving_chirps(*a,**k); to.append(time.process_time()-t)
        t=time.process_time(); y=M._moving_chirps(*a,**k); tn.append(time.process_time()-t)
        assert x.tobytes()==y.tobytes()
    print(j, 'identical; old %.3f new %.3f (%.3fx)'%(np.median(to),np.median(tn),np.median(to)/np.median(tn)))
