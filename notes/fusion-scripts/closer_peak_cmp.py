# python closer_peak_cmp.py HEAD.json NEW.json  (outputs of closer_peak_compare.py)
import json, sys, numpy as np
a=json.load(open(sys.argv[1])); b=json.load(open(sys.argv[2]))
assert len(a)==len(b)
for x,y in zip(a,b):
    if x['err']!=y['err'] or x['status']!=y['status']:
        print(x['item'], x['label'], round(x['truth'],1), x['status'], x['err'] and round(x['err'],2), '->', y['status'], y['err'] and round(y['err'],2), y['why'])
def st(r):
    e=np.array([abs(x['err']) for x in r if x['err'] is not None and x['status']=='ok'])
    return dict(n=len(e), median=round(float(np.median(e)),3), mean=round(float(e.mean()),3), over1=int((e>1).sum()))
for name,r in (('head',a),('new',b)):
    print(name, st(r), 'LOS', st([x for x in r if x['item'].startswith('depth-los')]), 'PLOS', st([x for x in r if x['item'].startswith('depth-plos')]))
