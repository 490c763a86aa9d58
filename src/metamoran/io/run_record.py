"""``run.json``: what one ``metamoran run`` output was computed from, so a re-run can
skip it (``metamoran run --resume``).

A run's output folder holds ``result.json`` (CAPTURE_FORMAT.md, "Result file"), its
figures and, written last, ``run.json``::

    {"format": "metamoran.run_record", "version": 2,
     "key": "<24 hex digits>", "capture": "/abs/path/of/the/capture",
     "code_version": "<16 hex digits>", "libraries": {"numpy": "2.1.3", ...},
     "options": {...}, "n_files": 14,
     "outputs": {"result.json": "<16 hex digits>", "heatmap.png": "...", ...},
     "written_utc": "2026-12-21T13:05:09Z"}

``key`` hashes everything else that decides the result: every file of the capture
folder by relative path, size and modification time (not its bytes: a recording is
gigabytes), the run's options (a file or folder an option names by the same
fingerprint), the package's code (:func:`package_version`) and the numerical libraries'
versions. Equal keys mean the output would be recomputed from the same inputs.
``outputs`` holds the SHA-256 of each file the run wrote (small: the result and its
figures), so that a record is only trusted beside the very files it was written with
(:func:`recorded_key`): a result cut short, edited or replaced by another run, or a
figure deleted, makes the folder out of date.

References
----------
The same rule as ``make`` and ``rsync``'s quick check (size and modification time).
"""

from __future__ import annotations

import hashlib
import json
import os
import time
from collections.abc import Iterable, Mapping
from pathlib import Path

__all__ = ["RUN_RECORD_NAME", "files_digest", "outputs_digests", "package_version",
           "run_record", "recorded_key", "write_run_record"]

RUN_RECORD_NAME = "run.json"
"""The record's file name in a run's output folder."""

_FORMAT = "metamoran.run_record"
_VERSION = 2
"""2: ``outputs`` (version 1 records are out of date)."""
_LIBRARIES = ("numpy", "scipy", "scikit-learn", "pycocotools", "matplotlib", "Pillow")
"""Distributions whose version is part of the key: the numerics (numpy, scipy,
scikit-learn), the masks and the figures."""


def package_version(root: str | os.PathLike | None = None) -> str:
    """SHA-256 (16 hex digits) over every file of the ``metamoran`` package.

    Parameters
    ----------
    root : path-like, optional
        The package folder (default: this installed ``metamoran``).

    Notes
    -----
    Equivalent in purpose to :func:`metamoran.eval.runner.code_version` of the run
    command, but over all the package's files rather than the import closure of one
    module: any edit invalidates a record, even one the run does not import, and it
    takes about 20 ms instead of the closure's 0.4-0.8 s of parsing (159 modules), which
    every run would pay.
    """
    base = Path(__file__).resolve().parents[1] if root is None else Path(root)
    return files_digest(sorted(p for p in base.rglob("*")
                               if p.is_file() and "__pycache__" not in p.parts), root=base)


