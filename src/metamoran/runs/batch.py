""":func:`run_captures`: many captures, one output subfolder each, serially or on Dask."""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

from .capture import CaptureRun, run_capture
from .loading import load_for_run
from .record import code_version, is_up_to_date
from .settings import RunSettings
from .vision import VisionModels, with_vision

__all__ = ["BatchOutcome", "CaptureOutcome", "run_captures"]


@dataclass(frozen=True)
class CaptureOutcome:
    """One capture of a batch: its :class:`CaptureRun`, or the one-line error that
    stopped it (bad input as the CLI words it, anything else with its type)."""

    capture: Path
    run: CaptureRun | None = None
    error: str | None = None

    @property
    def ok(self) -> bool:
        """Whether the capture ran (or was up to date)."""
        return self.error is None


@dataclass(frozen=True)
class BatchOutcome:
    """What became of each capture of a batch (:func:`run_captures`): its outcomes in
    the order the captures were given."""

    outcomes: tuple[CaptureOutcome, ...] = ()

    @property
    def run(self) -> tuple[Path, ...]:
        """The captures run."""
        return tuple(o.capture for o in self.outcomes if o.ok and not o.run.up_to_date)

    @property
    def up_to_date(self) -> tuple[Path, ...]:
        """The captures left as they were (``resume``)."""
        return tuple(o.capture for o in self.outcomes if o.ok and o.run.up_to_date)

    @property
    def failed(self) -> tuple[Path, ...]:
        """The captures that failed."""
        return tuple(o.capture for o in self.outcomes if not o.ok)

    def summary(self) -> str:
        """One line: the counts, and the captures that failed (those to look at among a
        long batch's lines)."""
        total = len(self.outcomes)
        parts = [f"{len(self.run)} run"]
        if self.up_to_date:
            parts.append(f"{len(self.up_to_date)} up to date (--resume)")
        parts.append(f"{len(self.failed)} failed")
        line = f"{total} captures: {', '.join(parts)}"
        if self.failed:
            line += f" ({', '.join(map(str, self.failed))})"
        return line


