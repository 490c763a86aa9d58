import pickle, time, numpy as np, types
import metamoran.fusion.heatmap as H
import metamoran.numerics as N
from metamoran.eval.scene import score_capture
mags=[]; calls=[0]
orig=N.median
def rec(v):
    calls[0]+=1
    if len(mags)<120 and calls[0]%3==0: mags.append(np.array(v, order='K'))
    return orig(v)
H.median=rec
for sc,idx in [('depth-plos',56),('depth-plos',60)]:
    cap,bys=pickle.load(open(f'/tmp/wts/cap_{sc}_{idx}.pkl','rb'))
    score_capture(cap, scenario=sc, spec={"scenario":sc,"seed":0,"index":idx}, bystanders=bys)
    print(sc, idx, 'median calls so far', calls[0])
print(len(mags), mags[0].shape, mags[0].flags['F_CONTIGUOUS'])
def old_median(values):
    flat=np.asarray(values).reshape(1,-1); return float(N.row_medians(flat)[0])
t_old=[];t_new=[];bad=0
for rep in range(3):
    for m in mags:
        a=time.process_time(); x=old_median(m); t_old.append(time.process_time()-a)
        a=time.process_time(); y=N.median(m); t_new.append(time.process_time()-a)
        bad+= (x!=y)
print('mismatch',bad,'old ms %.3f new ms %.3f'%(np.median(t_old)*1e3, np.median(t_new)*1e3), 'fallbacks', sum(N._median_by_band(m.ravel(order='K')) is None for m in mags))
