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

References
----------
TI mmWave Studio ``4chip_cascade_MIMO_example``: ``readBinFile`` (frame layout),
``getValidNumFrames`` (index header), ``Cascade_Capture.lua`` (2 GB rollover).
Paper Sec. 7 ("Implementation"): raw I/Q from the MMWCAS-RF-EVM with the TDA2 card.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from decimal import Decimal
from os import PathLike
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..radar.config import (  # the per-chip counts are defined beside the JSON reader
    MMWCAS_RX_PER_CHIP,
    MMWCAS_TX_PER_CHIP,
    RadarConfig,
    read_mmwave_json,
)
from .atomic import atomic_open, atomic_write_json

__all__ = [
    "CHIP_NAMES",
    "MMWCAS_RX_PER_CHIP",
    "MMWCAS_TX_PER_CHIP",
    "IDX_HEADER_DTYPE",
    "IDX_RECORD_DTYPE",
    "DEFAULT_MAX_FILE_BYTES",
    "MmwcasFrames",
    "open_mmwcas",
    "write_mmwcas",
    "write_mmwave_json",
    "mmwave_json_dict",
    "quantize_to_int16",
    "read_idx_file",
    "frame_bytes_per_chip",
]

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


# --- configuration ------------------------------------------------------------------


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


def _in_unit(value: float, exponent: int) -> float:
    """``value * 10**exponent`` by shifting the decimal point of ``repr(value)``.

    Exact in decimal (5e-06 s becomes 5.0 us, not 5.000000000000001), so the JSON holds
    the numbers a person would type into mmWave Studio.
    """
    return float(Decimal(repr(float(value))).scaleb(exponent))


def mmwave_json_dict(config: RadarConfig) -> dict:
    """The mmWave Studio cascade configuration document for ``config``.

    Four devices (master, slave1, slave2, slave3) share one profile; each device has one
    chirp entry per chirp slot ``k`` whose ``txEnable`` mask has bit ``b`` set when TX
    ``config.tx_order[k] = 3 * device + b`` belongs to that device (0x0 otherwise).
    :func:`metamoran.radar.config.read_mmwave_json` reads it back to ``config``.

    Notes
    -----
    Units as mmWave Studio writes them: GHz, MHz/us, us, ksps, ms (REFERENCE.md §1).
    Values are exact decimal shifts of the SI values; reading them back by multiplying
    with a power of ten (as ``read_mmwave_json`` does) may differ from the original by
    one unit in the last place (e.g. 5.0 * 1e-6 != 5e-06 in binary floating point).
    """
    _check_mmwcas_config(config)
    devices = []
    for dev, _name in enumerate(CHIP_NAMES):
        chirps = []
        for slot, tx in enumerate(config.tx_order):
            own = dev * MMWCAS_TX_PER_CHIP <= tx < (dev + 1) * MMWCAS_TX_PER_CHIP
            mask = 1 << (tx - dev * MMWCAS_TX_PER_CHIP) if own else 0
            chirps.append({"rlChirpCfg_t": {
                "chirpStartIdx": slot, "chirpEndIdx": slot, "profileId": 0,
                "startFreqVar_MHz": 0.0, "freqSlopeVar_KHz_usec": 0.0,
                "idleTimeVar_usec": 0.0, "adcStartTimeVar_usec": 0.0,
                "txEnable": hex(mask),
            }})
        devices.append({
            "mmWaveDeviceId": dev,
            "rfConfig": {
                "rlChanCfg_t": {"rxChannelEn": "0xF", "txChannelEn": "0x7",
                                "cascading": 1 if dev == 0 else 2},
                "rlAdcOutCfg_t": {"fmt": {"b2AdcBits": 2, "b2AdcOutFmt": 1}},
                "rlProfiles": [{"rlProfileCfg_t": {
                    "profileId": 0,
                    "startFreqConst_GHz": _in_unit(config.start_freq_hz, -9),
                    "idleTimeConst_usec": _in_unit(config.idle_time_s, 6),
                    "adcStartTimeConst_usec": _in_unit(config.adc_start_time_s, 6),
                    "rampEndTime_usec": _in_unit(config.ramp_end_time_s, 6),
                    "freqSlopeConst_MHz_usec": _in_unit(config.slope_hz_per_s, -12),
                    "numAdcSamples": config.n_samples,
                    "digOutSampleRate": _in_unit(config.sample_rate_hz, -3),
                    "rxGain_dB": config.rx_gain_db,
                }}],
                "rlChirps": chirps,
                "rlFrameCfg_t": {
                    "chirpStartIdx": 0, "chirpEndIdx": config.n_chirps_per_loop - 1,
                    "numLoops": config.n_loops, "numFrames": config.n_frames,
                    "framePeriodicity_msec": _in_unit(config.frame_period_s, 3),
                    "triggerSelect": 1 if dev == 0 else 2,
                },
            },
            "rawDataCaptureConfig": {"rlDevDataFmtCfg_t": {
                "iqSwapSel": int(config.iq_swap), "chInterleave": 0,
            }},
        })
    return {
        "configGenerator": {"createdBy": "metamoran", "isConfigIntermediate": 0},
        "currentVersion": {"jsonCfgVersion": {"major": 0, "minor": 4, "patch": 0}},
        "systemConfig": {"summary": "MMWCAS-RF-EVM 4-chip cascade, TDM-MIMO"},
        "mmWaveDevices": devices,
    }


