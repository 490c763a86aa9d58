"""Channel calibration speed on one TI-default frame (64 loops x 12 TX x 16 RX x 256).

``calibration_apply``: :func:`metamoran.radar.calibration.apply_calibration` (builds the
(12, 16, 256) correction table and multiplies the frame once, complex64), against a
literal transcription of TI's ``calibrationCascade/datapath.m`` (per-TX ``repmat`` of
the frequency and phase correction, complex128) as the baseline. Target: no more than
1.5x the time of copying the frame (``frame_copy``, the memory-bandwidth floor of any
pass over the cube), i.e. one pass; on an idle core that is a few ms of the 40 ms
``frame_processing`` budget.
``calibration_apply_hoisted``: the multiply alone with the table from
:func:`calibration_correction` computed once per capture (no baseline).
``calibration_estimate``: :func:`estimate_calibration` on the same frame (no target).
"""

from __future__ import annotations

import numpy as np

from harness import median_seconds, record
from metamoran.radar.calibration import (
    apply_calibration,
    calibration_correction,
    estimate_calibration,
)
from metamoran.radar.config import PRESETS


def _ti_literal(cube, calibration, config):
    """datapath.m: for each chirp slot, exp vector (conj-transposed), repmat, multiply."""
    range_mat = calibration.range_bin + 1
    peak_mat = calibration.peak_value
    tx_ref = config.tx_order[0]
    n = config.n_samples
    out = np.empty(cube.shape, dtype=np.complex128)
    for tx in config.tx_order:
        freq = ((range_mat[tx, :] - range_mat[tx_ref, 0]) * calibration.sample_rate_hz
                / config.sample_rate_hz * config.slope_hz_per_s / calibration.slope_hz_per_s)
        freq = 2 * np.pi * freq / (n * calibration.interp)
        correction = np.conj(np.exp(1j * np.outer(np.arange(n), freq))).T  # (16, n)
        freq_mat = np.repeat(correction[None], config.n_loops, axis=0)
        phase = peak_mat[tx_ref, 0] / peak_mat[tx, :]
        phase = phase / np.abs(phase)
        phase_mat = np.repeat(np.repeat(phase[None, :, None], n, axis=2), config.n_loops, 0)
        out[:, tx] = cube[:, tx] * freq_mat * phase_mat
    return out


def run() -> list[dict]:
    config = PRESETS["ti-default"]
    rng = np.random.default_rng(0)
    shape = (config.n_loops, 12, 16, config.n_samples)
    cube = (rng.standard_normal(shape) + 1j * rng.standard_normal(shape)).astype(np.complex64)
    calibration = estimate_calibration(cube, config)
    fast = median_seconds(lambda: apply_calibration(cube, calibration, config))
    literal = median_seconds(lambda: _ti_literal(cube, calibration, config), repeat=5)
    table = calibration_correction(calibration, config)
    hoisted = median_seconds(lambda: np.multiply(cube, table, dtype=np.complex64))
    estimate = median_seconds(lambda: estimate_calibration(cube, config), repeat=5)
    copy = median_seconds(cube.copy)
    return [
        record("calibration_apply", fast, baseline="ti_datapath_literal",
               baseline_median_s=literal, frame_copy_s=copy,
               target_max_ratio_to_copy=1.5, ratio_to_copy=fast / copy,
               frame_shape=list(shape)),
        record("calibration_apply_hoisted", hoisted, frame_shape=list(shape)),
        record("calibration_estimate", estimate, frame_shape=list(shape)),
    ]
