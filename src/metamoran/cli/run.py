"""``metamoran run``: the Metamoran pipeline on one capture bundle, or on several."""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import click


@click.command("run")
@click.argument("captures", nargs=-1, required=True,
                type=click.Path(exists=True, file_okay=False, path_type=Path))
@click.option("--out", "out_dir", required=True, type=click.Path(path_type=Path),
              help="Output directory: result.json and the figures are written under "
                   "temporary names and renamed in; other files in it are kept. With "
                   "several captures, one subfolder per capture, named as its folder.")
@click.option("--objects", "object_ids", default=None,
              help="Comma-separated instance ids of the segmentation to range, of any "
                   "class (default: every car, person and stop sign; each is ranged as if "
                   "alone, the others being clutter to it).")
@click.option("--coherent/--non-coherent", default=False, show_default=True,
              help="Matched-filter combination across contour points.")
@click.option("--no-clutter", is_flag=True, help="Skip clutter cancellation (Sec. 5.2).")
@click.option("--no-weak-bounds", is_flag=True,
              help="Skip the in-span received-strength bounds (Sec. 5.3).")
@click.option("--weak-bounds", "weak_bounds_path", default=None,
              type=click.Path(exists=True, dir_okay=False, path_type=Path),
              help="Bounds table (default: the shipped weak_reflection_bounds.json).")
@click.option("--segmenter", "segmenter_dir", default=None,
              type=click.Path(exists=True, file_okay=False, path_type=Path),
              help="Local segmentation model, used when the capture has no segmentation "
                   "(its output is stored in the capture; a batch loads it once).")
@click.option("--depth-model", "depth_dir", default=None,
              type=click.Path(exists=True, file_okay=False, path_type=Path),
              help="Local monocular depth model, used when the capture has no mono_depth "
                   "(its output is stored in the capture; a batch loads it once).")
@click.option("--radar-only", is_flag=True,
              help="Radar-only mode (paper Sec. 7.2) even when the camera is usable; it is "
                   "entered by itself when the image, segmentation or depth is missing or "
                   "the frame is dark, washed out or has no object of interest.")
@click.option("--moving-frames", default=1, show_default=True, type=click.IntRange(min=1),
              help="Consecutive frames, from the processed one on, that the moving-object "
                   "detector integrates (more than 1 also finds slow movers, such as "
                   "walkers, too weak for one frame; the capture must hold them).")
@click.option("--frame", "frame_index", default=None, type=click.IntRange(min=0),
              help="0-based frame to process [default: capture.json radar.frame].")
@click.option("--no-figures", is_flag=True, help="Write result.json only.")
@click.option("--resume", is_flag=True,
              help="Skip a capture whose output folder already holds the result of a run "
                   "on the same capture files (size and modification time), options and "
                   "code, with its files as that run wrote them (its run.json says so): an "
                   "interrupted or repeated batch goes on where it stopped.")
@click.option("--workers", default=None, type=click.IntRange(min=1),
              help="With several captures: worker processes of a local Dask cluster "
                   "[default: CPU count; 1 runs them one after another here].")
def command(captures: tuple[Path, ...], out_dir: Path, object_ids: str | None,
            coherent: bool, no_clutter: bool, no_weak_bounds: bool,
            weak_bounds_path: Path | None, segmenter_dir: Path | None,
            depth_dir: Path | None, radar_only: bool, moving_frames: int,
            frame_index: int | None, no_figures: bool, resume: bool,
            workers: int | None) -> None:
    """Range and image the objects of interest of each CAPTURE; write OUT/result.json.

    Progress goes to stderr; the result follows CAPTURE_FORMAT.md ("Result file").
    Several captures each get OUT/<capture folder name>/; a capture that fails is
    reported in one line and the others still run; a last line counts the captures
    run, up to date and failed, and names those that failed (exit status 2 if any).
    OUT/run.json records what the result was computed from (``--resume``).
    """
    from ..errors import InputError
    from ..io.atomic import check_output_directory

    ids = None
    if object_ids:
        try:
            ids = tuple(int(v) for v in object_ids.split(",") if v.strip())
        except ValueError:
            raise InputError(None, "--objects", expected="comma-separated integers",
                             found=object_ids) from None
    settings = RunSettings(
        object_ids=ids, coherent=coherent, cancel_clutter=not no_clutter,
        use_weak_bounds=not no_weak_bounds, weak_bounds_path=weak_bounds_path,
        segmenter_dir=segmenter_dir, depth_dir=depth_dir, radar_only=radar_only,
        moving_frames=moving_frames, frame_index=frame_index, figures=not no_figures,
        resume=resume)
    check_output_directory(out_dir)  # before the work, not after it
    captures = _once_each(captures)
    if len(captures) == 1:
        for line in run_capture(captures[0], out_dir, settings, progress=_progress):
            click.echo(line)
        return
    outcome = run_captures(captures, out_dir, settings, workers=workers)
    click.echo(f"metamoran run: {outcome.summary()}", err=True)
    if outcome.failed:
        raise click.exceptions.Exit(2)


