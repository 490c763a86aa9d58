"""The ``run.json`` of a run (:mod:`metamoran.io.run_record`) and whether an output
folder already holds it (``resume``)."""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path

from .settings import RunSettings

__all__ = ["OWNED_NAMES", "code_version", "is_up_to_date", "run_record_of"]

OWNED_NAMES = ("result.json", "run.json")
"""The files besides the figures that a run writes into its output folder."""


def code_version() -> str:
    """The code version of a run: :func:`~metamoran.io.run_record.package_version`, a
    hash of every file of the package."""
    from ..io.run_record import package_version

    return package_version()


def run_record_of(capture: Path, out_dir: Path, settings: RunSettings, code: str,
                  batch_out_dirs: Sequence[Path] = ()) -> dict:
    """``run.json`` for running ``settings`` on ``capture`` into ``out_dir``, without its
    ``outputs`` (:func:`metamoran.io.run_record.run_record`; ``batch_out_dirs``: the
    output folders of the batch, none part of a capture). A ``frame_index`` equal to the
    manifest's ``radar.frame`` is recorded as the default: it is the same run."""
    from ..fusion.figures import FIGURE_NAMES
    from ..io.run_record import run_record

    options = settings.recorded_options()
    if options["frame_index"] is not None and options["frame_index"] == _manifest_frame(
            capture):
        options["frame_index"] = None
    return run_record(capture, options=options, code_version=code, out_dir=out_dir,
                      owned_names=(*OWNED_NAMES, *FIGURE_NAMES),
                      skipped_dirs=batch_out_dirs)


def is_up_to_date(capture: Path, out_dir: Path, settings: RunSettings, code: str,
                  batch_out_dirs: Sequence[Path] = ()) -> bool:
    """Whether ``out_dir`` holds a complete run whose ``run.json`` key equals this run's
    (same capture files, options and code) beside the very files it wrote
    (:func:`~metamoran.io.run_record.recorded_key`); False also when the capture cannot
    be read (the run then reports why)."""
    from ..io.run_record import recorded_key

    key = recorded_key(out_dir)
    if key is None:
        return False
    try:
        return key == run_record_of(capture, out_dir, settings, code, batch_out_dirs)["key"]
    except OSError:
        return False


def _manifest_frame(capture: Path) -> int | None:
    """``radar.frame`` of the capture's ``capture.json`` (its default when absent), or
    None when the manifest cannot be read (the run then says why)."""
    from ..io.capture import DEFAULT_FRAME_INDEX, MANIFEST_NAME

    try:
        radar = json.loads((capture / MANIFEST_NAME).read_text())["radar"]
        return int(radar.get("frame", DEFAULT_FRAME_INDEX))
    except (OSError, ValueError, TypeError, KeyError, AttributeError):
        return None
