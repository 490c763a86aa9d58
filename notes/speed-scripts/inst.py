import sys, time, pickle
import metamoran.fusion.clutter.cancel as C
import metamoran.fusion.pipeline.reflectors as R, metamoran.fusion.pipeline.ranging as RG, metamoran.fusion.pipeline.run as RUN
from metamoran.eval.scene import score_capture
scen, idx = sys.argv[1], int(sys.argv[2])
capture, bys = pickle.load(open(f"/tmp/wts/cap_{scen}_{idx}.pkl",'rb'))
orig = C.cancel_peaks
log=[]
def wrapped(samples, *a, **k):
    t=time.process_time(); r=orig(samples,*a,**k); dt=time.process_time()-t
    import inspect
    caller = inspect.stack()[1].function
    log.append((caller, r.n_cycles, len(r.components), r.stop_reason, round(dt,3), hash(samples.tobytes())%10000))
    return r
R.cancel_peaks = wrapped; RG.cancel_peaks = wrapped; C.cancel_peaks = wrapped
spec={"scenario":scen,"seed":0,"index":idx}
t=time.process_time()
rec=score_capture(capture, scenario=scen, spec=spec, bystanders=bys)
print(time.process_time()-t)
for l in log: print(l)
