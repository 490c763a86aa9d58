"""``metamoran run``: the Metamoran pipeline on one capture bundle."""

from __future__ import annotations

from pathlib import Path

import click


@click.command("run")
@click.argument("capture", type=click.Path(exists=True, file_okay=False, path_type=Path))
@click.option("--out", "out_dir", required=True, type=click.Path(path_type=Path),
              help="Output directory: result.json and the figures are written under "
                   "temporary names and renamed in; other files in it are kept.")
@click.option("--objects", "object_ids", default=None,
              help="Comma-separated instance ids to range (default: every car, person "
                   "and stop sign; each is ranged as if alone, the others being clutter "
                   "to it).")
@click.option("--coherent/--non-coherent", default=False, show_default=True,
              help="Matched-filter combination across contour points.")
@click.option("--no-clutter", is_flag=True, help="Skip clutter cancellation (Sec. 4.2).")
@click.option("--no-weak-bounds", is_flag=True,
              help="Skip the in-span received-strength bounds (Sec. 4.3).")
@click.option("--weak-bounds", "weak_bounds_path", default=None,
              type=click.Path(exists=True, dir_okay=False, path_type=Path),
              help="Bounds table (default: the shipped weak_reflection_bounds.json).")
@click.option("--segmenter", "segmenter_dir", default=None,
              type=click.Path(exists=True, file_okay=False, path_type=Path),
              help="Local segmentation model, used when the capture has no segmentation.")
@click.option("--depth-model", "depth_dir", default=None,
              type=click.Path(exists=True, file_okay=False, path_type=Path),
              help="Local monocular depth model, used when the capture has no mono_depth.")
@click.option("--radar-only", is_flag=True,
              help="Radar-only mode (paper Sec. 6.2) even when the camera is usable; it is "
                   "entered by itself when the image, segmentation or depth is missing or "
                   "the frame is dark, washed out or has no object of interest.")
@click.option("--moving-frames", default=1, show_default=True, type=click.IntRange(min=1),
              help="Consecutive frames, from radar.frame on, that the moving-object "
                   "detector integrates (more than 1 also finds slow movers, such as "
                   "walkers, too weak for one frame; the capture must hold them).")
@click.option("--no-figures", is_flag=True, help="Write result.json only.")
def command(capture: Path, out_dir: Path, object_ids: str | None, coherent: bool,
            no_clutter: bool, no_weak_bounds: bool, weak_bounds_path: Path | None,
            segmenter_dir: Path | None, depth_dir: Path | None, radar_only: bool,
            moving_frames: int, no_figures: bool) -> None:
    """Range and image the objects of interest of CAPTURE; write OUT/result.json.

    Progress goes to stderr; the result follows CAPTURE_FORMAT.md ("Result file").
    """
    from ..errors import InputError
    from ..fusion.figures import FIGURE_NAMES, write_figures
    from ..fusion.pipeline import PipelineOptions, run_pipeline
    from ..fusion.result import write_result
    from ..fusion.weak import load_bounds
    from ..io.atomic import atomic_files_into, check_output_directory

    def progress(message: str) -> None:
        click.echo(f"metamoran run: {message}", err=True)

    ids = None
    if object_ids:
        try:
            ids = tuple(int(v) for v in object_ids.split(",") if v.strip())
        except ValueError:
            raise InputError(None, "--objects", expected="comma-separated integers",
                             found=object_ids) from None
    check_output_directory(out_dir)  # before the work, not after it
    loaded = _load_without_bad_truth(capture, progress)
    loaded.require_frames(moving_frames)
    if loaded.segmentation is None and segmenter_dir is not None and loaded.image is not None:
        from ..vision.capture import segment_capture
        from ..vision.registry import load_segmenter

        progress("segmenting the camera image")
        segment_capture(capture, load_segmenter(segmenter_dir))
        loaded = _load_without_bad_truth(capture, progress)
    if loaded.mono_depth_m is None and depth_dir is not None and loaded.image is not None:
        from ..vision.capture import estimate_capture_depth
        from ..vision.registry import load_depth_estimator

        progress("estimating monocular depth")
        estimate_capture_depth(capture, load_depth_estimator(depth_dir))
        loaded = _load_without_bad_truth(capture, progress)
    _check_object_ids(ids, loaded)
    options = PipelineOptions(
        object_ids=ids, coherent=coherent, cancel_clutter=not no_clutter,
        use_weak_bounds=not no_weak_bounds,
        weak_bounds=load_bounds(weak_bounds_path) if weak_bounds_path else None,
        radar_only=radar_only, moving_frames=moving_frames,
    )
    result = run_pipeline(loaded, options=options, progress=progress)
    if result.mode == "radar_only":
        reach = result.diagnostics.get("radar_only_range_m")
        progress(f"radar-only mode: {result.diagnostics.get('radar_only_reason')}"
                 + (f"; static objects to {reach:.1f} m (the classifier's range), movers "
                    "at any range" if reach else ""))
    with atomic_files_into(out_dir, owned_names=("result.json", *FIGURE_NAMES),
                           last_names=("result.json",)) as tmp:
        write_result(tmp / "result.json", result)
        if not no_figures:
            progress("figures")
            write_figures(tmp, loaded, result)
    for obj in result.objects:
        depth = f"{obj.depth_m:.2f} m" if obj.depth_m is not None else "-"
        click.echo(f"{obj.id} {obj.label}: {obj.status} {depth}")
    click.echo(f"{out_dir / 'result.json'} ({result.timing_s.get('total', 0):.1f} s)")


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
