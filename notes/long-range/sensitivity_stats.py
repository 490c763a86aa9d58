"""Largest detection statistics of ``detect_moving`` against its thresholds (Session 4).

Runs on a tree with ``session4-sensitivity-detector.patch`` applied (the single-file
``fusion/moving.py`` of c1384ee or earlier; the re-test and top-k helpers exist only there).

Usage (from the tree root, after ``sensitivity_frames.py OUTDIR``)::

    PYTHONPATH=src python notes/long-range/sensitivity_stats.py OUTDIR PATTERN OUT.json

Per cached frame (``OUTDIR/PATTERN*.pkl``): the largest on-grid coherent value (max over
beams and aliasing integers, over the per-beam noise), the largest re-tested value of the
straddle re-test (every on-grid local maximum within 4 dB of its threshold re-tested, more
than the detector's 2.5 dB margin), the largest full-window Doppler sum and the largest
top-3 sum, each with its threshold at 0.01 false alarms per frame (the session-2 on-grid
threshold, the re-test's oversampled one, the full sum at half and at the whole budget,
the top-3 at half). For target frames (a ``SweepCapture``) the same restricted to range
bins within 3 m of the true depth. All in dB over the per-beam noise.
"""

from __future__ import annotations

import glob
import json
import pickle
import sys

import numpy as np

from metamoran.fusion import moving as mv
from metamoran.radar.cfar import (
    find_peaks,
    max_exponential_sum_threshold,
    top_k_exponential_sum_threshold,
)
from metamoran.radar.processing import range_bin_to_m


def _db(x: float) -> float:
    return float(10.0 * np.log10(x))


def _stats(cube, config, array, near_range_m=None) -> dict:
    spectrum = mv._moving_spectrum(cube.astype(np.complex64), range_window="boxcar",
                                   doppler_window="boxcar")
    n_doppler, _, _, n_range = spectrum.shape
    powers = mv._beam_powers(spectrum, config, array, fft_order=True)
    beam_noise = mv._beam_noise_power(powers, 12)
    powers /= beam_noise[None, :, None].astype(np.float32)
    n_beams = powers.shape[-1]
    allowed = mv._allowed_cells((n_doppler, n_range), config, min_range_m=1.0,
                                zero_doppler_guard_bins=0)
    rows = np.flatnonzero(allowed.any(axis=1))
    columns = allowed.any(axis=0)
    if near_range_m is not None:
        range_m = range_bin_to_m(np.arange(n_range), config, n_range)
        columns &= np.abs(range_m - near_range_m) <= 3.0
    grid_tau = max_exponential_sum_threshold(0.01 / (int(allowed.sum()) * n_beams), n_max=12)
    retest_tau = max_exponential_sum_threshold(
        0.01 / (mv._RETEST_POINTS_PER_CELL_BEAM * n_doppler * n_range * n_beams), n_max=12)
    coherent = powers.max(axis=-1)
    mask = allowed & columns[None, :]
    peaks = find_peaks(coherent, mv._threshold_result(coherent, mask, retest_tau / 10**0.4))
    refined = 0.0
    if peaks:
        cells = np.array([peak.index for peak in peaks])
        refined = float(mv._retest_off_grid(spectrum, powers, cells, beam_noise, config,
                                            array).power.max())
    full = mv._open_row_sum(powers, allowed.any(axis=1))[columns]
    range_idx, beam_idx = np.nonzero(np.broadcast_to(columns[:, None], (n_range, n_beams)))
    top3 = mv._top_k_sums(powers, rows, range_idx, beam_idx, 3)
    window = len(rows)
    return dict(
        grid_db=_db(float(coherent[mask].max())), grid_tau_db=_db(grid_tau),
        retest_db=_db(refined) if refined else None, retest_tau_db=_db(retest_tau),
        full_sum=float(full.max()),
        full_tau_half=max_exponential_sum_threshold(0.005 / (n_range * n_beams),
                                                    n_integrated=window, n_max=12),
        full_tau_whole=max_exponential_sum_threshold(0.01 / (n_range * n_beams),
                                                     n_integrated=window, n_max=12),
        top3=float(top3.max()),
        top3_tau=top_k_exponential_sum_threshold(0.005 / (n_range * n_beams), n_cells=window,
                                                 k=3, n_max=12),
    )


def main(out_dir: str, pattern: str, out_path: str) -> None:
    records = []
    for path in sorted(glob.glob(f"{out_dir}/{pattern}*.pkl")):
        with open(path, "rb") as handle:
            frame = pickle.load(handle)
        if isinstance(frame, dict):
            record = _stats(frame["cube"], frame["config"], frame["array"])
        else:
            record = _stats(frame.cube, frame.config, frame.array, frame.truth_range_m)
        record["frame"] = path.rsplit("/", 1)[-1]
        print(json.dumps({k: round(v, 2) if isinstance(v, float) else v
                          for k, v in record.items()}), flush=True)
        records.append(record)
    with open(out_path, "w") as handle:
        json.dump(records, handle, indent=1)


if __name__ == "__main__":
    main(*sys.argv[1:4])