def write_mmwave_json(path: str | PathLike, config: RadarConfig) -> Path:
    """Write ``config`` as a mmWave Studio cascade ``*.mmwave.json`` (atomically).

    Parameters
    ----------
    path : path-like
        Output file, conventionally ``<name>.mmwave.json``.
    config : RadarConfig
        Its ``tx_order`` must use TX 0..n-1 once each, n <= 12.

    Returns
    -------
    Path
        ``path``. See :func:`mmwave_json_dict` for the content.
    """
    return atomic_write_json(path, mmwave_json_dict(config))


# --- writer ---------------------------------------------------------------------------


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


# --- reader ---------------------------------------------------------------------------


@dataclass(frozen=True)
class _ChipFile:
    """One chip data file: its path and how many whole frames it holds."""

    path: Path
    n_frames: int


class MmwcasFrames:
    """Lazy, memory-mapped frames of an MMWCAS capture (a :class:`types.FrameSource`).

    Built by :func:`open_mmwcas`, which validates every file first. ``frame(i)`` maps
    the global frame index to a rollover file and reads one frame from each chip.

    Attributes
    ----------
    directory : Path
        The capture folder.
    config : RadarConfig
        Its chirp configuration.
    timestamps_us : ndarray of uint64
        Per-frame timestamps from the master index files.
    """

    def __init__(
        self,
        directory: Path,
        config: RadarConfig,
        files: list[tuple[_ChipFile, ...]],
        timestamps_us: np.ndarray,
    ) -> None:
        self.directory = directory
        self.config = config
        self.timestamps_us = timestamps_us
        self._files = files
        self._tx_of_slot = np.asarray(config.tx_order)
        self._first_frame = np.cumsum([0] + [f[0].n_frames for f in files])
        self._values_per_frame = frame_bytes_per_chip(config) // 2
        self._maps: dict[tuple[int, int], np.memmap] = {}

    @property
    def n_frames(self) -> int:
        """Frames in the capture, over all rollover files."""
        return int(self._first_frame[-1])

    @property
    def shape(self) -> tuple[int, int, int, int]:
        """Shape of one frame: (loops, tx, rx, samples)."""
        c = self.config
        return (c.n_loops, c.n_chirps_per_loop, len(CHIP_NAMES) * MMWCAS_RX_PER_CHIP,
                c.n_samples)

    def _memmap(self, file_index: int, chip: int) -> np.memmap:
        key = (file_index, chip)
        if key not in self._maps:
            self._maps[key] = np.memmap(self._files[file_index][chip].path, dtype="<i2",
                                        mode="r")
        return self._maps[key]

    def frame(self, index: int) -> np.ndarray:
        """Frame ``index`` (0-based), complex64 (loops, tx, rx, samples), TX-id order.

        Notes
        -----
        Equivalent to decoding each chip file as TI's ``readBinFile`` does and reordering
        chirp slots by ``TxToEnable`` (tested against a literal transcription). Fast
        form: each (I, Q) int16 pair is moved as one 32-bit word. Per chip, one
        memory-map slice of the frame viewed as words (loops, slot, samples, 4) is
        transposed to (loops, slot, 4, samples) and scattered, slot ``k`` to TX
        ``tx_order[k]``, into a word buffer (loops, tx, 16, samples); one conversion
        then turns the words' int16 halves into the float32 (real, imag) pairs of the
        complex64 output. Moving words rather than int16 or float32 values halves the
        strided traffic of the transpose (about 3x faster than transposing pairs).
        """
        if isinstance(index, bool) or not isinstance(index, int | np.integer):
            raise TypeError(f"frame index must be an integer, got {type(index).__name__}")
        if not 0 <= index < self.n_frames:
            raise InputError(self.directory, "frame index",
                             expected=f"0..{self.n_frames - 1}", found=int(index))
        file_index = int(np.searchsorted(self._first_frame, index, side="right") - 1)
        local = int(index - self._first_frame[file_index])
        loops, n_tx, n_rx, n_samples = self.shape
        words = np.empty((loops, n_tx, n_rx, n_samples), dtype="<u4")
        start = local * self._values_per_frame
        for chip in range(len(CHIP_NAMES)):
            raw = self._memmap(file_index, chip)[start:start + self._values_per_frame]
            raw = raw.view("<u4").reshape(loops, n_tx, n_samples, MMWCAS_RX_PER_CHIP)
            rx = slice(chip * MMWCAS_RX_PER_CHIP, (chip + 1) * MMWCAS_RX_PER_CHIP)
            words[:, self._tx_of_slot, rx] = raw.transpose(0, 1, 3, 2)
        out = np.empty(words.shape, dtype=np.complex64)
        halves = words.view("<i2").reshape(-1, 2)
        out.view(np.float32).reshape(-1, 2)[:] = halves[:, ::-1] if self.config.iq_swap else halves
        return out

    def __len__(self) -> int:
        return self.n_frames

    def __repr__(self) -> str:
        return f"MmwcasFrames({str(self.directory)!r}, n_frames={self.n_frames})"


