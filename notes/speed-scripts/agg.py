import json,glob,collections,statistics as st
recs=[json.load(open(f)) for f in glob.glob('/tmp/suite16d/cache/*.json')]
by=collections.defaultdict(lambda: collections.defaultdict(list))
rows=[]
for r in recs:
    if not r['ok']: print('fail',r['spec']); continue
    t=r['result']['timing_s']; sc=r['spec']['scenario']
    for k,v in t.items(): by[k][sc].append(v)
    rows.append((r['spec'],t))
for stage in ['simulate','objects','clutter','moving','total','scene']:
    print('==',stage, 'sum',round(sum(sum(v) for v in by[stage].values()),1))
    for sc,v in sorted(by[stage].items(), key=lambda kv:-sum(kv[1])):
        print(f'  {sc:20s} n={len(v):3d} sum={sum(v):7.1f} med={st.median(v):.2f} max={max(v):.2f}')
for stage in ['objects','clutter']:
    print('top',stage)
    rr=sorted(rows,key=lambda x:-x[1].get(stage,0))[:15]
    for s,t in rr: print('  ',s['scenario'],s['seed'],s['index'],s['stratum'],t.get(stage), t.get('simulate'))
print('by stratum')
bs=collections.defaultdict(lambda: collections.defaultdict(list))
for s,t in rows:
    for k in ['objects','clutter','simulate']:
        if k in t: bs[k][s['stratum']].append(t[k])
for k in ['objects','clutter','simulate']:
    print(k)
    for sc,v in sorted(bs[k].items(), key=lambda kv:-sum(kv[1]))[:12]:
        print(f'  {sc:32s} n={len(v):3d} sum={sum(v):7.1f} med={st.median(v):.2f} max={max(v):.2f}')
print('bystander split (index%4==0)')
for k in ['objects','clutter']:
    for sc in ['depth-los','depth-plos','long-range-static']:
        a=[t[k] for s,t in rows if s['scenario']==sc and k in t and s['index']%4==0]
        b=[t[k] for s,t in rows if s['scenario']==sc and k in t and s['index']%4!=0]
        print(k,sc,'bys n=%d sum=%.1f'%(len(a),sum(a)),' other n=%d sum=%.1f med=%.2f'%(len(b),sum(b),st.median(b) if b else 0))
