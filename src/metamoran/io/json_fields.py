"""Field checks shared by the hand-validated JSON readers.

``camera.json`` and ``extrinsics.json`` (:mod:`metamoran.calib`), ``PAIRS.json`` and
``radar_calibration.json`` are read without a JSON Schema; each reader checks its keys
with these helpers, so that a missing file, invalid JSON, a missing key, a non-number or
an array of the wrong shape gives the same one-line :class:`~metamoran.errors.InputError`
everywhere. ``capture.json``'s extrinsic rotation and ``extrinsics.json``'s ``R`` are
both checked by :func:`check_rotation`.

References
----------
RFC 8259, Sec. 8.1: JSON exchanged between systems is UTF-8.
CAPTURE_FORMAT.md, "capture.json" (``extrinsics.R``: a rotation matrix).
"""

from __future__ import annotations

import json
import math
from os import PathLike
from pathlib import Path

import numpy as np

from ..errors import InputError

__all__ = [
    "ROTATION_TOLERANCE",
    "read_json",
    "read_json_object",
    "is_finite_number",
    "json_type_name",
    "short_json",
    "describe_json_value",
    "float_array",
    "check_rotation",
]

ROTATION_TOLERANCE = 1e-6
"""Largest |R R^T - I| entry and |det R - 1| accepted for a rotation matrix (dimensionless;
a matrix stored as JSON doubles round-trips to ~1e-16, so 1e-6 only admits hand-edited
files rounded to six decimals)."""


def read_json(path: str | PathLike, what: str) -> object:
    """The parsed JSON document at ``path`` (UTF-8).

    Raises
    ------
    InputError
        ``<path>: <what> (expected a file, found missing)`` (or ``found a directory``);
        ``<path>: JSON (expected valid JSON, found <parser message>)``.
    """
    path = Path(path)
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputError(path, what, expected="a file", found="missing") from None
    except IsADirectoryError:
        raise InputError(path, what, expected="a file", found="a directory") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise InputError(path, "JSON", expected="valid JSON", found=str(exc)) from None


def read_json_object(path: str | PathLike, what: str) -> dict:
    """As :func:`read_json`, and the document must be a JSON object."""
    doc = read_json(path, what)
    if not isinstance(doc, dict):
        raise InputError(path, "document", expected="object", found=type(doc).__name__)
    return doc


def is_finite_number(value: object) -> bool:
    """True for a finite JSON number (``int`` or ``float``, not ``bool``)."""
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)


_JSON_TYPE_NAMES = {bool: "boolean", int: "integer", float: "number", str: "string",
                   list: "array", dict: "object", type(None): "null"}

SHORT_JSON_CHARS = 60
"""Longest JSON text :func:`short_json` shows before cutting it with ``...`` (characters;
keeps an error message on one readable line)."""


def json_type_name(value: object) -> str:
    """The JSON type of a parsed value: ``string``, ``integer``, ``number``, ``array``...."""
    return _JSON_TYPE_NAMES.get(type(value), type(value).__name__)


def short_json(value: object) -> str:
    """``value`` as it reads in the file (strings quoted), cut to :data:`SHORT_JSON_CHARS`."""
    try:
        text = repr(value) if isinstance(value, str) else json.dumps(value)
    except (TypeError, ValueError):
        text = repr(value)
    return text if len(text) <= SHORT_JSON_CHARS else text[:SHORT_JSON_CHARS - 3] + "..."


def describe_json_value(value: object) -> str:
    """Type and value of a parsed JSON value for a ``found`` text: ``string '1224'``."""
    return f"{json_type_name(value)} {short_json(value)}"


def float_array(doc: dict, path: Path | None, key: str, shape: tuple | None) -> np.ndarray:
    """``doc[key]`` as a finite float64 array, of ``shape`` unless that is None.

    Raises
    ------
    InputError
        The key is missing, holds non-numbers or a ragged list, or has another shape or a
        non-finite entry.
    """
    if key not in doc:
        raise InputError(path, key, expected="present", found="missing")
    try:
        value = np.array(doc[key], dtype=float)
    except (TypeError, ValueError):
        raise InputError(path, key, expected="numbers", found=doc[key]) from None
    if (shape is not None and value.shape != shape) or not np.all(np.isfinite(value)):
        raise InputError(path, key, expected=f"finite array of shape {shape}", found=doc[key])
    return value


def check_rotation(path: Path | None, key: str, rotation: np.ndarray) -> np.ndarray:
    """Raise unless ``rotation`` is a proper rotation within :data:`ROTATION_TOLERANCE`.

    Returns
    -------
    ndarray
        ``rotation``, unchanged.

    Raises
    ------
    InputError
        A non-finite entry, ``max|R R^T - I|`` or ``|det R - 1|`` above the tolerance
        (a reflection has det -1).
    """
    expected = "a rotation (orthonormal, det +1)"
    if not np.all(np.isfinite(rotation)):
        raise InputError(path, key, expected=expected, found="non-finite entries")
    off_orthonormal = float(np.abs(rotation @ rotation.T - np.eye(3)).max())
    det = float(np.linalg.det(rotation))
    if off_orthonormal > ROTATION_TOLERANCE or abs(det - 1.0) > ROTATION_TOLERANCE:
        raise InputError(path, key, expected=expected,
                         found=f"max|R R^T - I| = {off_orthonormal:.3g}, det = {det:.6g}")
    return rotation