def _once_each(captures: Sequence[Path]) -> tuple[Path, ...]:
    """The captures in the order given, one folder given twice (``x`` and ``./x/``, or
    through a link) kept once, as first spelt."""
    first = {}
    for capture in captures:
        first.setdefault(os.path.realpath(capture), capture)
    return tuple(first.values())


def _progress(message: str) -> None:
    click.echo(f"metamoran run: {message}", err=True)


@dataclass(frozen=True)
class RunSettings:
    """The options of ``metamoran run``, as one picklable value for worker processes."""

    object_ids: tuple[int, ...] | None = None
    coherent: bool = False
    cancel_clutter: bool = True
    use_weak_bounds: bool = True
    weak_bounds_path: Path | None = None
    segmenter_dir: Path | None = None
    depth_dir: Path | None = None
    radar_only: bool = False
    moving_frames: int = 1
    frame_index: int | None = None
    figures: bool = True
    resume: bool = False

    def recorded_options(self) -> dict:
        """The options that decide the output (all but ``resume``), for ``run.json``."""
        options = dataclasses.asdict(self)
        del options["resume"]
        return options


@dataclass(frozen=True)
class BatchOutcome:
    """What became of each capture of a batch (:func:`run_captures`)."""

    run: tuple[Path, ...] = ()
    up_to_date: tuple[Path, ...] = ()
    failed: tuple[Path, ...] = ()

    def summary(self) -> str:
        """One line: the counts, and the captures that failed (those to look at among a
        long batch's lines)."""
        total = len(self.run) + len(self.up_to_date) + len(self.failed)
        parts = [f"{len(self.run)} run"]
        if self.up_to_date:
            parts.append(f"{len(self.up_to_date)} up to date (--resume)")
        parts.append(f"{len(self.failed)} failed")
        line = f"{total} captures: {', '.join(parts)}"
        if self.failed:
            line += f" ({', '.join(map(str, self.failed))})"
        return line


_OWNED_NAMES = ("result.json", "run.json")
"""The files besides the figures that a run writes into its output folder."""


