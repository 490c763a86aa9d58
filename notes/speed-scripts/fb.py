import pickle, time, numpy as np
import metamoran.numerics as N, metamoran.fusion.heatmap as H
from metamoran.eval.scene import score_capture
st={'calls':0,'fallback':0,'t_new':0.0,'t_old':0.0}
ob=N._median_by_band
def med(v):
    st['calls']+=1
    flat=np.asarray(v).ravel(order='K')
    if ob(flat) is None: st['fallback']+=1
    a=time.process_time(); x=N.median(v); st['t_new']+=time.process_time()-a
    a=time.process_time(); y=float(N.row_medians(np.asarray(v).reshape(1,-1))[0]); st['t_old']+=time.process_time()-a
    assert x==y
    return x
H.median=med
for sc,idx in [('depth-los',20),('depth-plos',60)]:
    cap,bys=pickle.load(open(f'/tmp/wts/cap_{sc}_{idx}.pkl','rb'))
    for k in st: st[k]=0
    score_capture(cap, scenario=sc, spec={"scenario":sc,"seed":0,"index":idx}, bystanders=bys)
    print(sc, idx, st)
