"""``radar_calibration.json``: read and write the TI channel calibration (CAPTURE_FORMAT.md).

The file holds TI's ``RangeMat``/``PeakValMat`` layout: rows TX1..TX12, columns RX1..RX16
in device order, ``range_bin`` 0-based, ``peak_value`` as ``[re, im]`` pairs.
``n_samples`` (samples per chirp of the calibration capture) is an optional extension
key; files without it are read with ``n_samples = None``.
"""

from __future__ import annotations

import json
from os import PathLike
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..radar.calibration import MMWCAS_N_RX as _N_RX
from ..radar.calibration import MMWCAS_N_TX as _N_TX
from ..types import RadarCalibration
from .atomic import atomic_write_text
from .json_fields import describe_json_value, is_finite_number, read_json_object

__all__ = ["read_radar_calibration", "write_radar_calibration", "calibration_to_dict"]

FORMAT_NAME = "metamoran.radar_calibration"
FORMAT_VERSION = 1


def calibration_to_dict(calibration: RadarCalibration) -> dict:
    """The JSON document of :func:`write_radar_calibration` as a dict."""
    range_bin = np.asarray(calibration.range_bin)
    peak_value = np.asarray(calibration.peak_value, dtype=np.complex128)
    if range_bin.shape != (_N_TX, _N_RX) or peak_value.shape != (_N_TX, _N_RX):
        raise InputError(
            None, "calibration table shape", expected=(_N_TX, _N_RX),
            found=(range_bin.shape, peak_value.shape),
        )
    doc = {
        "format": FORMAT_NAME,
        "version": FORMAT_VERSION,
        "board": calibration.board,
        "slope_hz_per_s": float(calibration.slope_hz_per_s),
        "sample_rate_hz": float(calibration.sample_rate_hz),
        "target_range_m": float(calibration.target_range_m),
        "interp": int(calibration.interp),
        "reference": [int(calibration.reference[0]), int(calibration.reference[1])],
        "range_bin": range_bin.astype(int).tolist(),
        "peak_value": np.stack([peak_value.real, peak_value.imag], axis=-1).tolist(),
    }
    if calibration.n_samples is not None:
        doc["n_samples"] = int(calibration.n_samples)
    return doc


def write_radar_calibration(path: str | PathLike, calibration: RadarCalibration) -> Path:
    """Write ``radar_calibration.json`` atomically (temporary file, then rename).

    Parameters
    ----------
    path : path-like
        Destination file.
    calibration : RadarCalibration
        The calibration to store.

    Returns
    -------
    Path
        The written file.

    Notes
    -----
    Floats are written with Python's shortest round-trip repr, so reading the file back
    gives bit-identical ``peak_value``. Each TX row of ``range_bin`` and ``peak_value``
    is on one line.
    """
    path = Path(path)
    return atomic_write_text(path, _format_document(calibration_to_dict(calibration)))


def _format_document(doc: dict) -> str:
    """JSON with one line per TX row of the 12 x 16 tables (readable, still plain JSON)."""
    lines = []
    for key, value in doc.items():
        if key in ("range_bin", "peak_value"):
            rows = ",\n    ".join(json.dumps(row) for row in value)
            lines.append(f'  "{key}": [\n    {rows}\n  ]')
        else:
            lines.append(f"  {json.dumps(key)}: {json.dumps(value)}")
    return "{\n" + ",\n".join(lines) + "\n}\n"


def read_radar_calibration(path: str | PathLike) -> RadarCalibration:
    """Read and validate ``radar_calibration.json``.

    Parameters
    ----------
    path : path-like
        The file (CAPTURE_FORMAT.md, "Radar calibration file").

    Returns
    -------
    RadarCalibration
        ``range_bin`` int64 (12, 16), ``peak_value`` complex128 (12, 16).

    Raises
    ------
    InputError
        Missing file, invalid JSON, wrong format/version, missing keys, wrong types or
        shapes, bins outside the ``interp``-times padded spectrum, zero peaks or a
        reference outside the table; the message names the file and the key.
    """
    path = Path(path)
    doc = read_json_object(path, "radar calibration")
    if doc.get("format") != FORMAT_NAME:
        raise InputError(path, "format", expected=FORMAT_NAME, found=doc.get("format"))
    if doc.get("version") != FORMAT_VERSION:
        raise InputError(path, "version", expected=FORMAT_VERSION, found=doc.get("version"))
    slope_hz_per_s = _number(doc, path, "slope_hz_per_s", nonzero=True)
    sample_rate_hz = _number(doc, path, "sample_rate_hz", positive=True)
    target_range_m = _number(doc, path, "target_range_m", positive=True)
    interp = _integer(doc, path, "interp", minimum=1)
    board = doc.get("board", "mmwcas")
    if not isinstance(board, str):
        raise InputError(path, "board", expected="string", found=board)
    n_samples = None
    if "n_samples" in doc:
        n_samples = _integer(doc, path, "n_samples", minimum=1)
    reference = _reference(doc, path)
    range_bin = _range_bin(doc, path, interp=interp, n_samples=n_samples)
    peak_value = _peak_value(doc, path)
    return RadarCalibration(
        slope_hz_per_s=slope_hz_per_s,
        sample_rate_hz=sample_rate_hz,
        target_range_m=target_range_m,
        interp=interp,
        reference=reference,
        range_bin=range_bin,
        peak_value=peak_value,
        board=board,
        n_samples=n_samples,
    )


