import sys, time, pickle, json, types
sys.path.insert(0, '/tmp/wts/abpkg')
import metamoran, metamoran_old
import metamoran.fusion.pipeline.run as RUN_NEW, metamoran_old.fusion.pipeline.run as RUN_OLD
from metamoran.eval.scene import score_capture as new_score
from metamoran_old.eval.scene import score_capture as old_score
for R in (RUN_NEW, RUN_OLD): R.time = types.SimpleNamespace(perf_counter=time.process_time)
reps=int(sys.argv[2]); out=sys.argv[1]; scenes=sys.argv[3:]
def one(fn, item):
    scen, idx = item.rsplit(':',1); idx=int(idx)
    capture, bys = pickle.load(open(f"/tmp/wts/cap_{scen}_{idx}.pkl",'rb'))
    t=time.process_time()
    rec=fn(capture, scenario=scen, spec={"scenario":scen,"seed":0,"index":idx}, bystanders=bys)
    cpu=time.process_time()-t
    timing=rec.pop("timing_s", {})
    return json.dumps(rec, sort_keys=True, default=str), timing, cpu
one(old_score,"depth-los:5"); one(new_score,"depth-los:5")
res={}
for item in scenes:
    r={"old":[], "new":[]}
    for rep in range(reps):
        order = ("old","new") if rep%2==0 else ("new","old")
        for v in order:
            rec, timing, cpu = one(old_score if v=="old" else new_score, item)
            r[v].append({"record":rec,"timing":timing,"cpu":cpu})
    res[item]=r
    same = len({x["record"] for v in r for x in r[v]})==1
    import statistics as st
    print(item, 'same', same, 'cpu old %.2f new %.2f'%(st.median(x['cpu'] for x in r['old']), st.median(x['cpu'] for x in r['new'])), flush=True)
json.dump(res, open(out,'w'))
