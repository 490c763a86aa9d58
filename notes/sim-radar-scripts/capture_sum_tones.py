import numpy as np, sys, pickle, time
import metamoran.sim.radar_signal.tones as rs
orig = rs._sum_tones
calls = []
def wrap(amplitude, omega, n_samples, chirp_rate=None, **kw):
    t=time.process_time(); out = orig(amplitude, omega, n_samples, chirp_rate, **kw)
    dt=time.process_time()-t
    calls.append(dict(amplitude=amplitude, omega=omega, n_samples=n_samples, chirp_rate=chirp_rate, kw=kw, t=dt))
    return out
import metamoran.sim.radar_signal.frames as rs_frames
import metamoran.sim.radar_signal.moving as rs_moving
rs_frames._sum_tones = rs_moving._sum_tones = wrap  # its callers
from metamoran.eval.suite import paper_suite
from metamoran.eval.scene import simulated_scene_capture
specs=[s for s in paper_suite(seed=1) if s["stratum"]==sys.argv[1]]
spec=specs[int(sys.argv[2])]
t=time.process_time(); simulated_scene_capture(spec); print("total", time.process_time()-t)
for c in calls:
    om=c['omega']; d=om.max(1)-om.min(1)
    print(c['amplitude'].shape, c['n_samples'], None if c['chirp_rate'] is None else c['chirp_rate'].shape, "spread max", d.max(), "om range", om.min(), om.max(), "t", round(c['t'],3))
# keep largest static call and first few moving calls
static=[c for c in calls if c['chirp_rate'] is None]
moving=[c for c in calls if c['chirp_rate'] is not None]
keep = sorted(static, key=lambda c:-c['t'])[:1] + moving[:3]
pickle.dump(keep, open(sys.argv[3],'wb'))
