import json, sys, statistics as st
base = json.load(open(sys.argv[1]))
for f in sys.argv[2:]:
    new = json.load(open(f))
    for name, pick in (("depth", lambda x: not x["item"].startswith("long")), ("lrs", lambda x: x["item"].startswith("long"))):
        b = [x for x in base if pick(x)]; n = [x for x in new if pick(x)]
        def summ(r):
            e = [abs(x["err"]) for x in r if x["err"] is not None]
            if not e: return "n=0"
            return f"n={len(e)} med {st.median(e):.3f} mean {st.mean(e):.2f} >1m {sum(v>1 for v in e)}"
        print(f, name, "base", summ(b), "| new", summ(n))
        for x, y in zip(b, n):
            assert x["item"] == y["item"]
            if x["status"] != y["status"] or (x["err"] is None) != (y["err"] is None) or (x["err"] is not None and abs(x["err"] - y["err"]) > 0.02):
                print("   ", x["item"], x["label"], round(x["truth"], 1), "mono", round(x["mono"] or -1, 1), "bounds", y["bounds"] and [round(v, 1) for v in y["bounds"]], x["status"], x["err"] and round(x["err"], 2), "->", y["status"], y["err"] and round(y["err"], 2), y["why"])