# --- validation helpers -----------------------------------------------------------------


def _number(doc: dict, path: Path, key: str, *, positive=False, nonzero=False) -> float:
    if key not in doc:
        raise InputError(path, key, expected="present", found="missing")
    value = doc[key]
    if not is_finite_number(value):
        raise InputError(path, key, expected="finite number", found=value)
    if positive and value <= 0:
        raise InputError(path, key, expected="> 0", found=value)
    if nonzero and value == 0:
        raise InputError(path, key, expected="non-zero", found=value)
    return float(value)


def _integer(doc: dict, path: Path, key: str, *, minimum: int) -> int:
    if key not in doc:
        raise InputError(path, key, expected="present", found="missing")
    value = doc[key]
    if not isinstance(value, int) or isinstance(value, bool) or value < minimum:
        raise InputError(path, key, expected=f"integer >= {minimum}", found=value)
    return value


def _reference(doc: dict, path: Path) -> tuple[int, int]:
    value = doc.get("reference")
    ok = (
        isinstance(value, list)
        and len(value) == 2
        and all(isinstance(v, int) and not isinstance(v, bool) for v in value)
        and 0 <= value[0] < _N_TX
        and 0 <= value[1] < _N_RX
    )
    if not ok:
        raise InputError(
            path, "reference", expected=f"[tx 0..{_N_TX - 1}, rx 0..{_N_RX - 1}]", found=value
        )
    return int(value[0]), int(value[1])


def _table(doc: dict, path: Path, key: str, shape: tuple[int, ...]) -> np.ndarray:
    """``doc[key]`` as an object array of ``shape`` (entries checked by the caller).

    A regular nested list of another shape is reported by its shape; an irregular one
    (a number where a list belongs, a list of the wrong length) by its first such entry.
    """
    value = doc.get(key)
    if value is None:
        raise InputError(path, key, expected="present", found="missing")
    try:
        table = np.array(value, dtype=object)
    except ValueError:
        table = None
    regular = table is not None and table.ndim == len(shape) and not any(
        isinstance(entry, list | dict) for entry in table.flat)
    if regular and table.shape == shape:
        return table
    if regular:
        raise InputError(path, f"{key} shape", expected=shape, found=table.shape)
    where, entry = _first_irregular(value, shape, key)
    raise InputError(path, f"{key} shape", expected=shape,
                     found=f"{describe_json_value(entry)} at {where}" if where else "ragged")


def _first_irregular(value: object, shape: tuple[int, ...], where: str) -> tuple[str, object]:
    """JSON location and value of the first entry that breaks the nesting ``shape``."""
    if not shape:
        return (where, value) if isinstance(value, list | dict) else ("", None)
    if not isinstance(value, list) or len(value) != shape[0]:
        return where, value
    for index, item in enumerate(value):
        found = _first_irregular(item, shape[1:], f"{where}[{index}]")
        if found[0]:
            return found
    return "", None


def _range_bin(doc: dict, path: Path, *, interp: int, n_samples: int | None) -> np.ndarray:
    table = _table(doc, path, "range_bin", (_N_TX, _N_RX))
    if not all(isinstance(v, int) and not isinstance(v, bool) for v in table.flat):
        raise InputError(path, "range_bin", expected="integers", found="non-integer entries")
    bins = table.astype(np.int64)
    upper = None if n_samples is None else interp * n_samples - 1
    if bins.min() < 0 or (upper is not None and bins.max() > upper):
        raise InputError(
            path, "range_bin values", expected=f"0..{upper if upper is not None else 'N-1'}",
            found=f"{bins.min()}..{bins.max()}",
        )
    return bins


def _peak_value(doc: dict, path: Path) -> np.ndarray:
    table = _table(doc, path, "peak_value", (_N_TX, _N_RX, 2))
    if not all(is_finite_number(v) for v in table.flat):
        raise InputError(path, "peak_value", expected="finite numbers", found="other entries")
    pairs = table.astype(np.float64)
    peaks = pairs[..., 0] + 1j * pairs[..., 1]
    if np.any(peaks == 0):
        raise InputError(path, "peak_value", expected="non-zero complex values", found="0")
    return peaks