def run_capture(capture: Path, out_dir: Path, settings: RunSettings, *,
                progress: Callable[[str], None], code: str | None = None,
                models: VisionModels | None = None,
                batch_out_dirs: Sequence[Path] = ()) -> list[str]:
    """Run the pipeline on one capture into ``out_dir``; the summary lines to print.

    ``code`` is the code version recorded in ``run.json`` (default: computed here,
    :func:`~metamoran.io.run_record.package_version`). With ``settings.resume`` an
    output folder that is up to date (:func:`_up_to_date_line`) is left as it is.
    ``models`` holds the vision models already loaded (a batch's; default: loaded here
    when the capture needs one). ``batch_out_dirs`` are the output folders of the
    batch the capture is run in, none of them part of a capture.

    Raises
    ------
    InputError
        Bad input (the capture, its parts, ``--objects``, the frames it lacks) before
        anything is written.
    """
    from ..eval.runner import single_threaded_blas
    from ..fusion.figures import FIGURE_NAMES, write_figures
    from ..fusion.pipeline import PipelineOptions, run_pipeline
    from ..fusion.result import write_result
    from ..fusion.weak import load_bounds
    from ..io.atomic import atomic_files_into
    from ..io.run_record import RUN_RECORD_NAME, outputs_digests, write_run_record

    code = code or _code_version()
    if settings.resume and (line := _up_to_date_line(capture, out_dir, settings, code,
                                                     batch_out_dirs)):
        return [line]
    loaded = _load(capture, settings, progress)
    loaded.require_frames(settings.moving_frames)
    if loaded.calibration is not None:
        from .calibrate_radar import warn_channels_off_the_reflector

        warn_channels_off_the_reflector(loaded.calibration, command="run",
                                        source=str(capture))
    loaded = _with_vision(capture, loaded, settings, models or VisionModels(settings),
                          progress)
    _check_object_ids(settings.object_ids, loaded)
    options = PipelineOptions(
        object_ids=settings.object_ids, coherent=settings.coherent,
        cancel_clutter=settings.cancel_clutter, use_weak_bounds=settings.use_weak_bounds,
        weak_bounds=(load_bounds(settings.weak_bounds_path)
                     if settings.weak_bounds_path else None),
        radar_only=settings.radar_only, moving_frames=settings.moving_frames,
    )
    with single_threaded_blas():  # the same bytes in every way of running (its docstring)
        result = run_pipeline(loaded, options=options, progress=progress)
    if result.mode == "radar_only":
        reach = result.diagnostics.get("radar_only_range_m")
        progress(f"radar-only mode: {result.diagnostics.get('radar_only_reason')}"
                 + (f"; static objects to {reach:.1f} m (the classifier's range), movers "
                    "at any range" if reach else ""))
    # after the models wrote theirs into the capture
    record = _record(capture, out_dir, settings, code, batch_out_dirs)
    with atomic_files_into(out_dir, owned_names=(*_OWNED_NAMES, *FIGURE_NAMES),
                           last_names=_OWNED_NAMES) as tmp:
        write_result(tmp / "result.json", result)
        if settings.figures:
            progress("figures")
            write_figures(tmp, loaded, result)
        outputs = outputs_digests(tmp, ("result.json", *FIGURE_NAMES))
        write_run_record(tmp / RUN_RECORD_NAME, {**record, "outputs": outputs})
    lines = []
    for obj in result.objects:
        depth = f"{obj.depth_m:.2f} m" if obj.depth_m is not None else "-"
        lines.append(f"{obj.id} {obj.label}: {obj.status} {depth}")
    lines.append(f"{out_dir / 'result.json'} ({result.timing_s.get('total', 0):.1f} s)")
    return lines


class VisionModels:
    """The local vision models of ``--segmenter`` and ``--depth-model``, each loaded on
    first use and kept for the captures that follow (one batch loads each once)."""

    def __init__(self, settings: RunSettings) -> None:
        self._settings = settings
        self._segmenter = None
        self._depth_estimator = None

    def segmenter(self):
        """The :class:`~metamoran.vision.base.Segmenter` of ``settings.segmenter_dir``."""
        if self._segmenter is None:
            from ..vision.registry import load_segmenter

            self._segmenter = load_segmenter(self._settings.segmenter_dir)
        return self._segmenter

    def depth_estimator(self):
        """The depth estimator of ``settings.depth_dir``."""
        if self._depth_estimator is None:
            from ..vision.registry import load_depth_estimator

            self._depth_estimator = load_depth_estimator(self._settings.depth_dir)
        return self._depth_estimator


def _with_vision(capture: Path, loaded, settings: RunSettings, models: VisionModels,
                 progress: Callable[[str], None]):
    """The capture after the models wrote what it lacks into it (segmentation, then
    monocular depth), when the options name them and it has an image; reloaded."""
    from ..vision.capture import estimate_capture_depth, segment_capture

    if (loaded.segmentation is None and settings.segmenter_dir is not None
            and loaded.image is not None):
        progress("segmenting the camera image")
        segment_capture(capture, models.segmenter())
        loaded = _load(capture, settings, progress)
    if (loaded.mono_depth_m is None and settings.depth_dir is not None
            and loaded.image is not None):
        progress("estimating monocular depth")
        estimate_capture_depth(capture, models.depth_estimator())
        loaded = _load(capture, settings, progress)
    return loaded


