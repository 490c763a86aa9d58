"""Write outputs to a temporary path beside the target, then rename them into place.

A reader never sees a half-written file or bundle: every writer in :mod:`metamoran.io`
creates its output under a fresh temporary name in the destination's own folder (so the
final rename stays on one file system, where POSIX ``rename`` is atomic) and renames it
onto the final name only once it is complete. On an exception the temporary output is
removed and whatever already existed under the final name is left untouched.

References
----------
POSIX ``rename(2)``: replaces the target atomically when both are on one file system.
ARCHITECTURE.md, "Conventions": outputs are written to a temporary path and renamed.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from os import PathLike
from pathlib import Path
from typing import IO

import numpy as np

from ..errors import InputError

__all__ = [
    "atomic_open",
    "atomic_write_bytes",
    "atomic_write_text",
    "atomic_write_json",
    "atomic_save_npy",
    "atomic_directory",
    "atomic_files_into",
    "check_output_directory",
]


def _umask() -> int:
    """The process umask (read by setting and restoring it; there is no getter)."""
    mask = os.umask(0)
    os.umask(mask)
    return mask


@contextmanager
def atomic_open(path: str | PathLike, mode: str = "wb") -> Iterator[IO]:
    """Open a temporary file beside ``path``; rename it onto ``path`` when the block ends.

    Parameters
    ----------
    path : path-like
        Final file name. Its parent folder is created if needed.
    mode : {"wb", "w"}
        Binary or text (UTF-8) writing.

    Yields
    ------
    file object
        The open temporary file. Data is flushed and ``fsync``-ed before the rename.

    Notes
    -----
    The file gets the permissions a plain ``open`` would give (0o666 minus the umask),
    not the 0o600 of :func:`tempfile.mkstemp`. On an exception inside the block the
    temporary file is deleted and ``path`` keeps its previous content (or stays absent).
    """
    if mode not in ("wb", "w"):
        raise ValueError(f"mode must be 'wb' or 'w', got {mode!r}")
    final = Path(path)
    final.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp_name = tempfile.mkstemp(dir=final.parent, prefix=f".{final.name}.", suffix=".tmp")
    try:
        os.fchmod(fd, 0o666 & ~_umask())
        kwargs = {"encoding": "utf-8", "newline": ""} if mode == "w" else {}
        with os.fdopen(fd, mode, **kwargs) as handle:
            yield handle
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp_name, final)
    except BaseException:
        if os.path.exists(tmp_name):
            os.unlink(tmp_name)
        raise


def atomic_write_bytes(path: str | PathLike, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically; return the final path."""
    with atomic_open(path, "wb") as handle:
        handle.write(data)
    return Path(path)


def atomic_write_text(path: str | PathLike, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically; return the final path."""
    with atomic_open(path, "w") as handle:
        handle.write(text)
    return Path(path)


def atomic_write_json(path: str | PathLike, obj: object) -> Path:
    """Write ``obj`` as JSON (indent 2, trailing newline) to ``path`` atomically.

    NaN and infinity are rejected (``allow_nan=False``): they are not JSON.
    """
    text = json.dumps(obj, indent=2, allow_nan=False) + "\n"
    return atomic_write_text(path, text)


def atomic_save_npy(path: str | PathLike, array: np.ndarray) -> Path:
    """Save ``array`` in ``.npy`` format to exactly ``path`` (no suffix added), atomically.

    Object arrays are refused (``allow_pickle=False``) so that every file the project
    writes can be read back without unpickling.
    """
    with atomic_open(path, "wb") as handle:
        np.save(handle, np.asarray(array), allow_pickle=False)
    return Path(path)


@contextmanager
def atomic_directory(final_dir: str | PathLike) -> Iterator[Path]:
    """Build a directory under a temporary name, then rename it onto ``final_dir``.

    Parameters
    ----------
    final_dir : path-like
        The directory to produce. If it already exists it is replaced, but only after
        the new one is complete.

    Yields
    ------
    Path
        A fresh empty directory beside ``final_dir`` to write the contents into.

    Raises
    ------
    InputError
        As :func:`check_output_directory` (``final_dir`` or an ancestor is a file, or
        the location is not writable).

    Notes
    -----
    On success an existing ``final_dir`` is first renamed to a hidden backup name, the
    new directory is renamed into place, and the backup is deleted; if the second rename
    fails the backup is renamed back. (POSIX cannot atomically swap two non-empty
    directories, so there is a window of two renames in which ``final_dir`` is absent;
    it never holds a partial result.) On an exception inside the block the temporary
    directory is removed and ``final_dir`` is left as it was.
    """
    final, tmp = _folder_beside(final_dir)
    try:
        yield tmp
        _swap_into_place(tmp, final)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise


def _folder_beside(final_dir: str | PathLike) -> tuple[Path, Path]:
    """``final_dir`` checked and made absolute, and a fresh hidden temporary folder
    beside it (same file system) with a plain ``mkdir``'s permissions."""
    final = check_output_directory(final_dir)
    try:
        final.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(dir=final.parent, prefix=f".{final.name}.",
                                    suffix=".tmp"))
    except OSError as exc:  # the message names the output, not the temporary name
        raise InputError(final, "output directory", expected="a folder that can be created",
                         found=exc.strerror or str(exc)) from None
    os.chmod(tmp, 0o777 & ~_umask())
    return final, tmp


