"""Paired old/new _sum_tones on captured real inputs (process_time, medians)."""
import importlib.util, sys, time, pickle, numpy as np
def load(root, name):
    sys.path.insert(0, root)
    for m in [k for k in sys.modules if k.startswith('metamoran')]: del sys.modules[m]
    import metamoran.sim.radar_signal as rs
    sys.path.pop(0)
    return rs
old = load('/tmp/old_tones/src', 'old'); new = load('/work/wt-tones/src', 'new')
assert old.__file__ != new.__file__
repeat = int(sys.argv[2]) if len(sys.argv) > 2 else 3
for c in pickle.load(open(sys.argv[1], 'rb')):
    args = (c['amplitude'], c['omega'], c['n_samples'], c['chirp_rate'])
    to, tn = [], []
    for _ in range(repeat):
        t = time.process_time(); ro = old._sum_tones(*args, **c['kw']); to.append(time.process_time() - t)
        t = time.process_time(); rn = new._sum_tones(*args, **c['kw']); tn.append(time.process_time() - t)
    scale = np.abs(c['amplitude']).sum(0)[:, None]
    # literal reference on a few channels
    n = np.arange(c['n_samples'])
    cols = np.linspace(0, c['amplitude'].shape[1] - 1, 4).astype(int)
    lit_err_o = lit_err_n = 0
    for col in cols:
        ph = c['omega'][:, col, None] * n
        if c['chirp_rate'] is not None:
            cr = c['chirp_rate']; ph = ph + (cr[:, col] if cr.ndim == 2 else cr)[:, None] * n**2
        lit = c['amplitude'][:, col] @ np.exp(1j * ph)
        lit_err_o = max(lit_err_o, np.abs(ro[col] - lit).max() / scale[col, 0])
        lit_err_n = max(lit_err_n, np.abs(rn[col] - lit).max() / scale[col, 0])
    mo, mn = np.median(to), np.median(tn)
    print(c['amplitude'].shape, 'drift' if c['chirp_rate'] is not None else 'static',
          f"old {mo:.3f} new {mn:.3f} ratio {mo/mn:.1f}x  err vs literal old {lit_err_o:.1e} new {lit_err_n:.1e}  new-old {(np.abs(rn-ro)/scale).max():.1e}")