def run_captures(captures: Sequence[Path], out_dir: Path, settings: RunSettings, *,
                 workers: int | None = None) -> BatchOutcome:
    """Run every capture into ``out_dir/<its folder name>/``; what became of each.

    Each capture's summary, or its one-line error, is printed as it finishes, prefixed
    by the capture; a failure does not stop the others. ``workers`` > 1 (default: the
    CPU count) runs them on a local Dask cluster of single-threaded processes. The
    vision models (``--segmenter``, ``--depth-model``) first run here, on the captures
    that lack their output, each model loaded once for the batch.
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
    code = _code_version()
    up_to_date = []
    out_dirs = tuple(o for _, o in jobs)
    if settings.resume:  # here, so that finished captures take no worker
        done = [(c, _up_to_date_line(c, o, settings, code, out_dirs)) for c, o in jobs]
        for capture, line in done:
            if line:
                _echo_outcome(capture, True, [line])
                up_to_date.append(capture)
        jobs = [job for job, (_, line) in zip(jobs, done, strict=True) if not line]
        settings = dataclasses.replace(settings, resume=False)  # checked: not twice
    finished = {}  # capture -> ok, in the order they finish
    if settings.segmenter_dir is not None or settings.depth_dir is not None:
        from tqdm import tqdm

        models = VisionModels(settings)
        outcomes = [_reporting_errors(_add_vision, c, settings, models)
                    for c, _ in tqdm(jobs, desc="vision models", unit="capture",
                                     disable=None)]  # a bar on a terminal only
        for (capture, _), (ok, lines) in zip(jobs, outcomes, strict=True):
            if not ok:
                finished[capture] = _echo_outcome(capture, ok, lines)
        jobs = [job for job, (ok, _) in zip(jobs, outcomes, strict=True) if ok]
    n_workers = workers or os.cpu_count() or 1
    if n_workers == 1 or len(jobs) <= 1:
        for capture, job_out in jobs:
            ok, lines = _run_reporting_errors(capture, job_out, settings, code, out_dirs)
            finished[capture] = _echo_outcome(capture, ok, lines)
    else:
        from dask.distributed import as_completed

        from ..eval.runner import dask_client

        with dask_client(workers=min(n_workers, len(jobs))) as client:
            futures = {client.submit(_run_reporting_errors, c, o, settings, code, out_dirs,
                                     pure=False): c for c, o in jobs}
            for future in as_completed(futures):
                ok, lines = future.result()
                finished[futures[future]] = _echo_outcome(futures[future], ok, lines)
    return BatchOutcome(
        run=tuple(c for c in captures if finished.get(c) is True),
        up_to_date=tuple(up_to_date),
        failed=tuple(c for c in captures if finished.get(c) is False))


def _run_reporting_errors(capture: Path, out_dir: Path, settings: RunSettings, code: str,
                          batch_out_dirs: Sequence[Path]) -> tuple[bool, list[str]]:
    """:func:`run_capture` in a batch, without progress, through
    :func:`_reporting_errors`."""
    return _reporting_errors(run_capture, capture, out_dir, settings, progress=_silent,
                             code=code, batch_out_dirs=batch_out_dirs)


def _add_vision(capture: Path, settings: RunSettings, models: VisionModels) -> list[str]:
    """The batch's vision step on one capture (:func:`_with_vision`); no lines."""
    _with_vision(capture, _load(capture, settings, _silent), settings, models, _silent)
    return []


def _silent(message: str) -> None:
    """Progress that a batch does not print."""


def _reporting_errors(step: Callable[..., list[str]], capture: Path, *args, **kwargs
                      ) -> tuple[bool, list[str]]:
    """``(True, step(capture, ...))``, or ``(False, [its one-line error])``: bad input as
    the CLI words it, anything else with its type, so that one capture that breaks the
    pipeline does not stop a batch."""
    from ..errors import InputError

    try:
        return True, step(capture, *args, **kwargs)
    except InputError as exc:
        return False, [f"error: {exc}"]
    except OSError as exc:
        return False, [f"error: {exc.filename or capture}: {exc.strerror or exc}"]
    except Exception as exc:  # noqa: BLE001 - reported per capture, the batch goes on
        return False, [f"error: {type(exc).__name__}: {exc}"]


