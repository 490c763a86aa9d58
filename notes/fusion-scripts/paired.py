"""Paired old (HEAD, metamoran_old) vs new (worktree) score_capture on cached seed-1 captures.
CPU seconds per pipeline stage (the stage timer switched to time.process_time in both)."""
import pickle, sys, time, json
from contextlib import contextmanager
import numpy as np
sys.path.insert(0, "/tmp/old_clutter/pkg")
import metamoran.eval.scene as new_scene, metamoran_old.eval.scene as old_scene
import metamoran.fusion.pipeline as new_pipe, metamoran_old.fusion.pipeline as old_pipe
def cpu_stage(self, name):
    @contextmanager
    def cm():
        t = time.process_time(); yield
        self.timing[name] = self.timing.get(name, 0.0) + time.process_time() - t
    return cm()
new_pipe._Timer.stage = cpu_stage; old_pipe._Timer.stage = cpu_stage
caps = pickle.load(open("/tmp/clut/caps.pkl", "rb"))
reps = int(sys.argv[1]) if len(sys.argv) > 1 else 1
sel = [int(x) for x in sys.argv[2].split(",")] if len(sys.argv) > 2 else range(len(caps))
s, c = caps[0]; old_scene.score_capture(c, scenario=s["scenario"], spec=s); new_scene.score_capture(c, scenario=s["scenario"], spec=s)  # warm-up
def diff(a, b):
    worst = 0.0; same_status = True
    for x, y in zip(a["objects"], b["objects"], strict=True):
        same_status &= x["status"] == y["status"]
        for key in ("depth_m", "depth_error_m", "imaging_error_m"):
            for m in set(x[key]) | set(y[key]):
                u, v = x[key].get(m), y[key].get(m)
                if (u is None) != (v is None): return False, np.inf
                if u is not None: worst = max(worst, abs(u - v))
    return same_status, worst
rows = []
for k in sel:
    s, c = caps[k]
    to, tn = [], []
    for _ in range(reps):
        ro = old_scene.score_capture(c, scenario=s["scenario"], spec=s); to.append(ro["timing_s"])
        rn = new_scene.score_capture(c, scenario=s["scenario"], spec=s); tn.append(rn["timing_s"])
    st = {stage: (float(np.median([t.get(stage, 0) for t in to])), float(np.median([t.get(stage, 0) for t in tn]))) for stage in ("clutter", "objects", "total")}
    same, worst = diff(ro, rn)
    obj = ro["objects"][0] if ro["objects"] else {}
    rows.append(dict(key=f'{s["scenario"]}/{s["index"]}', label=obj.get("label"), status=obj.get("status"), stages=st, same_status=same, max_abs_diff=worst,
                     old_err=obj.get("depth_error_m", {}).get("metamoran"), new_err=(rn["objects"][0]["depth_error_m"].get("metamoran") if rn["objects"] else None),
                     old_img=obj.get("imaging_error_m", {}).get("metamoran")))
    r = rows[-1]
    print(f'{r["key"]:14s} {str(r["label"]):9s} {str(r["status"]):10s} clutter {st["clutter"][0]:.3f}/{st["clutter"][1]:.3f} objects {st["objects"][0]:.3f}/{st["objects"][1]:.3f} total {st["total"][0]:.3f}/{st["total"][1]:.3f} same_status {same} maxdiff {worst:.3g} err {r["old_err"]} {r["new_err"]}', flush=True)
json.dump(rows, open(sys.argv[3] if len(sys.argv) > 3 else "/tmp/clut/paired.json", "w"), indent=1)
co = np.array([r["stages"]["clutter"][0] + r["stages"]["objects"][0] for r in rows]); cn = np.array([r["stages"]["clutter"][1] + r["stages"]["objects"][1] for r in rows])
for stage in ("clutter", "objects", "total"):
    o = np.array([r["stages"][stage][0] for r in rows]); n = np.array([r["stages"][stage][1] for r in rows])
    print(f"{stage}: median old {np.median(o):.3f} new {np.median(n):.3f}  sum old {o.sum():.2f} new {n.sum():.2f} ratio of sums {o.sum()/n.sum():.2f}")
print(f"clutter+objects: median old {np.median(co):.3f} new {np.median(cn):.3f} sum {co.sum():.2f} -> {cn.sum():.2f} ratio {co.sum()/cn.sum():.2f}; per-scene ratio median {np.median(co/np.maximum(cn,1e-9)):.2f}")