def files_digest(paths: Iterable[Path], *, root: Path) -> str:
    """SHA-256 (16 hex digits) over the path relative to ``root`` and the bytes of each
    of ``paths``, in the order given (a version of code and data files)."""
    digest = hashlib.sha256()
    for path in paths:
        digest.update(path.relative_to(root).as_posix().encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def outputs_digests(folder: str | os.PathLike, names: Iterable[str]) -> dict[str, str]:
    """SHA-256 (16 hex digits) of the bytes of each file ``names`` of ``folder`` that
    exists, by name (the ``outputs`` of a record)."""
    base = Path(folder)
    return {name: hashlib.sha256((base / name).read_bytes()).hexdigest()[:16]
            for name in sorted(names) if (base / name).is_file()}


def run_record(capture_dir: str | os.PathLike, *, options: Mapping[str, object],
               code_version: str, out_dir: str | os.PathLike,
               owned_names: Iterable[str] = (),
               skipped_dirs: Iterable[str | os.PathLike] = ()) -> dict:
    """The record of running on ``capture_dir`` with ``options`` into ``out_dir``.

    Parameters
    ----------
    capture_dir : path-like
        The capture folder; every file under it is fingerprinted.
    options : mapping
        JSON-serialisable run options; a :class:`~pathlib.Path` value (a bounds table,
        a model folder) is replaced by its path and the fingerprint of what it holds.
    code_version : str
        Version of the code that computes the output (:func:`package_version`).
    out_dir : path-like
        The output folder. When it lies in the capture folder (``--out`` the capture
        itself), the files the run writes there (``owned_names`` and ``run.json``) are
        not part of the capture.
    owned_names : iterable of str
        File names the run writes into ``out_dir``.
    skipped_dirs : iterable of path-like
        Folders whose files are not part of the capture even when they lie in it: a
        batch's output folders (``metamoran run a/x b/y --out a/x/results`` puts
        ``y``'s results inside ``x``). One that is the capture folder or holds it is
        ignored (``--out`` the captures' parent writes each result into its capture:
        then only ``owned_names`` are left out).

    Returns
    -------
    dict
        The record (module docstring) without ``outputs`` and ``written_utc``;
        ``record["key"]`` is the comparison key.
    """
    capture = Path(capture_dir).resolve()
    out = Path(out_dir).resolve()
    skipped = {out / name for name in (*owned_names, RUN_RECORD_NAME)}
    folders = tuple(d for d in (Path(f).resolve() for f in skipped_dirs)
                    if not capture.is_relative_to(d))  # never the capture itself
    files = _fingerprint(capture, skip=skipped, skip_dirs=folders)
    resolved = {name: _option_value(value) for name, value in sorted(options.items())}
    libraries = _library_versions()
    payload = json.dumps([files, resolved, code_version, libraries], sort_keys=True,
                         separators=(",", ":"))
    return {"format": _FORMAT, "version": _VERSION,
            "key": hashlib.sha256(payload.encode()).hexdigest()[:24],
            "capture": str(capture), "code_version": code_version,
            "libraries": libraries, "options": resolved, "n_files": len(files)}


def recorded_key(out_dir: str | os.PathLike) -> str | None:
    """The key of ``out_dir/run.json``, or None when the folder has no complete run: no
    record, an unreadable one, one without ``result.json`` among its ``outputs``, or an
    output that is missing or no longer the bytes the record was written with."""
    out = Path(out_dir)
    try:
        record = json.loads((out / RUN_RECORD_NAME).read_text())
    except (OSError, UnicodeDecodeError, ValueError):
        return None
    if (not isinstance(record, dict) or record.get("format") != _FORMAT
            or record.get("version") != _VERSION):
        return None
    outputs, key = record.get("outputs"), record.get("key")
    if not isinstance(outputs, dict) or "result.json" not in outputs:
        return None
    try:
        if outputs_digests(out, outputs) != outputs:
            return None
    except OSError:
        return None
    return key if isinstance(key, str) else None


def write_run_record(path: str | os.PathLike, record: Mapping[str, object]) -> None:
    """Write ``record`` to ``path`` with the time it was written (UTC)."""
    stamped = {**record, "written_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}
    Path(path).write_text(json.dumps(stamped, indent=1) + "\n")


def _fingerprint(root: Path, *, skip: set[Path] = frozenset(),
                 skip_dirs: tuple[Path, ...] = ()) -> list[list]:
    """``[relative path, size in bytes, mtime in ns]`` of every file under ``root``
    (``root`` itself when it is a file), sorted; ``skip`` and the files under
    ``skip_dirs`` left out."""
    if root.is_file():
        stat = root.stat()
        return [[root.name, stat.st_size, stat.st_mtime_ns]]
    rows = []
    for path in root.rglob("*"):
        if (path in skip or not path.is_file()
                or any(path.is_relative_to(folder) for folder in skip_dirs)):
            continue
        stat = path.stat()
        rows.append([path.relative_to(root).as_posix(), stat.st_size, stat.st_mtime_ns])
    return sorted(rows)


def _option_value(value: object) -> object:
    """A JSON value for one option; a path with the fingerprint of what it holds."""
    if isinstance(value, Path):
        resolved = value.resolve()
        return {"path": str(resolved),
                "files": _fingerprint(resolved) if resolved.exists() else None}
    if isinstance(value, tuple):
        return list(value)
    return value


def _library_versions() -> dict[str, str | None]:
    """Installed versions of :data:`_LIBRARIES` (None when one is absent)."""
    from importlib.metadata import PackageNotFoundError, version

    found: dict[str, str | None] = {}
    for name in _LIBRARIES:
        try:
            found[name] = version(name)
        except PackageNotFoundError:
            found[name] = None
    return found