def _code_version() -> str:
    """The code version of a run (the whole package's files)."""
    from ..io.run_record import package_version

    return package_version()


def _record(capture: Path, out_dir: Path, settings: RunSettings, code: str,
            batch_out_dirs: Sequence[Path] = ()) -> dict:
    """``run.json`` for running ``settings`` on ``capture`` into ``out_dir``, without
    its ``outputs``."""
    from ..fusion.figures import FIGURE_NAMES
    from ..io.run_record import run_record

    options = settings.recorded_options()
    if options["frame_index"] is not None and options["frame_index"] == _manifest_frame(
            capture):
        options["frame_index"] = None  # --frame naming radar.frame: the same run
    return run_record(capture, options=options, code_version=code,
                      out_dir=out_dir, owned_names=(*_OWNED_NAMES, *FIGURE_NAMES),
                      skipped_dirs=batch_out_dirs)


def _manifest_frame(capture: Path) -> int | None:
    """``radar.frame`` of the capture's ``capture.json`` (its default when absent), or
    None when the manifest cannot be read (the run then says why)."""
    import json

    from ..io.capture import DEFAULT_FRAME_INDEX

    try:
        radar = json.loads((capture / "capture.json").read_text())["radar"]
        return int(radar.get("frame", DEFAULT_FRAME_INDEX))
    except (OSError, ValueError, TypeError, KeyError, AttributeError):
        return None


def _up_to_date_line(capture: Path, out_dir: Path, settings: RunSettings, code: str,
                     batch_out_dirs: Sequence[Path] = ()) -> str | None:
    """The line to print when ``out_dir`` holds a complete run whose ``run.json`` key
    equals this run's (same capture files, options and code); None otherwise, also when
    the capture cannot be read (the run then reports why)."""
    from ..io.run_record import recorded_key

    key = recorded_key(out_dir)
    if key is None:
        return None
    try:
        if key != _record(capture, out_dir, settings, code, batch_out_dirs)["key"]:
            return None
    except OSError:
        return None
    return f"{out_dir / 'result.json'} (up to date: --resume)"


def _echo_outcome(capture: Path, ok: bool, lines: list[str]) -> bool:
    """Print one capture's lines (its error on stderr); ``ok``."""
    for line in lines:
        click.echo(f"{capture}: {line}", err=not ok)
    return ok


def _check_object_ids(ids: tuple[int, ...] | None, capture) -> None:
    """``--objects`` must name instances of the capture's segmentation."""
    from ..errors import InputError

    if ids is None or capture.segmentation is None:
        return
    known = sorted(int(inst.id) for inst in capture.segmentation.instances)
    unknown = [i for i in ids if i not in known]
    if unknown:
        raise InputError(None, "--objects", expected=f"instance ids of the segmentation "
                         f"({', '.join(map(str, known)) or 'none'})",
                         found=", ".join(map(str, unknown)))


def _load(capture: Path, settings: RunSettings, progress):
    """The capture (:func:`_load_without_bad_truth`), with ``settings.frame_index`` as
    its processed frame when given."""
    from ..errors import InputError

    loaded = _load_without_bad_truth(capture, progress)
    if settings.frame_index is None:
        return loaded
    if settings.frame_index >= loaded.frames.n_frames:
        raise InputError(loaded.root, "--frame", expected=f"0..{loaded.frames.n_frames - 1} "
                         "(the recorded frames)", found=settings.frame_index)
    return dataclasses.replace(loaded, frame_index=settings.frame_index)


def _load_without_bad_truth(capture: Path, progress):
    """The capture, its ground truth (shown in the figures) left out with a warning
    when it cannot be read: truth.json is for evaluation only (CAPTURE_FORMAT.md), so
    a broken one must not stop a run."""
    from ..errors import InputError
    from ..io.capture import load_capture

    try:
        return load_capture(capture)
    except InputError as exc:
        without = load_capture(capture, truth=False)  # re-raises what is not the truth's
        progress(f"ground truth ignored: {exc}")
        return without
