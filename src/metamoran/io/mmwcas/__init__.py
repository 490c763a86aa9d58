"""TI MMWCAS-RF-EVM cascade captures: lazy memory-mapped reader and bit-exact writer.

A capture folder holds, per chip (``master``, ``slave1``, ``slave2``, ``slave3``) and per
rollover file ``NNNN`` (0000, 0001, ...), a data file ``<chip>_NNNN_data.bin`` and an
index file ``<chip>_NNNN_idx.bin``, plus one ``*.mmwave.json`` with the configuration
(REFERENCE.md §1, "Files of one capture").

Data layout per chip file (REFERENCE.md §1, "Data layout per chip file"): whole frames
one after another, no header. One frame is ``n_loops x n_chirps x n_samples x 4 x 2``
little-endian int16 values, nested (slowest first) loop, chirp slot, sample, RX, I/Q,
i.e. a C-order array of shape ``(loops, chirps, samples, rx=4, 2)``; I before Q unless
``iqSwapSel`` is set. The chips concatenate along RX: master RX1-4, slave1 RX5-8,
slave2 RX9-12, slave3 RX13-16.

Index file (TI ``getValidNumFrames``): a 24-byte header (uint32 tag, version, flags,
numIdx = valid frames in the data file, uint64 dataFileSize), then numIdx 48-byte
records (TI ``BuffIdx``: uint32 size at +28, uint64 timestamp at +32, uint64 byte offset
of the frame in the data file at +40).

In memory a frame is complex64 ``(loops, tx, rx, samples)`` with TX in TX-id order
(ARCHITECTURE.md): chirp slot ``k`` is sent by TX ``config.tx_order[k]``.

Modules
-------
- ``layout``: chip names, rollover size, index dtypes, frame size, configuration checks.
- ``mmwave_json``: :func:`mmwave_json_dict`, :func:`write_mmwave_json`.
- ``writer``: :func:`write_mmwcas`, :func:`quantize_to_int16`.
- ``reader``: :func:`open_mmwcas`, :class:`MmwcasFrames`, :func:`mmwcas_files`,
  :func:`read_idx_file`.

References
----------
TI mmWave Studio ``4chip_cascade_MIMO_example``: ``readBinFile`` (frame layout),
``getValidNumFrames`` (index header), ``Cascade_Capture.lua`` (2 GB rollover).
Paper Sec. 8 ("Implementation and Evaluation"): raw I/Q from the MMWCAS-RF-EVM with the TDA2 card.
"""

from __future__ import annotations

from ...radar.config import MMWCAS_RX_PER_CHIP, MMWCAS_TX_PER_CHIP
from .layout import (
    CHIP_NAMES,
    DEFAULT_MAX_FILE_BYTES,
    IDX_HEADER_DTYPE,
    IDX_RECORD_DTYPE,
    frame_bytes_per_chip,
)
from .mmwave_json import mmwave_json_dict, write_mmwave_json
from .reader import MmwcasFrames, mmwcas_files, open_mmwcas, read_idx_file
from .writer import quantize_to_int16, write_mmwcas

__all__ = [
    "CHIP_NAMES",
    "MMWCAS_RX_PER_CHIP",
    "MMWCAS_TX_PER_CHIP",
    "IDX_HEADER_DTYPE",
    "IDX_RECORD_DTYPE",
    "DEFAULT_MAX_FILE_BYTES",
    "MmwcasFrames",
    "open_mmwcas",
    "mmwcas_files",
    "write_mmwcas",
    "write_mmwave_json",
    "mmwave_json_dict",
    "quantize_to_int16",
    "read_idx_file",
    "frame_bytes_per_chip",
]
