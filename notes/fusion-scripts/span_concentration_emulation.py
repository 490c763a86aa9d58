"""Offline emulation of the span-concentration rule on the peak records of
session10-diagnostic-hooks.patch (MM_PEAKDIAG=FILE.jsonl while `metamoran eval` runs).

Args: KEY (conc: raw unweighted heatmap; conc_res: the matched filter samples, Hann)
THRESHOLD_DB RELATIVE_LEVEL. A chosen peak below the threshold is replaced by the strongest
candidate at or above it; prints fixes and breaks against the truth (within 2 m)."""
import json, sys, re, glob
import numpy as np
truth = {}
for s in (41, 42, 43, 44):
    for o in json.load(open(f"/tmp/newheat/dev{s}/outcomes.json"))["outcomes"]:
        if not o["ok"]: continue
        r = o["result"]; sp = r["spec"]
        for ob in r["objects"]:
            truth[(sp["scenario"], sp["seed"], sp["index"], ob["id"])] = (ob["truth_depth_m"], ob["depth_error_m"].get("metamoran"), ob["status"])
recs = {}
for f in sorted(glob.glob("/tmp/s10/peak_pk_*.jsonl")):
    for line in open(f):
        r = json.loads(line)
        m = re.match(r"<simulated (\S+) seed=(\d+) index=(\d+)>", r["root"])
        key = (m[1], int(m[2]), int(m[3]), r["target"])
        if key in truth and key not in recs: recs[key] = r
key_ = sys.argv[1] if len(sys.argv) > 1 else "conc"
c0 = float(sys.argv[2]) if len(sys.argv) > 2 else 0.0
rel = float(sys.argv[3]) if len(sys.argv) > 3 else 0.1
ok_c, bad_c, bad_t = [], [], []
fix = brk = 0
for key, r in sorted(recs.items()):
    t, err, st = truth[key]
    if st != "ok" or err is None: continue
    chosen = r["chosen"]; right = abs(chosen - t) <= 2.0
    pk = r["peaks"]
    if not pk: continue
    ch = min(pk, key=lambda p: abs(p["d"] - chosen))
    tp = min(pk, key=lambda p: abs(p["d"] - t))
    tp_ok = abs(tp["d"] - t) <= 1.0
    (ok_c if right else bad_c).append(ch[key_])
    if not right and tp_ok: bad_t.append(tp[key_])
    # hypothetical: if chosen conc < c0, take the strongest candidate (>= rel*max) with conc >= c0
    pmax = max(p["p"] for p in pk)
    if ch[key_] < c0:
        cands = [p for p in pk if p["p"] >= rel * pmax and p[key_] >= c0]
        if cands:
            new = max(cands, key=lambda p: p["p"])["d"]
            nr = abs(new - t) <= 2.0
            if nr and not right: fix += 1
            if right and not nr: brk += 1
            if nr != right or len(sys.argv) > 4:
                print(key, r["label"], f"truth {t:.2f} chosen {chosen:.2f} ({ch[key_]:.1f}) -> {new:.2f}", "FIX" if nr and not right else ("BREAK" if right and not nr else "same"))
pc = lambda v: np.round(np.percentile(v, [10, 25, 50, 75, 90]), 1)
print("chosen right", len(ok_c), pc(ok_c)); print("chosen wrong", len(bad_c), pc(bad_c)); print("truth peak when wrong", len(bad_t), pc(bad_t) if bad_t else None)
print("rule", key_, c0, rel, "fix", fix, "break", brk)
