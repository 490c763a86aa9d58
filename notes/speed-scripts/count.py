# median calls and banded / full-FFT cycles per scene, with CPU of clutter+objects (new code)
import sys, time, pickle, json, types
import metamoran.fusion.heatmap as H, metamoran.fusion.clutter.refine as RF, metamoran.fusion.pipeline.run as RUN
from metamoran.eval.scene import score_capture
RUN.time = types.SimpleNamespace(perf_counter=time.process_time)
cnt={'median':0,'bands':0,'full':0}
om=H.median
def m(v): cnt['median']+=1; return om(v)
H.median=m
ob=RF.range_spectrum_bands; of=RF.range_spectrum
def b(*a,**k): cnt['bands']+=1; return ob(*a,**k)
def f(*a,**k): cnt['full']+=1; return of(*a,**k)
RF.range_spectrum_bands=b; RF.range_spectrum=f
out={}
for item in sys.argv[1:]:
    scen, idx = item.rsplit(':',1); idx=int(idx)
    capture, bys = pickle.load(open(f"/tmp/wts/cap_{scen}_{idx}.pkl",'rb'))
    for k in cnt: cnt[k]=0
    rec=score_capture(capture, scenario=scen, spec={"scenario":scen,"seed":0,"index":idx}, bystanders=bys)
    t=rec['timing_s']
    out[item]=dict(cnt, co=t.get('clutter',0)+t.get('objects',0))
    print(item, out[item], flush=True)
json.dump(out, open('/tmp/wts/count.json','w'))
