"""Bias and spread of the coherent detector's per-range-bin noise estimate on white noise
(unit-variance complex samples, so one beam hypothesis has mean 2 n_samples n_loops n_tx
n_rx), and the mean of the true-normalised beam-max cells against H_12.

    python notes/long-range/noise_estimate_bias.py SEED N_FRAMES   # session 12: 3 30
"""
import math, sys
import numpy as np
from metamoran.fusion.moving.beams import _beam_noise_power, _beam_powers
from metamoran.fusion.moving.coherent import _allowed_cells
from metamoran.fusion.moving.spectrum import _moving_spectrum
from metamoran.radar.array import mmwcas_array
from metamoran.radar.config import PRESETS
array = mmwcas_array(); config = PRESETS["range-320m"]
rng = np.random.default_rng(int(sys.argv[1])); n_frames=int(sys.argv[2])
shape = (config.n_loops, array.n_tx, array.n_rx, config.n_samples)
L = len(config.tx_order)
true = 2.0*config.n_samples*config.n_loops*array.n_tx*array.n_rx
ratios=[]; means=[]; q=[]
for _ in range(n_frames):
    cube = (rng.standard_normal(shape, dtype=np.float32)+1j*rng.standard_normal(shape, dtype=np.float32)).astype(np.complex64)
    spectrum = _moving_spectrum(cube, range_window="boxcar", doppler_window="boxcar")
    powers = _beam_powers(spectrum, config, array, fft_order=True)
    est = _beam_noise_power(powers, L)
    c = powers.shape[0]//2
    p = np.delete(powers, c, axis=0)/true
    ratios.append(np.median(est[5:])/true)
    means.append(p[:,5:].mean())
    q.append(np.mean(p[:,5:]>20.0))
print("median est/true", np.mean(ratios), np.std(ratios)/np.sqrt(n_frames))
print("mean of true-normalised powers", np.mean(means), "theory", sum(1/k for k in range(1,L+1)))
print("frac>20 true-normalised", np.mean(q), "theory", 1-(1-math.exp(-20))**L)
print("per-bin est spread", np.std(est[5:]/true))
