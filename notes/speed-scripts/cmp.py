import json, sys
a=json.load(open(sys.argv[1])); b=json.load(open(sys.argv[2]))
print(a.pop('src'), b.pop('src'))
for k in a:
    same = a[k]['record']==b[k]['record']
    ta, tb = a[k]['timing'], b[k]['timing']
    print(f"{k:24s} same={same} cpu {a[k]['cpu']:.2f}->{b[k]['cpu']:.2f}", {s: f"{ta.get(s,0):.2f}->{tb.get(s,0):.2f}" for s in ('clutter','objects','moving')})