def open_mmwcas(
    directory: str | PathLike,
    *,
    config: RadarConfig | None = None,
    config_source: str | PathLike | None = None,
) -> MmwcasFrames:
    """Open an MMWCAS capture folder for lazy frame access, validating every file.

    Parameters
    ----------
    directory : path-like
        Folder with ``<chip>_NNNN_data.bin``, ``<chip>_NNNN_idx.bin`` and a
        ``*.mmwave.json``.
    config : RadarConfig, optional
        The chirp configuration; by default read from the folder's only
        ``*.mmwave.json`` with :func:`metamoran.radar.config.read_mmwave_json`.
    config_source : path-like, optional
        The file a given ``config`` comes from (``capture.json``), blamed when the chip
        files hold frames of another size than it gives. Without it (and with a
        ``config``) such a mismatch is reported against the data or index file.

    Returns
    -------
    MmwcasFrames
        Frames over all rollover files, in file order.

    Raises
    ------
    InputError
        Missing folder, configuration or chip file; a data file shorter than its index
        header says (truncated) or not a whole number of frames; an index header whose
        numIdx or dataFileSize disagrees with its data file; chips with different frame
        counts. When a data file and its index records agree on a frame size that the
        configuration does not give (numAdcSamples or numLoops wrong in the
        ``*.mmwave.json``), the configuration file is named, with its values.

    Notes
    -----
    Nothing but the index files is read here; data are memory-mapped on first use.
    """
    directory = Path(directory)
    if not directory.is_dir():
        raise InputError(directory, "MMWCAS capture folder", expected="a directory",
                         found="missing" if not directory.exists() else "a file")
    if config is None:
        config_source = _find_mmwave_json(directory)
        config = read_mmwave_json(config_source)
        names = ("numAdcSamples", "numLoops")
    else:
        names = ("radar.config.n_samples", "radar.config.n_loops")
    _check_mmwcas_config(config, path=directory)
    frame_bytes = frame_bytes_per_chip(config)
    source = None if config_source is None else _ConfigSource(
        Path(config_source),
        f"{frame_bytes} bytes = {names[0]} {config.n_samples} x {config.n_chirps_per_loop} "
        f"chirps x {names[1]} {config.n_loops} x {MMWCAS_RX_PER_CHIP} RX x 4 bytes (I, Q)",
    )
    files, timestamps = [], []
    for file_index in _file_indices(directory):
        chips = []
        for chip_name in CHIP_NAMES:
            stem = f"{chip_name}_{file_index:04d}"
            data_path, idx_path = directory / f"{stem}_data.bin", directory / f"{stem}_idx.bin"
            n_frames, stamps = _validate_chip_file(data_path, idx_path, frame_bytes, source)
            if chips and n_frames != chips[0].n_frames:
                raise InputError(data_path, "frames in chip file",
                                 expected=f"{chips[0].n_frames} (as {chips[0].path.name})",
                                 found=n_frames)
            if not chips:
                timestamps.append(stamps)
            chips.append(_ChipFile(data_path, n_frames))
        files.append(tuple(chips))
    return MmwcasFrames(directory, config, files, np.concatenate(timestamps))


