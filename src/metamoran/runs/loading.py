"""The capture as a run reads it: ``--frame`` applied, a broken ground truth left out."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from pathlib import Path

from .settings import RunSettings

__all__ = ["load_for_run"]


def load_for_run(capture: Path, settings: RunSettings, progress: Callable[[str], None]):
    """The :class:`~metamoran.types.Capture` of the folder ``capture``, with
    ``settings.frame_index`` as its processed frame when given.

    Its ground truth (shown in the figures) is left out, with a ``progress`` message,
    when it cannot be read: ``truth.json`` is for evaluation only (CAPTURE_FORMAT.md), so
    a broken one must not stop a run.

    Raises
    ------
    InputError
        Any other bad part of the capture; a ``frame_index`` the capture does not hold.
    """
    from ..errors import InputError
    from ..io.capture import load_capture

    try:
        loaded = load_capture(capture)
    except InputError as exc:
        loaded = load_capture(capture, truth=False)  # re-raises what is not the truth's
        progress(f"ground truth ignored: {exc}")
    if settings.frame_index is None:
        return loaded
    if settings.frame_index >= loaded.frames.n_frames:
        raise InputError(loaded.root, "--frame", expected=f"0..{loaded.frames.n_frames - 1} "
                         "(the recorded frames)", found=settings.frame_index)
    return dataclasses.replace(loaded, frame_index=settings.frame_index)
