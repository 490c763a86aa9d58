""":func:`run_pipeline`: the stages of one capture, timed, and the two hooks.

Radar samples (calibrated), the camera's failure check (radar-only mode), the targets and
their spans, heatmaps, clutter cancellation per target, each target ranged
(:mod:`.ranging`), then the moving objects.
"""

from __future__ import annotations

import importlib
import time
from collections.abc import Callable
from contextlib import contextmanager
from dataclasses import replace

import numpy as np

from ...types import OBJECT_LABELS, Capture
from ..clutter import CleanResult, cancel_clutter
from ..confidence import (
    SHIPPED_CONFIDENCE_MODEL,
    ConfidenceModel,
    load_confidence_model,
)
from ..contour import extract_contour
from ..geometry import AngularSpan, angular_span
from ..heatmap import Heatmap, range_azimuth_heatmap
from ..result import ObjectResult, PipelineResult
from ..template import elevation_zero_channels, static_channel_data
from ..weak import WeakBounds, load_bounds
from .options import PipelineOptions, _Target
from .ranging import _range_object


class _Timer:
    def __init__(self, progress: Callable[[str], None] | None) -> None:
        self.timing: dict[str, float] = {}
        self._progress = progress

    @contextmanager
    def stage(self, name: str):
        if self._progress:
            self._progress(f"{name} ...")
        start = time.perf_counter()
        yield
        self.timing[name] = self.timing.get(name, 0.0) + time.perf_counter() - start


def run_pipeline(
    capture: Capture,
    *,
    options: PipelineOptions | None = None,
    progress: Callable[[str], None] | None = None,
) -> PipelineResult:
    """Range and image every object of interest of a capture.

    Parameters
    ----------
    capture : Capture
        From :func:`metamoran.io.capture.load_capture` (or built in memory).
    options : PipelineOptions, optional
    progress : callable, optional
        Called with a short message at the start of each stage (the CLI prints them).

    Returns
    -------
    PipelineResult
        ``mode`` ``"fusion"`` (or ``"radar_only"`` without camera information).
    """
    options = PipelineOptions() if options is None else options
    capture.require_frames(options.moving_frames)  # before the work, not after it
    timer = _Timer(progress)
    start = time.perf_counter()
    with timer.stage("radar"):
        cube = _calibrated(capture, capture.radar_cube())
        channels = elevation_zero_channels(capture.array)
        samples = static_channel_data(cube, channels)
    reason = "requested (--radar-only)" if options.radar_only else _camera_failure(capture)
    if reason is not None:
        return _radar_only(capture, cube, timer, start, reason=reason, options=options)
    with timer.stage("vision_geometry"):
        targets = _targets(capture, options)
        spans = _instance_spans(capture)
    spacing = capture.array.element_spacing_m
    with timer.stage("heatmap"):
        raw_plain = range_azimuth_heatmap(
            samples, capture.config, channels, element_spacing_m=spacing, window=False
        )
        before = range_azimuth_heatmap(samples, capture.config, channels,
                                       element_spacing_m=spacing)
    protected = [t.span for t in targets if t.in_fov]
    with timer.stage("clutter"):
        cleans = _cancel_clutter_per_target(samples, capture, channels, targets, options)
        after = _after_heatmap(samples, cleans, targets, capture, channels)
    bounds, confidence = _bounds(options), _confidence_model(options)
    objects = []
    for target, clean in zip(targets, cleans, strict=True):
        with timer.stage("objects"):
            objects.append(_range_object(capture, target, spans, clean.residual, channels,
                                         raw_plain, bounds, confidence, options))
    objects += _empty_mask_results(capture, options)
    with timer.stage("moving"):
        moving = _moving(capture, cube, options, objects)
    timer.timing["total"] = time.perf_counter() - start
    return PipelineResult(
        "fusion", objects, moving, timer.timing,
        diagnostics={"heatmap_before": before, "heatmap_after": after,
                     "clean_components": [len(c.components) for c in cleans],
                     "clean_stop": [c.stop_reason for c in cleans], "spans": protected},
    )


def _cancel_clutter_per_target(samples: np.ndarray, capture: Capture, channels,
                               targets: list[_Target], options: PipelineOptions
                               ) -> list[CleanResult]:
    """Sec. 5.2 for each target: cancel the strong reflectors outside its span alone.

    Protecting every object's span at once would leave the other objects' returns in
    the residual (and, being the strongest in the protected spans, stop the
    cancellation early): their sidelobes then reach a weak object's span. Targets with
    the same span share one cancellation; a target out of the field of view gets the
    samples unchanged (it is not ranged).
    """
    by_span: dict[tuple[float, float], CleanResult] = {}
    cleans = []
    for target in targets:
        if not (options.cancel_clutter and target.in_fov):
            cleans.append(CleanResult(samples, stop_reason="disabled" if target.in_fov
                                      else "out of the field of view"))
            continue
        key = (target.span.azimuth_min_rad, target.span.azimuth_max_rad)
        if key not in by_span:
            by_span[key] = cancel_clutter(
                samples, capture.config, channels,
                element_spacing_m=capture.array.element_spacing_m,
                protected_spans=[target.span])
        cleans.append(by_span[key])
    return cleans


def _after_heatmap(samples: np.ndarray, cleans: list[CleanResult], targets: list[_Target],
                   capture: Capture, channels) -> Heatmap:
    """The heatmap after cancellation, for the figures: in each target's span the
    residual that target was ranged on, elsewhere the first target's (the samples
    themselves without a target)."""
    spacing = capture.array.element_spacing_m
    first = range_azimuth_heatmap(cleans[0].residual if cleans else samples,
                                  capture.config, channels, element_spacing_m=spacing)
    values = None
    for target, clean in zip(targets, cleans, strict=True):
        if not target.in_fov or clean is cleans[0]:
            continue
        own = range_azimuth_heatmap(clean.residual, capture.config, channels,
                                    element_spacing_m=spacing)
        values = first.values.copy() if values is None else values
        columns = target.span.contains(first.azimuth_rad)
        values[:, columns] = own.values[:, columns]
    return first if values is None else replace(first, values=values)


