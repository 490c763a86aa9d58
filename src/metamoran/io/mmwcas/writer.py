"""The bit-exact writer (:func:`write_mmwcas`): frames quantised to int16 I/Q pairs
(:func:`quantize_to_int16`), split by chip, with index files and 2 GB rollover, written
atomically.
"""

from __future__ import annotations

from os import PathLike
from pathlib import Path

import numpy as np

from ...radar.config import MMWCAS_RX_PER_CHIP, RadarConfig
from ..atomic import atomic_open
from .layout import (
    _FILE_NAME,
    _IDX_VERSION,
    CHIP_NAMES,
    DEFAULT_MAX_FILE_BYTES,
    IDX_HEADER_DTYPE,
    IDX_RECORD_DTYPE,
    _check_mmwcas_config,
    frame_bytes_per_chip,
)
from .mmwave_json import write_mmwave_json


def quantize_to_int16(samples: np.ndarray) -> tuple[np.ndarray, int]:
    """Round complex samples to the ADC's 16-bit words, clipping at full scale.

    Parameters
    ----------
    samples : ndarray, complex
        Samples in ADC counts (any shape).

    Returns
    -------
    pairs : ndarray of int16, shape ``samples.shape + (2,)``
        ``[..., 0]`` = I (real part), ``[..., 1]`` = Q (imaginary part), each rounded to
        the nearest integer (half to even, ``numpy.rint``) and clipped to
        [-32768, 32767].
    n_clipped : int
        How many components (I and Q counted separately) were clipped.

    Raises
    ------
    ValueError
        On NaN or infinite samples.
    """
    samples = np.asarray(samples)
    parts = np.stack([samples.real, samples.imag], axis=-1).astype(np.float64)
    if not np.all(np.isfinite(parts)):
        raise ValueError("samples must be finite to quantize them")
    rounded = np.rint(parts)
    low, high = np.iinfo(np.int16).min, np.iinfo(np.int16).max
    n_clipped = int(np.count_nonzero((rounded < low) | (rounded > high)))
    return np.clip(rounded, low, high).astype(np.int16), n_clipped


def _as_int16_pairs(frames: object, config: RadarConfig) -> np.ndarray:
    """(n_frames, loops, tx, 16, samples, 2) int16 from complex or int16 pairs."""
    if isinstance(frames, tuple) and len(frames) == 2:
        i_part, q_part = (np.asarray(a) for a in frames)
        if i_part.dtype != np.int16 or q_part.dtype != np.int16:
            raise ValueError("an (I, Q) pair of frames must be two int16 arrays")
        pairs = np.stack([i_part, q_part], axis=-1)
    else:
        array = np.asarray(frames)
        if array.dtype == np.int16 and array.ndim == 6 and array.shape[-1] == 2:
            pairs = array
        elif np.iscomplexobj(array):
            pairs, n_clipped = quantize_to_int16(array)
            exact = (pairs[..., 0] == array.real) & (pairs[..., 1] == array.imag)
            if n_clipped or not np.all(exact):
                raise ValueError(
                    "complex frames must hold int16 values; use quantize_to_int16 first"
                )
        else:
            raise ValueError(
                "frames must be complex (int16-valued), int16 with a last axis of 2 "
                f"(I, Q), or an (I, Q) pair of int16 arrays; got dtype {array.dtype}"
            )
    expected = (config.n_loops, config.n_chirps_per_loop,
                len(CHIP_NAMES) * MMWCAS_RX_PER_CHIP, config.n_samples, 2)
    if pairs.ndim != 6 or pairs.shape[1:] != expected:
        raise ValueError(
            "frames must have shape (n_frames, loops, tx, rx=16, samples) = "
            f"(n, {expected[0]}, {expected[1]}, {expected[2]}, {expected[3]}); "
            f"got {pairs.shape[:-1]}"
        )
    return pairs


def _chip_frame_bytes(frame_pairs: np.ndarray, config: RadarConfig, chip: int) -> bytes:
    """One frame of one chip in file order (loops, chirp slot, sample, RX, I/Q)."""
    rx = slice(chip * MMWCAS_RX_PER_CHIP, (chip + 1) * MMWCAS_RX_PER_CHIP)
    in_slots = frame_pairs[:, list(config.tx_order), rx]  # (loops, slot, 4, samples, 2)
    ordered = in_slots.transpose(0, 1, 3, 2, 4)
    if config.iq_swap:
        ordered = ordered[..., ::-1]
    return np.ascontiguousarray(ordered, dtype="<i2").tobytes()