def run_captures(captures: Sequence[Path], out_dir: Path, settings: RunSettings, *,
                 workers: int | None = None, scheduler: str | None = None,
                 report: Callable[[CaptureOutcome], None] = lambda outcome: None,
                 vision_progress: Callable[[Sequence], Sequence] = lambda items: items,
                 ) -> BatchOutcome:
    """Run every capture into ``out_dir/<its folder name>/``; what became of each.

    Parameters
    ----------
    captures : sequence of Path
        Capture folders with distinct folder names.
    out_dir : Path
        Receives one subfolder per capture, named as its folder.
    settings : RunSettings
        The options of every run; with ``settings.resume`` the captures whose output
        is up to date are checked here, before any worker starts.
    workers : int, optional
        More than 1 (default: the CPU count) runs the captures on a local Dask cluster
        of single-threaded processes; 1 runs them one after another here.
    scheduler : str, optional
        Address of a running Dask scheduler (``tcp://host:port``) whose workers run the
        captures instead (``workers`` is then not used). They must see the capture and
        output folders at the same paths (a shared file system) and have Metamoran
        installed at the same code version: each run records the driver's
        (``run.json``).
    report : callable
        Called with each :class:`CaptureOutcome` as it is known (up to date, failed in
        the vision step, finished), so that a long batch can be followed.
    vision_progress : callable
        Wraps the captures the vision models run on (e.g. a progress bar).

    Returns
    -------
    BatchOutcome

    Raises
    ------
    InputError
        Two captures with one folder name, before any work.

    Notes
    -----
    The vision models (``segmenter_dir``, ``depth_dir``) first run here, on the
    captures that lack their output, each model loaded once for the batch; a failure
    does not stop the others.
    """
    from ..errors import InputError

    names = [Path(os.path.abspath(c)).name for c in captures]
    clashes = sorted({n for n in names if names.count(n) > 1})
    if clashes:
        named = list(zip(names, captures, strict=True))
        found = "; ".join(f"{name}: {', '.join(str(c) for n, c in named if n == name)}"
                          for name in clashes)
        raise InputError(None, "captures", expected="distinct folder names (each names its "
                         "output subfolder)", found=found)
    jobs = [(capture, out_dir / name) for capture, name in zip(captures, names, strict=True)]
    code = code_version()
    out_dirs = tuple(o for _, o in jobs)
    outcomes: dict[Path, CaptureOutcome] = {}

    def known(outcome: CaptureOutcome) -> None:
        outcomes[outcome.capture] = outcome
        report(outcome)

    if settings.resume:  # here, so that finished captures take no worker
        for capture, job_out in jobs:
            if is_up_to_date(capture, job_out, settings, code, out_dirs):
                known(CaptureOutcome(capture, CaptureRun(job_out, up_to_date=True)))
        jobs = [job for job in jobs if job[0] not in outcomes]
        settings = dataclasses.replace(settings, resume=False)  # checked: not twice
    if settings.segmenter_dir is not None or settings.depth_dir is not None:
        models = VisionModels(settings)
        for capture, _ in vision_progress(list(jobs)):
            if (failed := _vision_step(capture, settings, models)) is not None:
                known(failed)
        jobs = [job for job in jobs if job[0] not in outcomes]
    n_workers = workers or os.cpu_count() or 1
    if scheduler is None and (n_workers == 1 or len(jobs) <= 1) or not jobs:
        for capture, job_out in jobs:
            known(_run_one(capture, job_out, settings, code, out_dirs))
    else:
        from ..parallel import dask_client, finished_in_turn, task_failure

        n_workers = min(n_workers, len(jobs))
        with dask_client(workers=n_workers, scheduler=scheduler) as client:
            calls = ((c, (c, o, settings, code, out_dirs)) for c, o in jobs)
            for capture, outcome, error in finished_in_turn(
                    client, _run_one, calls, in_flight=None if scheduler else n_workers):
                if error is not None:  # its worker died (KilledWorker)
                    outcome = CaptureOutcome(capture, error=task_failure(error))
                known(outcome)
    return BatchOutcome(tuple(outcomes[c] for c in captures if c in outcomes))


def _run_one(capture: Path, out_dir: Path, settings: RunSettings, code: str,
             batch_out_dirs: Sequence[Path]) -> CaptureOutcome:
    """:func:`run_capture` in a batch (no progress), its error caught."""
    try:
        run = run_capture(capture, out_dir, settings, progress=_silent, code=code,
                          batch_out_dirs=batch_out_dirs)
    except Exception as exc:  # noqa: BLE001 - reported per capture, the batch goes on
        return CaptureOutcome(capture, error=_one_line(exc, capture))
    return CaptureOutcome(capture, run)


def _vision_step(capture: Path, settings: RunSettings, models: VisionModels
                 ) -> CaptureOutcome | None:
    """The batch's vision step on one capture (:func:`with_vision`); None when it
    went through, else the failed outcome."""
    try:
        with_vision(capture, load_for_run(capture, settings, _silent), settings, models,
                    _silent)
    except Exception as exc:  # noqa: BLE001 - reported per capture, the batch goes on
        return CaptureOutcome(capture, error=_one_line(exc, capture))
    return None


def _one_line(exc: Exception, capture: Path) -> str:
    """The error of one capture: bad input as the CLI words it, a file system error with
    its file, anything else with its type."""
    from ..errors import InputError

    if isinstance(exc, InputError):
        return str(exc)
    if isinstance(exc, OSError):
        return f"{exc.filename or capture}: {exc.strerror or exc}"
    return f"{type(exc).__name__}: {exc}"


def _silent(message: str) -> None:
    """Progress that a batch does not print."""
