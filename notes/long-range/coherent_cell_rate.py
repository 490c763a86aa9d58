import numpy as np, math, sys
from metamoran.radar.array import mmwcas_array
from metamoran.radar.config import PRESETS
from metamoran.radar.cfar import max_exponential_sum_threshold
from metamoran.fusion.moving.spectrum import _moving_spectrum
from metamoran.fusion.moving.beams import _beam_powers, _beam_noise_power
from metamoran.fusion.moving.coherent import _allowed_cells
array = mmwcas_array(); config = PRESETS["range-320m"]
rng = np.random.default_rng(int(sys.argv[1])); nfr = int(sys.argv[2])
shape = (config.n_loops, array.n_tx, array.n_rx, config.n_samples)
L = len(config.tx_order)
frames_over = 0; cells = {20.0: 0, 21.0: 0}; ncell = 0; tau = None
for i in range(nfr):
    cube = (rng.standard_normal(shape, dtype=np.float32) + 1j * rng.standard_normal(shape, dtype=np.float32)).astype(np.complex64)
    spec = _moving_spectrum(cube, range_window="boxcar", doppler_window="boxcar")
    p = _beam_powers(spec, config, array, fft_order=True)
    p /= _beam_noise_power(p, L)[None, :, None]
    allowed = _allowed_cells(p.shape[:2], config, min_range_m=1.0, zero_doppler_guard_bins=0)
    if tau is None:
        tau = max_exponential_sum_threshold(0.01 / (int(allowed.sum()) * p.shape[-1]), n_max=L)
    y = p[allowed]
    ncell += y.size
    frames_over += int(np.any(y > tau))
    for t in cells: cells[t] += int(np.sum(y > t))
exp = {t: round(ncell * (1 - (1 - math.exp(-t)) ** L), 1) for t in cells}
print("frames", nfr, "tau", round(tau, 3), "frames with a cell over tau", frames_over, "cells", cells, "expected", exp, flush=True)
