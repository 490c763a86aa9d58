"""``metamoran run``: the Metamoran pipeline on one capture bundle, or on several.

The command line over :mod:`metamoran.runs` (:func:`~metamoran.runs.run_capture`,
:func:`~metamoran.runs.run_captures`): options, the lines it prints, the exit status.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import click

from .options import exclusive_workers_and_scheduler

if TYPE_CHECKING:
    from ..runs import CaptureOutcome, CaptureRun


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
@click.option("--scheduler", default=None,
              help="With several captures: the address of a running Dask scheduler "
                   "(tcp://host:port) whose workers run them instead; they must see the "
                   "same paths.")
def command(captures: tuple[Path, ...], out_dir: Path, object_ids: str | None,
            coherent: bool, no_clutter: bool, no_weak_bounds: bool,
            weak_bounds_path: Path | None, segmenter_dir: Path | None,
            depth_dir: Path | None, radar_only: bool, moving_frames: int,
            frame_index: int | None, no_figures: bool, resume: bool,
            workers: int | None, scheduler: str | None) -> None:
    """Range and image the objects of interest of each CAPTURE; write OUT/result.json.

    Progress goes to stderr; the result follows CAPTURE_FORMAT.md ("Result file").
    Several captures each get OUT/<capture folder name>/; a capture that fails is
    reported in one line and the others still run; a last line counts the captures
    run, up to date and failed, and names those that failed (exit status 2 if any).
    OUT/run.json records what the result was computed from (``--resume``).
    """
    from ..errors import InputError
    from ..io.atomic import check_output_directory
    from ..runs import RunSettings, run_capture, run_captures

    exclusive_workers_and_scheduler(workers, scheduler)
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
        for line in _lines(run_capture(captures[0], out_dir, settings, progress=_progress)):
            click.echo(line)
        return
    outcome = run_captures(captures, out_dir, settings, workers=workers,
                           scheduler=scheduler, report=_echo_outcome,
                           vision_progress=_vision_bar)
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


def _lines(run: CaptureRun) -> list[str]:
    """What one capture's run prints: each object, then where the result is."""
    if run.up_to_date:
        return [f"{run.result_path} (up to date: --resume)"]
    lines = [f"{obj.id} {obj.label}: {obj.status} "
             + (f"{obj.depth_m:.2f} m" if obj.depth_m is not None else "-")
             for obj in run.objects]
    return [*lines, f"{run.result_path} ({run.total_s:.1f} s)"]


def _echo_outcome(outcome: CaptureOutcome) -> None:
    """Print one capture of a batch, each line prefixed by the capture: its warnings and
    error on stderr, its lines on stdout."""
    if outcome.run is not None:
        for warning in outcome.run.warnings:
            click.echo(f"metamoran run: warning: {warning}", err=True)
        for line in _lines(outcome.run):
            click.echo(f"{outcome.capture}: {line}")
    if outcome.error is not None:
        click.echo(f"{outcome.capture}: error: {outcome.error}", err=True)


def _vision_bar(items):
    """A progress bar over the captures the vision models run on, on a terminal only."""
    from tqdm import tqdm

    return tqdm(items, desc="vision models", unit="capture", disable=None)
