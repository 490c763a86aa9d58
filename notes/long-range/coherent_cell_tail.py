import numpy as np, math, sys
from metamoran.radar.array import mmwcas_array
from metamoran.radar.config import PRESETS
from metamoran.fusion.moving.spectrum import _moving_spectrum
from metamoran.fusion.moving.beams import _beam_powers, _beam_noise_power
from metamoran.fusion.moving.coherent import _allowed_cells
array = mmwcas_array(); config = PRESETS["range-320m"]
rng = np.random.default_rng(int(sys.argv[1])); nfr = int(sys.argv[2])
shape = (config.n_loops, array.n_tx, array.n_rx, config.n_samples)
L = len(config.tx_order)
ts = [19, 20, 21, 22, 23]
cells = np.zeros(len(ts)); n = 0
where = []
for i in range(nfr):
    cube = (rng.standard_normal(shape, dtype=np.float32) + 1j * rng.standard_normal(shape, dtype=np.float32)).astype(np.complex64)
    spec = _moving_spectrum(cube, range_window="boxcar", doppler_window="boxcar")
    p = _beam_powers(spec, config, array, fft_order=True)
    p /= _beam_noise_power(p, L)[None, :, None]
    allowed = _allowed_cells(p.shape[:2], config, min_range_m=1.0, zero_doppler_guard_bins=0)
    y = p[allowed]  # (cells, beams)
    n += y.size
    cells += [np.sum(y > t) for t in ts]
    if np.any(y > 22):
        idx = np.argwhere((p > 22) & allowed[:, :, None])
        where += [tuple(int(v) for v in ix) for ix in idx]
for t, c in zip(ts, cells):
    print(t, int(c), "theory", round(n * (1 - (1 - math.exp(-t))**L), 2))
print(where)