def _calibrated(capture: Capture, cube: np.ndarray) -> np.ndarray:
    """A frame of ``capture`` with its radar calibration applied (if it has one)."""
    if capture.calibration is not None:
        from ...radar.calibration import apply_calibration

        cube = apply_calibration(cube, capture.calibration, capture.config)
    return cube


def _camera_failure(capture: Capture) -> str | None:
    """Why the camera cannot guide the radar (Sec. 7.2), or None when it can.

    Missing camera products, or a segmentation with no usable object of interest; the
    reason then names what went wrong with the frame when it can tell (dark, washed
    out, featureless: ``radar_only.camera_failure_reason``). A segmentation that does
    hold objects of interest is trusted whatever the frame looks like.
    """
    missing = [name for name, value in (("camera", capture.camera),
                                        ("extrinsics", capture.extrinsics),
                                        ("segmentation", capture.segmentation),
                                        ("mono depth", capture.mono_depth_m))
               if value is None]
    if missing:
        return "no " + ", ".join(missing)
    if any(inst.label in OBJECT_LABELS and inst.mask.any()
           for inst in capture.segmentation.instances):
        return None
    module = _optional("metamoran.fusion.radar_only")
    reason = None if module is None else module.camera_failure_reason(
        capture.image, capture.segmentation)
    return reason or "segmentation holds no object of interest"


def _wanted_instances(capture: Capture, options: PipelineOptions) -> list:
    """The instances to range: those of ``object_ids``, else every object of interest."""
    if options.object_ids is not None:
        return [i for i in capture.segmentation.instances if i.id in options.object_ids]
    return [i for i in capture.segmentation.instances if i.label in OBJECT_LABELS]


def _empty_mask_results(capture: Capture, options: PipelineOptions) -> list[ObjectResult]:
    """A wanted instance whose mask has no pixel cannot be ranged; it is reported
    ``not_found`` (a requested object always appears in the result)."""
    return [ObjectResult(inst.id, inst.label, "not_found",
                         notes=["empty mask: the segmentation gives it no pixel"])
            for inst in _wanted_instances(capture, options) if not np.any(inst.mask)]


def _targets(capture: Capture, options: PipelineOptions) -> list[_Target]:
    fov_rad = np.radians(options.fov_deg)
    targets = []
    for inst in _wanted_instances(capture, options):
        if not np.any(inst.mask):
            continue
        span = angular_span(inst.mask, capture.mono_depth_m, capture.camera, capture.extrinsics)
        in_fov = span.overlaps(AngularSpan(-fov_rad, fov_rad))
        contour = None
        if in_fov:
            span = AngularSpan(max(span.azimuth_min_rad, -fov_rad),
                               min(span.azimuth_max_rad, fov_rad))
            contour = extract_contour(
                inst.mask, capture.mono_depth_m, capture.camera, capture.extrinsics,
                label=inst.label, max_points=options.max_contour_points,
            )
        targets.append(_Target(inst, span, contour, in_fov))
    return targets


def _instance_spans(capture: Capture) -> dict[int, AngularSpan]:
    return {
        inst.id: angular_span(inst.mask, capture.mono_depth_m, capture.camera,
                              capture.extrinsics)
        for inst in capture.segmentation.instances if np.any(inst.mask)
    }



def _confidence_model(options: PipelineOptions) -> ConfidenceModel | None:
    if options.confidence_model is not None:
        return options.confidence_model
    if not SHIPPED_CONFIDENCE_MODEL.is_file():  # not installed: the z-score logistic
        return None
    return load_confidence_model()


def _bounds(options: PipelineOptions) -> WeakBounds | None:
    if not options.use_weak_bounds:
        return None
    if options.weak_bounds is not None:
        return options.weak_bounds
    try:
        return load_bounds()
    except FileNotFoundError:  # the shipped table is absent: no bound is known
        return None



def _optional(module: str):
    try:
        return importlib.import_module(module)
    except ModuleNotFoundError as exc:
        if exc.name == module:
            return None
        raise


def _moving(capture: Capture, cube: np.ndarray, options: PipelineOptions,
            objects: list | None = None) -> list[dict]:
    """The ``moving`` list: the processed (calibrated) ``cube``, and the frames after it
    that ``options.moving_frames`` asks for, calibrated the same way."""
    module = _optional("metamoran.fusion.moving")
    if module is None:
        return []
    if options.moving_frames > 1:
        later = [_calibrated(capture, capture.frames.frame(i))
                 for i in capture.require_frames(options.moving_frames)[1:]]
        cube = np.stack([cube, *later])
    return list(module.moving_objects(capture, cube=cube, objects=objects))


def _radar_only(capture: Capture, cube: np.ndarray, timer: _Timer, start: float, *,
                reason: str, options: PipelineOptions):
    module = _optional("metamoran.fusion.radar_only")
    with timer.stage("radar_only"):
        objects = [] if module is None else list(module.run_radar_only(capture, cube=cube))
    with timer.stage("moving"):
        moving = _moving(capture, cube, options)
    timer.timing["total"] = time.perf_counter() - start
    notes = {"radar_only_reason": reason}
    if module is not None:
        notes["radar_only_range_m"] = module.radar_only_range_m(
            module.load_radar_only_classifier())
    if module is None:
        notes["note"] = "metamoran.fusion.radar_only not installed"
    return PipelineResult("radar_only", objects, moving, timer.timing, diagnostics=notes)

