""":func:`run_capture`: the pipeline on one capture folder into one output folder."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

from .loading import load_for_run
from .record import OWNED_NAMES, code_version, is_up_to_date, run_record_of
from .settings import RunSettings
from .vision import VisionModels, with_vision

__all__ = ["CaptureRun", "ObjectLine", "run_capture"]


@dataclass(frozen=True)
class ObjectLine:
    """One object of a run's result, as a summary shows it."""

    id: int
    label: str
    status: str
    depth_m: float | None


@dataclass(frozen=True)
class CaptureRun:
    """What :func:`run_capture` did: the output folder, whether it was left as it was
    (up to date, ``resume``), and else the result's objects, its total time and the
    warnings about its input (also given to ``progress`` as they arise)."""

    out_dir: Path
    up_to_date: bool = False
    objects: tuple[ObjectLine, ...] = ()
    total_s: float = 0.0
    warnings: tuple[str, ...] = ()

    @property
    def result_path(self) -> Path:
        """``out_dir/result.json``."""
        return self.out_dir / "result.json"


def run_capture(capture: Path, out_dir: Path, settings: RunSettings, *,
                progress: Callable[[str], None], code: str | None = None,
                models: VisionModels | None = None,
                batch_out_dirs: Sequence[Path] = ()) -> CaptureRun:
    """Run the pipeline on the capture folder ``capture`` into ``out_dir``.

    Parameters
    ----------
    capture : Path
        A capture bundle (CAPTURE_FORMAT.md).
    out_dir : Path
        Receives ``result.json``, the figures and, last, ``run.json``, each written under
        a temporary name and renamed in (:func:`~metamoran.io.atomic.atomic_files_into`);
        other files in it are kept.
    settings : RunSettings
        The options. With ``settings.resume`` an output folder that is up to date
        (:func:`~metamoran.runs.record.is_up_to_date`) is left as it is.
    progress : callable
        Receives one message per step.
    code : str, optional
        The code version recorded in ``run.json`` (default: :func:`code_version`).
    models : VisionModels, optional
        The vision models already loaded (a batch's; default: loaded here when the
        capture needs one).
    batch_out_dirs : sequence of Path
        The output folders of the batch the capture is run in, none of them part of a
        capture.

    Returns
    -------
    CaptureRun

    Raises
    ------
    InputError
        Bad input (the capture, its parts, ``object_ids``, the frames it lacks) before
        anything is written.

    Notes
    -----
    The pipeline runs under one BLAS thread
    (:func:`metamoran.parallel.single_threaded_blas`): a capture gives the same bytes
    alone, in a serial batch, on a Dask worker and in the evaluation.
    """
    from ..fusion.figures import FIGURE_NAMES, write_figures
    from ..fusion.pipeline import PipelineOptions, run_pipeline
    from ..fusion.result import write_result
    from ..fusion.weak import load_bounds
    from ..io.atomic import atomic_files_into
    from ..io.run_record import RUN_RECORD_NAME, outputs_digests, write_run_record
    from ..parallel import single_threaded_blas

    code = code or code_version()
    if settings.resume and is_up_to_date(capture, out_dir, settings, code, batch_out_dirs):
        return CaptureRun(out_dir, up_to_date=True)
    loaded = load_for_run(capture, settings, progress)
    loaded.require_frames(settings.moving_frames)
    warnings = []
    if loaded.calibration is not None:
        from ..radar.calibration import off_reflector_warning

        if (message := off_reflector_warning(loaded.calibration)) is not None:
            warnings.append(f"{capture}: {message}")
            progress(f"warning: {warnings[-1]}")
    loaded = with_vision(capture, loaded, settings, models or VisionModels(settings),
                         progress)
    _check_object_ids(settings.object_ids, loaded)
    options = PipelineOptions(
        object_ids=settings.object_ids, coherent=settings.coherent,
        cancel_clutter=settings.cancel_clutter, use_weak_bounds=settings.use_weak_bounds,
        weak_bounds=(load_bounds(settings.weak_bounds_path)
                     if settings.weak_bounds_path else None),
        radar_only=settings.radar_only, moving_frames=settings.moving_frames,
    )
    with single_threaded_blas():
        result = run_pipeline(loaded, options=options, progress=progress)
    if result.mode == "radar_only":
        reach = result.diagnostics.get("radar_only_range_m")
        progress(f"radar-only mode: {result.diagnostics.get('radar_only_reason')}"
                 + (f"; static objects to {reach:.1f} m (the classifier's range), movers "
                    "at any range" if reach else ""))
    # after the models wrote theirs into the capture
    record = run_record_of(capture, out_dir, settings, code, batch_out_dirs)
    with atomic_files_into(out_dir, owned_names=(*OWNED_NAMES, *FIGURE_NAMES),
                           last_names=OWNED_NAMES) as tmp:
        write_result(tmp / "result.json", result)
        if settings.figures:
            progress("figures")
            write_figures(tmp, loaded, result)
        outputs = outputs_digests(tmp, ("result.json", *FIGURE_NAMES))
        write_run_record(tmp / RUN_RECORD_NAME, {**record, "outputs": outputs})
    return CaptureRun(
        out_dir, objects=tuple(ObjectLine(int(o.id), o.label, o.status, o.depth_m)
                               for o in result.objects),
        total_s=float(result.timing_s.get("total", 0.0)), warnings=tuple(warnings))


def _check_object_ids(ids: tuple[int, ...] | None, capture) -> None:
    """``object_ids`` must name instances of the capture's segmentation."""
    from ..errors import InputError

    if ids is None or capture.segmentation is None:
        return
    known = sorted(int(inst.id) for inst in capture.segmentation.instances)
    unknown = [i for i in ids if i not in known]
    if unknown:
        raise InputError(None, "--objects", expected=f"instance ids of the segmentation "
                         f"({', '.join(map(str, known)) or 'none'})",
                         found=", ".join(map(str, unknown)))
