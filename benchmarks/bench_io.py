"""Capture I/O speed: reading one MMWCAS frame (TI default cascade profile).

``mmwcas_frame_read``: :meth:`MmwcasFrames.frame` on a 64-loop x 12-TX x 16-RX x 256-
sample frame (12.6 MB of int16 over four chip files), against a literal transcription of
TI's MATLAB ``readBinFile`` + ``TxToEnable`` reordering as the baseline. Target: well
under the 40 ms ``frame_processing`` budget it is part of (no more than 10 ms).
``mmwcas_write``: :func:`write_mmwcas` of two such frames (no target).
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np

from harness import median_seconds, record
from metamoran.io.mmwcas import CHIP_NAMES, open_mmwcas, write_mmwcas
from metamoran.radar.config import PRESETS


def _ti_literal_frame(folder: Path, frame_idx: int, config) -> np.ndarray:
    """TI readBinFile per chip (1-based frameIdx), concatenated along RX, TxToEnable."""
    n_values = config.n_samples * config.n_chirps_per_loop * config.n_loops * 4 * 2
    chips = []
    for name in CHIP_NAMES:
        with open(folder / f"{name}_0000_data.bin", "rb") as fp:
            fp.seek((frame_idx - 1) * n_values * 2)
            adc = np.fromfile(fp, dtype="<u2", count=n_values).astype(np.float64)
        adc[adc >= 2**15] -= 2**16
        adc = adc[0::2] + 1j * adc[1::2]
        cube = adc.reshape((4, config.n_samples, config.n_chirps_per_loop, config.n_loops),
                           order="F")
        chips.append(cube.transpose(1, 3, 0, 2))
    data = np.concatenate(chips, axis=2)
    out = np.empty_like(data)
    out[..., list(config.tx_order)] = data
    return out


def run() -> list[dict]:
    config = PRESETS["ti-default"]
    rng = np.random.default_rng(0)
    shape = (2, config.n_loops, config.n_chirps_per_loop, 16, config.n_samples, 2)
    pairs = rng.integers(-2048, 2048, size=shape).astype(np.int16)
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp) / "radar"
        write_s = median_seconds(lambda: write_mmwcas(folder, pairs, config), repeat=3)
        source = open_mmwcas(folder)
        read_s = median_seconds(lambda: source.frame(1), repeat=15)
        baseline_s = median_seconds(lambda: _ti_literal_frame(folder, 2, config), repeat=5)
        frame_bytes = pairs[0].nbytes
    return [
        record("mmwcas_frame_read", read_s, baseline="literal TI readBinFile (numpy)",
               baseline_median_s=baseline_s, target_s=0.010, frame_bytes=frame_bytes),
        record("mmwcas_write", write_s, frames=2, frame_bytes=frame_bytes),
    ]
