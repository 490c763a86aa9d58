import json, statistics as st, sys
d=json.load(open(sys.argv[1]))
tot={s:{'old':0,'new':0} for s in ('clutter','objects','moving','cpu')}
allsame=True; ratios=[]
for k,r in d.items():
    allsame &= len({x['record'] for v in r for x in r[v]})==1
    row={}
    for s in tot:
        for v in ('old','new'):
            row[s,v]=st.median((x['cpu'] if s=='cpu' else x['timing'].get(s,0)) for x in r[v]); tot[s][v]+=row[s,v]
    co_o=row['clutter','old']+row['objects','old']; co_n=row['clutter','new']+row['objects','new']
    if co_o>1: ratios.append(co_o/co_n)
    print(f"{k:22s} clutter {row['clutter','old']:.2f}->{row['clutter','new']:.2f} objects {row['objects','old']:.2f}->{row['objects','new']:.2f} scene {row['cpu','old']:.2f}->{row['cpu','new']:.2f}")
print('identical records (all 6 runs per scene):', allsame)
for s in tot: print(s, 'old %.2f new %.2f ratio %.3f'%(tot[s]['old'],tot[s]['new'],tot[s]['old']/tot[s]['new']))
print('per-scene clutter+objects ratios (scenes >1 s):', [round(x,3) for x in ratios], 'median', round(st.median(ratios),3))
