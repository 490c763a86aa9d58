"""The lazy, memory-mapped reader (:func:`open_mmwcas`, :class:`MmwcasFrames`): finds the
chips' data and index files and the ``*.mmwave.json``, checks each file against the
configuration and its index (:func:`read_idx_file`), and reads frames on demand.
"""

from __future__ import annotations

from dataclasses import dataclass
from os import PathLike
from pathlib import Path

import numpy as np

from ...errors import InputError
from ...radar.config import MMWCAS_RX_PER_CHIP, RadarConfig, read_mmwave_json
from .layout import (
    _FILE_NAME,
    CHIP_NAMES,
    IDX_HEADER_DTYPE,
    IDX_RECORD_DTYPE,
    _check_mmwcas_config,
    frame_bytes_per_chip,
)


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
    directory = _capture_folder(directory)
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


def mmwcas_files(directory: str | PathLike, *, with_config: bool = True) -> tuple[Path, ...]:
    """The files an MMWCAS capture folder consists of.

    Parameters
    ----------
    directory : path-like
        The folder mmWave Studio recorded into.
    with_config : bool
        Include the folder's ``*.mmwave.json`` (False: the chip files only, for a
        recording whose configuration is kept elsewhere).

    Returns
    -------
    tuple of Path
        Its ``*.mmwave.json`` (with ``with_config``), then the data and index file of
        each chip (``master_0000_data.bin``, ``master_0000_idx.bin``,
        ``slave1_0000_data.bin``, ...) of every rollover file in order. Other files in
        the folder (logs, scripts) are not part of the capture.

    Raises
    ------
    InputError
        Not a folder; not exactly one ``*.mmwave.json`` (with ``with_config``); a chip
        file missing (as :func:`open_mmwcas`, which also checks the files' contents).
    """
    directory = _capture_folder(directory)
    files = [_find_mmwave_json(directory)] if with_config else []
    for file_index in _file_indices(directory):
        for chip_name in CHIP_NAMES:
            files += [directory / f"{chip_name}_{file_index:04d}_{kind}.bin"
                      for kind in ("data", "idx")]
    return tuple(files)


def _capture_folder(directory: str | PathLike) -> Path:
    directory = Path(directory)
    if not directory.is_dir():
        raise InputError(directory, "MMWCAS capture folder", expected="a directory",
                         found="missing" if not directory.exists() else "a file")
    return directory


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