def _swap_into_place(new_dir: Path, final: Path) -> None:
    """Rename ``new_dir`` onto ``final``, replacing an existing directory safely."""
    if not final.exists():
        os.rename(new_dir, final)
        return
    backup = Path(tempfile.mkdtemp(dir=final.parent, prefix=f".{final.name}.", suffix=".old"))
    os.rmdir(backup)  # only the unique name is wanted
    os.rename(final, backup)
    try:
        os.rename(new_dir, final)
    except BaseException:
        os.rename(backup, final)
        raise
    shutil.rmtree(backup, ignore_errors=True)


def check_output_directory(path: str | PathLike) -> Path:
    """Check that ``path`` can be an output folder, before any work is done.

    Parameters
    ----------
    path : path-like
        The folder to write into (created with its parents when absent).

    Returns
    -------
    Path
        ``path`` made absolute (``.`` becomes the current folder's own name).

    Raises
    ------
    InputError
        If ``path`` or one of its ancestors exists and is not a folder, or the nearest
        existing ancestor cannot be written.
    """
    final = Path(os.path.abspath(path))
    if final.exists() and not final.is_dir():
        raise InputError(final, "output directory", expected="a directory or absent",
                         found="a file")
    ancestor = final
    while not ancestor.exists():
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise InputError(final, "output directory", expected="a path through folders",
                         found=f"{ancestor} is a file")
    if not os.access(ancestor, os.W_OK | os.X_OK):
        raise InputError(final, "output directory", expected="a writable location",
                         found=f"{ancestor} is not writable")
    return final


@contextmanager
def atomic_files_into(final_dir: str | PathLike, *, owned_names: tuple[str, ...] = (),
                      last_names: tuple[str, ...] = ()) -> Iterator[Path]:
    """Write files under a temporary folder, then rename each into ``final_dir``.

    Unlike :func:`atomic_directory`, the folder itself is not replaced: files in it that
    this block does not write stay (a capture, another run's outputs, the user's own
    files).

    Parameters
    ----------
    final_dir : path-like
        The folder to write into; created (with its parents) when absent.
    owned_names : tuple of str, optional
        File names this writer owns in ``final_dir``: those left over from an earlier
        run and not written this time are removed, so the folder never mixes two runs'
        outputs (e.g. the figures of a run made without ``--no-figures``).
    last_names : tuple of str, optional
        Written after all the others, in this order (a result file whose presence says
        the rest is complete).

    Yields
    ------
    Path
        A fresh empty folder beside ``final_dir`` (on its file system) to write into.

    Raises
    ------
    InputError
        As :func:`check_output_directory`.

    Notes
    -----
    Each file's rename is atomic (POSIX ``rename(2)`` on one file system); the set of
    files is not, but ``last_names`` go last. On an exception inside the block the
    temporary folder is removed and ``final_dir`` is left as it was.
    """
    final, tmp = _folder_beside(final_dir)
    try:
        yield tmp
        _move_files_into(tmp, final, owned_names=owned_names, last_names=last_names)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def _move_files_into(source: Path, final: Path, *, owned_names: tuple[str, ...],
                     last_names: tuple[str, ...]) -> None:
    """Rename every file under ``source`` to the same relative path under ``final``."""
    def order(path: Path) -> tuple[int, str]:  # last_names last, in their order
        rank = last_names.index(path.name) + 1 if path.name in last_names else 0
        return rank, str(path)

    files = sorted((p for p in source.rglob("*") if p.is_file()), key=order)
    written = {p.relative_to(source).as_posix() for p in files}
    final.mkdir(exist_ok=True)
    for name in owned_names:
        stale = final / name
        if name not in written and stale.is_file():
            stale.unlink()
    for path in files:
        target = final / path.relative_to(source)
        target.parent.mkdir(parents=True, exist_ok=True)
        os.replace(path, target)