def _idx_bytes(frame_bytes: int, n_frames: int, timestamps_us: np.ndarray) -> bytes:
    header = np.zeros(1, dtype=IDX_HEADER_DTYPE)
    header["version"] = _IDX_VERSION
    header["num_idx"] = n_frames
    header["data_file_size"] = n_frames * frame_bytes
    records = np.zeros(n_frames, dtype=IDX_RECORD_DTYPE)
    records["version"] = _IDX_VERSION
    records["size"] = frame_bytes
    records["timestamp"] = timestamps_us
    records["offset"] = np.arange(n_frames, dtype=np.uint64) * np.uint64(frame_bytes)
    return header.tobytes() + records.tobytes()


def write_mmwcas(
    directory: str | PathLike,
    frames: object,
    config: RadarConfig,
    *,
    max_file_bytes: int = DEFAULT_MAX_FILE_BYTES,
    timestamp_start_us: int = 0,
    name: str | None = None,
) -> Path:
    """Write frames as an MMWCAS capture folder, exactly as mmWave Studio lays it out.

    Parameters
    ----------
    directory : path-like
        Output folder (created if needed).
    frames : ndarray or tuple
        Shape ``(n_frames, loops, tx, rx=16, samples)`` in TX-id order: complex with
        int16 values, or int16 with a trailing (I, Q) axis as from
        :func:`quantize_to_int16`, or an ``(I, Q)`` pair of int16 arrays.
    config : RadarConfig
        Chirp schedule; ``tx_order[k]`` is the TX that sends chirp slot ``k``.
    max_file_bytes : int, optional
        A chip's data file rolls over to the next ``NNNN`` before it would exceed this
        size, at a frame boundary (TDA2: 2 GB).
    timestamp_start_us : int, optional
        Timestamp of frame 0 in the index records; frame ``i`` gets
        ``timestamp_start_us + round(i * frame_period_s * 1e6)``.
    name : str, optional
        Stem of ``<name>.mmwave.json`` (default: the folder's name).

    Returns
    -------
    Path
        ``directory``.

    Notes
    -----
    Each file is written through :func:`metamoran.io.atomic.atomic_open`; chip files of
    higher rollover numbers left in ``directory`` by an earlier capture are removed. The
    index
    header gets tag 0, version 1, flags 0, numIdx and dataFileSize of its data file;
    each record gets size = frame bytes, the timestamp and the frame's byte offset.
    """
    directory = Path(directory)
    _check_mmwcas_config(config)
    if timestamp_start_us < 0:
        raise ValueError(f"timestamp_start_us must be >= 0, got {timestamp_start_us}")
    pairs = _as_int16_pairs(frames, config)
    n_frames = pairs.shape[0]
    frame_bytes = frame_bytes_per_chip(config)
    frames_per_file = max_file_bytes // frame_bytes
    if frames_per_file < 1:
        raise ValueError(
            f"max_file_bytes={max_file_bytes} is smaller than one chip frame ({frame_bytes})"
        )
    timestamps_us = timestamp_start_us + np.rint(
        np.arange(n_frames) * config.frame_period_s * 1e6
    ).astype(np.uint64)
    directory.mkdir(parents=True, exist_ok=True)
    n_files = max(1, -(-n_frames // frames_per_file))
    for file_index in range(n_files):
        first = file_index * frames_per_file
        last = min(n_frames, first + frames_per_file)
        for chip, chip_name in enumerate(CHIP_NAMES):
            stem = f"{chip_name}_{file_index:04d}"
            with atomic_open(directory / f"{stem}_data.bin") as handle:
                for f in range(first, last):
                    handle.write(_chip_frame_bytes(pairs[f], config, chip))
            idx = _idx_bytes(frame_bytes, last - first, timestamps_us[first:last])
            with atomic_open(directory / f"{stem}_idx.bin") as handle:
                handle.write(idx)
    write_mmwave_json(directory / f"{name or directory.name}.mmwave.json", config)
    _remove_stale_rollover_files(directory, n_files)
    return directory


def _remove_stale_rollover_files(directory: Path, n_files: int) -> None:
    """Delete chip files NNNN >= n_files left by an earlier, longer capture in the folder
    (the reader would otherwise take them for frames of this one)."""
    for entry in directory.iterdir():
        match = _FILE_NAME.match(entry.name)
        if match and int(match.group(2)) >= n_files:
            entry.unlink()
