"""The capture's layout (REFERENCE.md §1): the four chips' file prefixes, the 2 GB rollover,
the ``*_idx.bin`` header and record dtypes, the file names, one chip's frame size, and the
checks a configuration must pass to be written or read as MMWCAS files.
"""

from __future__ import annotations

import re
from os import PathLike

import numpy as np

from ...errors import InputError
from ...radar.config import MMWCAS_RX_PER_CHIP, MMWCAS_TX_PER_CHIP, RadarConfig

CHIP_NAMES = ("master", "slave1", "slave2", "slave3")
"""File-name prefixes of the four AWR2243 chips, in RX order (REFERENCE.md §1)."""

DEFAULT_MAX_FILE_BYTES = 2**31
"""Data-file rollover size of the TDA2 capture card, 2 GB (REFERENCE.md §1)."""

IDX_HEADER_DTYPE = np.dtype(
    [("tag", "<u4"), ("version", "<u4"), ("flags", "<u4"), ("num_idx", "<u4"),
     ("data_file_size", "<u8")]
)
"""24-byte ``*_idx.bin`` header (TI ``getValidNumFrames`` comment, struct ``Info``)."""

IDX_RECORD_DTYPE = np.dtype(
    [("tag", "<u2"), ("version", "<u2"), ("flags", "<u4"), ("width", "<u2"),
     ("height", "<u2"), ("pitch_or_meta_size", "<u4", (4,)), ("size", "<u4"),
     ("timestamp", "<u8"), ("offset", "<u8")]
)
"""48-byte per-frame ``*_idx.bin`` record (TI struct ``BuffIdx``)."""

_IDX_VERSION = 1
"""``version`` this writer puts in index headers and records (TI's readers ignore it)."""

_FILE_NAME = re.compile(r"^(master|slave1|slave2|slave3)_(\d{4})_(data|idx)\.bin$")


def _slot_of_tx(config: RadarConfig, *, path: str | PathLike | None = None) -> np.ndarray:
    """Chirp slot of each TX id; requires ``tx_order`` to use TX 0..n-1 once each."""
    order = np.asarray(config.tx_order)
    n_tx = order.size
    if sorted(order.tolist()) != list(range(n_tx)):
        raise InputError(
            path, "tx_order",
            expected=f"each of TX 0..{n_tx - 1} exactly once per loop (TDM-MIMO)",
            found=list(config.tx_order),
        )
    return np.argsort(order)


def _check_mmwcas_config(config: RadarConfig, *, path: str | PathLike | None = None) -> None:
    _slot_of_tx(config, path=path)
    n_tx_max = len(CHIP_NAMES) * MMWCAS_TX_PER_CHIP
    if len(config.tx_order) > n_tx_max:
        raise InputError(path, "tx_order", expected=f"at most {n_tx_max} TX",
                         found=len(config.tx_order))


def frame_bytes_per_chip(config: RadarConfig) -> int:
    """Bytes of one frame in one chip's data file (16-bit I and Q per sample)."""
    return config.n_loops * config.n_chirps_per_loop * config.n_samples * MMWCAS_RX_PER_CHIP * 4
