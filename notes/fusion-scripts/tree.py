import pstats, sys
st = pstats.Stats(sys.argv[1]); st.calc_callees()
stats = st.stats
def short(f): return f"{f[0].split('/')[-1]}:{f[1]}({f[2]})"
def find(name):
    return [f for f in stats if name in short(f)]
def callees(f):
    out = []
    for g, (cc, nc, tt, ct, callers) in stats.items():
        if f in callers:
            c = callers[f]
            out.append((c[3], c[2], c[1], g))
    return sorted(out, reverse=True)
def show(f, depth, maxd, thr):
    for ct, tt, n, g in callees(f):
        if ct < thr: continue
        print("  " * depth + f"{ct:7.3f} {tt:7.3f} {n:6d} {short(g)}")
        if depth < maxd: show(g, depth + 1, maxd, thr)
for name in sys.argv[2].split(","):
    for f in find(name):
        print(short(f), stats[f][3])
        show(f, 1, int(sys.argv[3]), float(sys.argv[4]))
