"""Record cancel_peaks / matched_filter calls of some scenes, replay old vs new, time + compare."""
import pickle, sys, time, importlib
import numpy as np
sys.path.insert(0, "/tmp/old_clutter/pkg")
import metamoran.fusion.clutter as newc
import metamoran.fusion.pipeline as newp
import metamoran.fusion.matched_filter as newmf
import metamoran_old.fusion.clutter as oldc
import metamoran_old.fusion.matched_filter as oldmf
from metamoran.eval.scene import score_capture
caps = pickle.load(open("/tmp/clut/caps.pkl", "rb"))
sel = [int(x) for x in sys.argv[1].split(",")]
calls, mfcalls = [], []
orig = newp.cancel_peaks
def rec(*a, **k):
    calls.append((a, k)); return oldc.cancel_peaks(*a, **k)
origmf = newp.matched_filter
def recmf(*a, **k):
    mfcalls.append((a, k)); return oldmf.matched_filter(*a, **k)
newp.cancel_peaks = rec; newp.matched_filter = recmf
for k in sel:
    s, c = caps[k]; score_capture(c, scenario=s["scenario"], spec=s)
newp.cancel_peaks = orig; newp.matched_filter = origmf
print(len(calls), "cancel_peaks calls", len(mfcalls), "matched_filter calls", flush=True)
reps = int(sys.argv[2]) if len(sys.argv) > 2 else 3
def tm(f, a, k):
    t = time.process_time(); r = f(*a, **k); return time.process_time() - t, r
def paired(old_fn, new_fn, a, k):
    """Median CPU time of old and new over ``reps`` alternated calls, and their last results."""
    o, n = [], []
    for _ in range(reps):
        dt, ro = tm(old_fn, a, k); o.append(dt)
        dt, rn = tm(new_fn, a, k); n.append(dt)
    return np.median(o), np.median(n), ro, rn
to = tn = 0.0; same = True; stats = []
for a, k in calls:
    mo, mn, ro, rn = paired(oldc.cancel_peaks, newc.cancel_peaks, a, k)
    to += mo; tn += mn
    ok = (len(ro.components) == len(rn.components) and ro.n_cycles == rn.n_cycles and ro.stop_reason == rn.stop_reason)
    same &= ok
    if ok and ro.components:
        big = max(abs(x.amplitude) for x in ro.components)
        dr = [abs(x.range_m - y.range_m) for x, y in zip(ro.components, rn.components)]
        du = [abs(x.sin_azimuth - y.sin_azimuth) for x, y in zip(ro.components, rn.components)]
        strong = [abs(x.amplitude) > 0.05 * big for x in ro.components]
        da = [abs(x.amplitude - y.amplitude) / big for x, y in zip(ro.components, rn.components)]
        stats.append((len(ro.components), sum(d == 0 and e == 0 for d, e in zip(dr, du)),
                      max(d for d, s_ in zip(dr, strong) if s_), max(dr), max(du), max(da),
                      float(np.abs(ro.residual - rn.residual).max() / np.abs(a[0]).max())))
        print("call", len(stats), "components", stats[-1][0], "bit-identical", stats[-1][1], "max |dr| strong %.2g all %.2g m, |du| %.2g, |da|/max %.2g, residual %.2g" % stats[-1][2:], flush=True)
maxd = max(s_[3] for s_ in stats) if stats else 0.0
print("calls", len(calls), "same counts/cycles/stop", same, "components", sum(s_[0] for s_ in stats), "bit-identical", sum(s_[1] for s_ in stats))
print(f"cancel_peaks old {to:.3f} new {tn:.3f} ratio {to/tn:.2f} same {same} maxdiff {maxd:.3g}")
to = tn = 0.0; maxd = 0.0
for a, k in mfcalls:
    mo, mn, ro, rn = paired(oldmf.matched_filter, newmf.matched_filter, a, k)
    to += mo; tn += mn
    maxd = max(maxd, float(np.abs(ro.power - rn.power).max() / np.abs(ro.power).max()))
print(f"matched_filter old {to:.3f} new {tn:.3f} ratio {to/tn:.2f} maxreldiff {maxd:.3g}")