def _find_mmwave_json(directory: Path) -> Path:
    found = sorted(directory.glob("*.mmwave.json"))
    if len(found) != 1:
        raise InputError(directory, "mmWave Studio configuration",
                         expected="exactly one *.mmwave.json",
                         found=[p.name for p in found] or "none")
    return found[0]


def _file_indices(directory: Path) -> list[int]:
    """Rollover indices 0..K-1; a gap or a lone chip file names the missing file."""
    present: dict[int, set[str]] = {}
    for entry in directory.iterdir():
        match = _FILE_NAME.match(entry.name)
        if match:
            present.setdefault(int(match.group(2)), set()).add(entry.name)
    n_files = max(present, default=-1) + 1
    for file_index in range(max(n_files, 1)):
        for chip_name in CHIP_NAMES:
            for kind, what in (("data", "chip data file"), ("idx", "chip index file")):
                file_name = f"{chip_name}_{file_index:04d}_{kind}.bin"
                if file_name not in present.get(file_index, set()):
                    raise InputError(directory / file_name, what, expected="present",
                                     found="missing")
    return list(range(n_files))


@dataclass(frozen=True)
class _ConfigSource:
    """Where the configuration came from, and how it gives the frame size (for errors)."""

    path: Path
    frame_size: str


def _recorded_frame_bytes(idx_raw: bytes, num_idx: int, data_size: int) -> int | None:
    """The frame size an index file's records give, if they describe the data file
    consistently (equal sizes, offsets 0, size, 2 size, ..., numIdx x size = file size)."""
    records_end = IDX_HEADER_DTYPE.itemsize + num_idx * IDX_RECORD_DTYPE.itemsize
    if num_idx < 1 or len(idx_raw) < records_end:
        return None
    records = np.frombuffer(idx_raw, dtype=IDX_RECORD_DTYPE, count=num_idx,
                            offset=IDX_HEADER_DTYPE.itemsize)
    size = int(records["size"][0])
    offsets = np.arange(num_idx, dtype=np.uint64) * np.uint64(size)
    if size < 1 or size * num_idx != data_size or np.any(records["size"] != size) or np.any(
            records["offset"] != offsets):
        return None
    return size


