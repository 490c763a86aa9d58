import json, sys
G = 2.0
def ok(st, t): return st[0] == "ok" and st[1] is not None and abs(st[1] - t) <= G
for f in sys.argv[1:]:
    rows = json.load(open(f))
    tgt = [r for r in rows if r["of_interest"]]
    n = len(tgt)
    old = sum(ok(r["old"], r["truth_m"]) for r in tgt); new = sum(ok(r["new"], r["truth_m"]) for r in tgt)
    changed = [r for r in rows if r["old"] != r["new"]]
    others = [r for r in rows if not r["of_interest"]]
    oo = sum(ok(r["old"], r["truth_m"]) for r in others); on = sum(ok(r["new"], r["truth_m"]) for r in others)
    import statistics
    def err(rs, k): return [abs(r[k][1]-r["truth_m"]) for r in rs if r[k][0]=="ok" and r[k][1] is not None]
    print(f"{f.split('/')[-1]}: targets {n}: within 2 m old {old} new {new}; other objects {len(others)}: old {oo} new {on}; changed {len(changed)}; "
          f"median err old {statistics.median(err(tgt,'old')) if err(tgt,'old') else None:.3f} new {statistics.median(err(tgt,'new')) if err(tgt,'new') else None:.3f}")
    for r in changed:
        print("   ", r["item"], r["label"], "truth %.2f" % r["truth_m"], "old", r["old"][0], r["old"][1] and round(r["old"][1], 2), round(r["old"][2] or 0, 3), "-> new", r["new"][0], r["new"][1] and round(r["new"][1], 2))
