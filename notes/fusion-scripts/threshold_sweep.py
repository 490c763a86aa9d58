"""What a higher P(d) detection threshold would do, from bystanders.py rows:
threshold_sweep.py ROWS.json [...] -- T1,T2,...   (z = 6 + 2 logit(confidence): the
pipeline's confidence is a logistic of the robust z-score around its threshold 6)."""
import json
import math
import sys

split = sys.argv.index("--")
rows = [r for path in sys.argv[1:split] for r in json.load(open(path))]
thresholds = [float(t) for t in sys.argv[split + 1].split(",")]


def z_of(conf):
    if conf is None:
        return None
    if conf >= 1.0:
        return math.inf
    return 6.0 + 2.0 * math.log(conf / (1.0 - conf))


for t in thresholds:
    for who in ("target", "other"):
        sel = [r for r in rows if r["err"] is not None and r["target"] == (who == "target")]
        good = [r for r in sel if abs(r["err"]) <= 2.0]
        bad = [r for r in sel if abs(r["err"]) > 2.0]
        lost = [r for r in good if z_of(r["confidence"]) < t]
        caught = [r for r in bad if z_of(r["confidence"]) < t]
        print(f"T={t:5.1f} {who:6s}: ranged {len(sel)}, good {len(good)} (lost {len(lost)}), "
              f"gross {len(bad)} (now not_found {len(caught)})"
              + "".join(f"\n      lost: {r['item']} {r['id']} {r['label']} err {r['err']:.2f} "
                        f"z {z_of(r['confidence']):.1f}" for r in lost))