def _validate_chip_file(
    data_path: Path, idx_path: Path, frame_bytes: int, source: _ConfigSource | None = None
) -> tuple[int, np.ndarray]:
    """Check one data file against its index file; return (frames, timestamps)."""
    idx_raw = idx_path.read_bytes()
    if len(idx_raw) < IDX_HEADER_DTYPE.itemsize:
        raise InputError(idx_path, "index file header",
                         expected=f">= {IDX_HEADER_DTYPE.itemsize} bytes",
                         found=f"{len(idx_raw)} bytes")
    header = np.frombuffer(idx_raw, dtype=IDX_HEADER_DTYPE, count=1)[0]
    num_idx, header_size = int(header["num_idx"]), int(header["data_file_size"])
    data_size = data_path.stat().st_size
    if data_size < header_size:
        raise InputError(data_path, "data file size (truncated)",
                         expected=f"{header_size} bytes (idx header dataFileSize)",
                         found=f"{data_size} bytes")
    if data_size > header_size:
        raise InputError(idx_path, "idx header dataFileSize",
                         expected=f"{data_size} bytes (size of {data_path.name})",
                         found=f"{header_size} bytes")
    if source is not None and (data_size % frame_bytes or num_idx != data_size // frame_bytes):
        recorded = _recorded_frame_bytes(idx_raw, num_idx, data_size)
        if recorded is not None:
            raise InputError(source.path, "frame size of one chip",
                             expected=f"{recorded} bytes (the records of {idx_path.name}: "
                                      f"{num_idx} frames filling {data_path.name})",
                             found=source.frame_size)
    if data_size % frame_bytes:
        raise InputError(data_path, "data file size",
                         expected=f"a multiple of the frame size {frame_bytes} bytes"
                                  + ("" if source is None else f" ({source.path.name})"),
                         found=f"{data_size} bytes")
    n_frames = data_size // frame_bytes
    if num_idx != n_frames:
        raise InputError(idx_path, "idx header numIdx",
                         expected=f"{n_frames} frames (data file size / frame size)",
                         found=num_idx)
    records_end = IDX_HEADER_DTYPE.itemsize + n_frames * IDX_RECORD_DTYPE.itemsize
    if len(idx_raw) < records_end:
        raise InputError(idx_path, "index file size",
                         expected=f">= {records_end} bytes ({n_frames} records)",
                         found=f"{len(idx_raw)} bytes")
    records = np.frombuffer(idx_raw, dtype=IDX_RECORD_DTYPE, count=n_frames,
                            offset=IDX_HEADER_DTYPE.itemsize)
    return n_frames, records["timestamp"].copy()


def read_idx_file(path: str | PathLike) -> tuple[np.void, np.ndarray]:
    """Header and records of one ``*_idx.bin`` (no cross-check with its data file).

    Returns
    -------
    header : numpy.void
        One :data:`IDX_HEADER_DTYPE` record.
    records : ndarray
        ``numIdx`` :data:`IDX_RECORD_DTYPE` records (fewer if the file is short).
    """
    raw = Path(path).read_bytes()
    if len(raw) < IDX_HEADER_DTYPE.itemsize:
        raise InputError(path, "index file header",
                         expected=f">= {IDX_HEADER_DTYPE.itemsize} bytes",
                         found=f"{len(raw)} bytes")
    header = np.frombuffer(raw, dtype=IDX_HEADER_DTYPE, count=1)[0]
    available = (len(raw) - IDX_HEADER_DTYPE.itemsize) // IDX_RECORD_DTYPE.itemsize
    count = min(int(header["num_idx"]), available)
    records = np.frombuffer(raw, dtype=IDX_RECORD_DTYPE, count=count,
                            offset=IDX_HEADER_DTYPE.itemsize)
    return header, records
