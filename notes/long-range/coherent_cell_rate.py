"""Noise-only tail of the coherent moving detector's cell statistic (white noise,
``PRESETS["range-320m"]``): per threshold the normalised beam-max cells above it against
the exponential model ``n (1 - (1 - e^-t)^L)``, and the frames with a cell over the
detector's own threshold (0.01 false alarms per frame), with the estimated noise power
and with the true one (the cube's samples are unit-variance complex Gaussian, so one beam
hypothesis has mean ``2 n_samples n_loops n_tx n_rx``), and the cells over it.

    python notes/long-range/coherent_cell_rate.py SEED N_FRAMES
"""
import math
import sys

import numpy as np

from metamoran.fusion.moving.beams import _beam_noise_power, _beam_powers
from metamoran.fusion.moving.coherent import _allowed_cells
from metamoran.fusion.moving.spectrum import _moving_spectrum
from metamoran.radar.array import mmwcas_array
from metamoran.radar.cfar import max_exponential_sum_threshold
from metamoran.radar.config import PRESETS

THRESHOLDS = (19.0, 20.0, 21.0, 22.0, 23.0)

array = mmwcas_array()
config = PRESETS["range-320m"]
rng = np.random.default_rng(int(sys.argv[1]))
n_frames = int(sys.argv[2])
shape = (config.n_loops, array.n_tx, array.n_rx, config.n_samples)
n_alias = len(config.tx_order)
cells = dict.fromkeys(THRESHOLDS, 0)
n_cells = frames_over = frames_over_true = cells_over = 0
true_noise = 2.0 * config.n_samples * config.n_loops * array.n_tx * array.n_rx
tau = None
for _ in range(n_frames):
    cube = (rng.standard_normal(shape, dtype=np.float32)
            + 1j * rng.standard_normal(shape, dtype=np.float32)).astype(np.complex64)
    spectrum = _moving_spectrum(cube, range_window="boxcar", doppler_window="boxcar")
    powers = _beam_powers(spectrum, config, array, fft_order=True)
    estimated = _beam_noise_power(powers, n_alias)
    true_values = powers / true_noise
    powers /= estimated[None, :, None]
    allowed = _allowed_cells(powers.shape[:2], config, min_range_m=1.0,
                             zero_doppler_guard_bins=0)
    if tau is None:
        tau = max_exponential_sum_threshold(0.01 / (int(allowed.sum()) * powers.shape[-1]),
                                            n_max=n_alias)
    values = powers[allowed]
    n_cells += values.size
    frames_over += int(np.any(values > tau))
    cells_over += int(np.sum(values > tau))
    frames_over_true += int(np.any(true_values[allowed] > tau))
    for t in THRESHOLDS:
        cells[t] += int(np.sum(values > t))
for t in THRESHOLDS:
    expected = n_cells * (1 - (1 - math.exp(-t)) ** n_alias)
    print(f"cells above {t:g}: {cells[t]} (expected {expected:.1f})")
print(f"{n_frames} frames, threshold {tau:.3f}: {frames_over} frames with a cell over it "
      f"({cells_over} cells); with the true noise power {frames_over_true} frames")
