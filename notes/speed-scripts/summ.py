import json, statistics as st, sys
pre=sys.argv[1] if len(sys.argv)>1 else 'p'
runs={v:[json.load(open(f'/tmp/wts/{pre}_{v}_{r}.json')) for r in (1,2,3)] for v in ('old','new')}
for v in runs:
    for r in runs[v]: r.pop('src')
keys=list(runs['old'][0])
allsame=True
tot={s:{'old':0,'new':0} for s in ('clutter','objects','moving','cpu')}
print(f"{'scene':24s} same  cpu old->new (median of 3)  clutter  objects")
for k in keys:
    recs={runs[v][i][k]['record'] for v in runs for i in range(3)}
    same=len(recs)==1; allsame&=same
    row={}
    for s in ('clutter','objects','moving','cpu'):
        for v in ('old','new'):
            vals=[(r[k]['cpu'] if s=='cpu' else r[k]['timing'].get(s,0)) for r in runs[v]]
            row[(s,v)]=st.median(vals); tot[s][v]+=row[(s,v)]
    print(f"{k:24s} {same!s:5s} {row[('cpu','old')]:6.2f} -> {row[('cpu','new')]:6.2f}   {row[('clutter','old')]:.2f}->{row[('clutter','new')]:.2f}  {row[('objects','old')]:.2f}->{row[('objects','new')]:.2f}")
print('all records identical across the 6 runs:', allsame)
for s in tot: print(s, 'old %.2f new %.2f ratio %.3f'%(tot[s]['old'],tot[s]['new'],tot[s]['old']/max(tot[s]['new'],1e-9)))
