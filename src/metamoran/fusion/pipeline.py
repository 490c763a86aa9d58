"""``run_pipeline``: one capture in, per-object depth and depth image out.

Stages (timed in ``timing_s``): radar samples -> object spans and contours -> raw
heatmaps (naive baseline) -> per object: clutter cancellation outside its angles,
weak-reflection and known-occluder cancellation inside its span, matched filter P(d),
d* with the occlusion rule, depth image -> moving objects (hook) -> result.

Each object is ranged as if it were the capture's only object of interest (the paper's
captures hold one target): the clutter cancellation protects its own span only, so
the other cars, persons and signs are strong clutter to it, and its result is the
one ``object_ids=(its id,)`` gives.

Two hooks are single calls, for modules written separately:
``metamoran.fusion.moving.moving_objects(capture, cube=cube, objects=objects)
-> list[dict]`` (the ``moving`` list of result.json; it may give not-found objects a
Doppler depth) and
``metamoran.fusion.radar_only.run_radar_only(capture, cube=cube) -> list[ObjectResult]``
(``mode: "radar_only"`` when the camera, its segmentation or its depth is missing).

References
----------
Paper Sec. 4 (Algorithm 1), Sec. 4.2-4.3, Sec. 5 (Algorithm 2), Sec. 6.1.
"""

from __future__ import annotations

import importlib
import time
from collections.abc import Callable
from contextlib import contextmanager
from dataclasses import dataclass, replace
from typing import NamedTuple

import numpy as np

from ..types import OBJECT_LABELS, Capture, Instance
from .baselines import monocular_depth, naive_fusion_depth
from .clutter import CleanResult, cancel_clutter, cancel_peaks
from .concentration import one_bin_level_db, without_spread_peaks
from .confidence import (
    SHIPPED_CONFIDENCE_MODEL,
    ConfidenceModel,
    choice_features,
    depth_confidence,
    load_confidence_model,
)
from .consistency import BAND_BELOW_BOUND_DB, class_consistent_power
from .contour import CLASS_EXTENT_M, Contour, extract_contour
from .geometry import AngularSpan, angular_span, mask_cut_by_frame
from .heatmap import Heatmap, range_azimuth_heatmap, ula_elements
from .imaging import depth_image, reject_outliers, shifted_mono_points, sparse_radar_points
from .matched_filter import MAX_DEPTH_FRACTION, MatchedFilterResult, depth_grid, matched_filter
from .occlusion import (
    KNOWN_OCCLUDER_LABELS,
    _median_depth,
    assess_occlusion,
    choose_peak,
    peak_lobe,
)
from .result import ObjectResult, PipelineResult
from .size_prior import span_depth_bounds_m
from .template import ChannelSet, elevation_zero_channels, static_channel_data
from .weak import WeakBounds, load_bounds

__all__ = ["PipelineOptions", "run_pipeline"]


@dataclass(frozen=True)
class PipelineOptions:
    """Options of :func:`run_pipeline` (defaults are the measured best, notes/fusion.md).

    Parameters
    ----------
    object_ids : tuple of int, optional
        Instances to range; default every car / person / stop sign. Each is ranged as
        if it were the only one (the others are clutter to it), so an object's result
        does not depend on which others are ranged.
    coherent : bool
        Coherent matched filter (trusts monocular relative phases) or non-coherent.
    cancel_clutter : bool
        Run the Sec. 4.2 cancellation outside the angles of interest.
    use_weak_bounds : bool
        Cancel in-span reflectors above the class bound (Sec. 4.3).
    weak_bounds : WeakBounds, optional
        Bounds table; default the shipped one.
    min_depth_m, max_depth_m : float
        Depth search interval (default max: 98 % of the radar's maximum range).
    fov_deg : float
        Half-width of the radar's azimuth field of view (MMWCAS antennas: about +-60
        degrees, TI MMWCAS-RF-EVM user guide); spans fully outside are ``out_of_fov``.
    max_contour_points : int
        Contour thinned to this many points (the 86-element array resolves 1.4 degrees;
        a car at 5 m spans ~50 degrees, so 120 points oversample every beam).
    detection_threshold : float
        Robust z-score of P(d*) over P's median required for ``ok``.
    mono_window : (float, float) or None
        The depth search is limited to ``[lo, hi] x`` the contour's monocular reference
        depth. Monocular absolute errors reach ~33 % (AdaBins: 19.5 m at 60 m, paper
        Sec. 4) and ~45 % in the simulator's error model; (0.4, 2.5) leaves margin both
        ways while excluding the ground and near clutter a few metres from the radar,
        which otherwise out-shine a person at 50 m by 1/R^4. ``None``: search
        everything, as Algorithm 1 literally does.
    radar_only : bool
        Force the radar-only mode (paper Sec. 6.2) even when the camera is usable.
    size_prior : bool
        Also bound the depth search by the object's class and its mask's azimuth span
        (:func:`metamoran.fusion.size_prior.span_depth_bounds_m`): the window's near end
        is raised to the size floor (whole masks only) and its far end extended to the
        size ceiling where the monocular window stops short of it (monocular networks
        underestimate far objects by 2-4x often enough to lose them; notes/
        fusion-accuracy.md, Session 6).
    class_consistency : bool
        Set aside P(d) peaks whose in-span strength is above the class bound or (for an
        object whose mask is not cut by an occluder) more than 20 dB below it
        (:mod:`metamoran.fusion.consistency`, Sec. 4.3) before the peak choice; needs
        the weak bounds.
    span_concentration : bool
        Set aside P(d) peaks whose return is no stronger inside the object's span than
        just outside it (:mod:`metamoran.fusion.concentration`: a wall, a fence, a
        cart beside the object, a cancelled reflector's residue) before the peak
        choice, when a peak concentrated in the span remains.
    moving_frames : int
        Consecutive frames, from the processed one, that the moving-object detector
        integrates (:func:`metamoran.fusion.moving.detect_moving`: with more than one,
        its frame-integrating detector adds slow movers too weak for one frame). The
        capture must hold them. Default 1: one frame, the paper's processing.
    confidence_model : ConfidenceModel, optional
        Model of each object's ``confidence`` (:mod:`metamoran.fusion.confidence`: the
        probability that its depth is within 2 m of the truth). Default: the shipped
        ``depth_confidence.json``; without it, a logistic of the z-score.
    """

    object_ids: tuple[int, ...] | None = None
    coherent: bool = False
    cancel_clutter: bool = True
    use_weak_bounds: bool = True
    weak_bounds: WeakBounds | None = None
    min_depth_m: float = 1.0
    max_depth_m: float | None = None
    fov_deg: float = 60.0
    max_contour_points: int = 120
    detection_threshold: float = 6.0
    mono_window: tuple[float, float] | None = (0.4, 2.5)
    radar_only: bool = False
    class_consistency: bool = True
    size_prior: bool = True
    span_concentration: bool = True
    moving_frames: int = 1
    confidence_model: ConfidenceModel | None = None

    def __post_init__(self) -> None:
        if isinstance(self.moving_frames, bool) or not isinstance(
                self.moving_frames, int | np.integer) or self.moving_frames < 1:
            raise ValueError(f"moving_frames: expected an integer >= 1, found "
                             f"{self.moving_frames!r}")


@dataclass
class _Target:
    instance: Instance
    span: AngularSpan
    contour: Contour | None
    in_fov: bool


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
    """Sec. 4.2 for each target: cancel the strong reflectors outside its span alone.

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
        from ..radar.calibration import apply_calibration

        cube = apply_calibration(cube, capture.calibration, capture.config)
    return cube


def _camera_failure(capture: Capture) -> str | None:
    """Why the camera cannot guide the radar (Sec. 6.2), or None when it can.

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


def _known_reflectors_in_span(
    capture: Capture, target: _Target, spans: dict[int, AngularSpan], *, gap_m: float = 0.5,
    guard_rad: float = np.radians(2.0),
) -> list[Instance]:
    """Known-class instances overlapping the target's span (plus the CLEAN guard band),
    clearly in front or behind.

    They are strong reflectors the camera has located (Sec. 4.2) whose main lobe the
    guard band protected from :func:`cancel_clutter`, or known occluders (Sec. 6.1);
    one at about the target's own monocular depth is left alone (it could be the
    target's own return).
    """
    return [inst for inst, _, apart in _other_instances_in_span(
                capture, target, spans, guard_rad=guard_rad, gap_m=gap_m)
            if inst.label in KNOWN_OCCLUDER_LABELS and apart]


def _other_instances_in_span(
    capture: Capture, target: _Target, spans: dict[int, AngularSpan], *,
    guard_rad: float = 0.0, gap_m: float = 0.5,
) -> list[tuple[Instance, float, bool]]:
    """``(instance, its monocular median depth, clearly apart)`` of every other segmented
    instance whose span overlaps the target's widened by ``guard_rad``.

    "Clearly apart": the two monocular median depths differ by more than
    ``max(gap_m, _BEHIND_GAP_FRACTION x the target's)``, so one instance's return can be
    told from the other's (nearer ones may be the target's own return).
    """
    mono = capture.mono_depth_m
    own_depth_m = _median_depth(target.instance.mask, mono)
    gap = max(gap_m, _BEHIND_GAP_FRACTION * own_depth_m)
    guarded = target.span.widened(guard_rad)
    found = []
    for inst in capture.segmentation.instances:
        span = spans.get(inst.id)
        if inst.id == target.instance.id or span is None or not span.overlaps(guarded):
            continue
        depth_m = _median_depth(inst.mask, mono)
        found.append((inst, depth_m, abs(depth_m - own_depth_m) > gap))
    return found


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


def _range_object(
    capture: Capture,
    target: _Target,
    spans: dict[int, AngularSpan],
    residual: np.ndarray,
    channels: ChannelSet,
    raw_plain: Heatmap,
    bounds: WeakBounds | None,
    confidence: ConfidenceModel | None,
    options: PipelineOptions,
) -> ObjectResult:
    inst = target.instance
    result = ObjectResult(inst.id, inst.label, "not_found", azimuth_deg=tuple(target.span.to_deg()))
    if not target.in_fov:
        result.status = "out_of_fov"
        result.notes.append(f"span {target.span.to_deg()} deg outside +-{options.fov_deg} deg")
        return result
    config, spacing = capture.config, capture.array.element_spacing_m
    contour = target.contour
    result.monocular_depth_m = monocular_depth(contour) if contour.monocular_known else None
    if result.monocular_depth_m is None:
        result.notes.append("no monocular depth on the mask (NaN): the depth is searched "
                            "over the whole range, against a flat contour")
    elif result.monocular_depth_m > config.if_passband_range_m:
        result.notes.append(
            f"monocular depth {result.monocular_depth_m:.1f} m is beyond the "
            f"{config.if_passband_range_m:.1f} m this configuration ranges (IF pass band): "
            "the object may be out of the radar's reach, its depth a nearer reflector's")
    result.naive_fusion_depth_m = naive_fusion_depth(raw_plain, target.span,
                                                     min_range_m=options.min_depth_m)
    occlusion = assess_occlusion(inst, capture.segmentation.instances, capture.mono_depth_m)
    result.notes.extend(occlusion.notes)
    span_bounds = _span_bounds(capture, target, occlusion) if options.size_prior else None
    result.diagnostics["span_bounds_m"] = span_bounds
    reach_m = _search_reach_m(config, options)
    if span_bounds is not None and span_bounds[0] > reach_m:
        result.notes.append(
            f"a whole {inst.label} spanning {np.degrees(target.span.width_rad):.2f} deg lies "
            f"at {span_bounds[0]:.2f} m or farther, beyond the {reach_m:.2f} m this "
            "configuration ranges: not searched")
        return result
    samples = residual
    bound = bounds.for_label(inst.label) if bounds is not None else None
    if bound is not None:
        samples, n_removed = _cancel_above_bound(samples, config, channels, spacing,
                                                 target.span, bound)
        if n_removed:
            result.notes.append(f"cancelled {n_removed} in-span components above the "
                                f"{inst.label} bound")
    known = [(i, spans[i.id]) for i in _known_reflectors_in_span(capture, target, spans)]
    if known:
        result.notes.append("cancelled known reflectors in span: "
                            + ", ".join(f"{i.label} {i.id}" for i, _ in known))
    samples, cancelled = _cancel_known_reflectors(capture, samples, channels, known, target,
                                                  options)
    grid = _search_grid(config, contour, options, span_bounds=span_bounds)
    result.diagnostics["search_window_m"] = (float(grid[0]), float(grid[-1]))
    if span_bounds is not None:
        mono_grid = _search_grid(config, contour, options)
        if mono_grid[0] != grid[0] or mono_grid[-1] != grid[-1]:
            result.notes.append(
                f"depth searched over [{grid[0]:.2f}, {grid[-1]:.2f}] m (monocular window "
                f"[{mono_grid[0]:.2f}, {mono_grid[-1]:.2f}] m; a whole {inst.label} spanning "
                f"{np.degrees(target.span.width_rad):.2f} deg lies at "
                f"{span_bounds[0]:.2f}-{span_bounds[1]:.2f} m)")
    mf = matched_filter(samples, contour, config, channels, depths_m=grid,
                        coherent=options.coherent)
    ranged = _unknown_instances_ranged(capture, samples, channels, target, spans, options,
                                       flagged=occlusion.unknown_occluders)
    in_front = [r for r in ranged if r.id in occlusion.unknown_occluders]
    farthest = max(in_front, key=lambda r: r.far_edge_m) if in_front else None
    occluder_depth = (farthest.depth_m, farthest.far_edge_m) if farthest else None
    explained = [r for r in ranged if r.explains]
    after = range_azimuth_heatmap(samples, config, channels, element_spacing_m=spacing)
    power = _without_edge_slopes(mf.power)
    if bound is not None and options.class_consistency:
        # a mask cut by an occluder: part of the object is hidden from the radar too,
        # so only the upper bound applies (its strength can be far below the class's)
        band_db = np.inf if occlusion.truncated else BAND_BELOW_BOUND_DB
        power, consistency = class_consistent_power(
            mf.depths_m, power, after, target.span, bound, band_db=band_db,
            half_width_m=config.range_resolution_m)
        result.diagnostics["consistency"] = consistency
        rejected = consistency.depths_m[~consistency.consistent]
        if rejected.size and np.any(consistency.consistent):
            result.notes.append(f"{rejected.size} P(d) peaks inconsistent with the "
                                f"{inst.label} strength bound set aside")
    power = _without_explained(mf.depths_m, power, explained,
                               near_m=config.range_resolution_m)
    if explained:
        result.notes.append("P(d) set to 0 over segmented unknown instances: " + ", ".join(
            f"{r.id} [{r.depth_m - config.range_resolution_m:.2f}, {r.far_edge_m:.2f}] m"
            for r in explained))
    if span_bounds is not None:
        power, cut = _within_ceiling(mf.depths_m, power, span_bounds[1])
        if cut:
            result.notes.append(f"P(d) beyond {span_bounds[1]:.2f} m set aside (farther than "
                                f"a {inst.label} spanning its mask can be)")
    if options.span_concentration:
        power = _without_spread_peaks(result, mf.depths_m, power, after, target.span,
                                      config, channels, spacing)
    tail_m = max(0.3, 2.0 * config.range_resolution_m)
    hidden = _hidden_with_returns_left(
        occlusion, removed=_returns_removed(mf.depths_m, power, span_bounds, cancelled,
                                            explained, tail_m=tail_m))
    if hidden is not occlusion:
        result.notes.append("instances hidden behind it already cancelled or set to 0: "
                            + ", ".join(str(i) for i in occlusion.in_front_of
                                        if i not in hidden.in_front_of))
    # the occluder's range tail: its sidelobes spread about two resolution cells
    depth, why = choose_peak(mf.depths_m, power, hidden, occluder=occluder_depth,
                             margin_m=tail_m)
    depth = _refine_on_grid(mf, depth)
    score = _robust_z(mf.power, mf.power[int(np.argmin(np.abs(mf.depths_m - depth)))])
    if np.isfinite(score):
        features = choice_features(
            z=score, rule=why, truncated=occlusion.truncated, depth_m=depth,
            monocular_depth_m=result.monocular_depth_m,
            passband_range_m=config.if_passband_range_m, depths_m=mf.depths_m,
            power=mf.power, label=inst.label, range_resolution_m=config.range_resolution_m)
        result.confidence = depth_confidence(features, confidence,
                                             z_threshold=options.detection_threshold)
        result.diagnostics["confidence_features"] = features
    result.diagnostics.update({"matched_filter": mf, "score": score, "span": target.span,
                               "samples": samples, "occlusion": occlusion,
                               "occluder_depth_m": occluder_depth, "chosen_depth_m": depth})
    if score < options.detection_threshold:
        result.status = "occluded" if occlusion.truncated else "not_found"
        result.notes.append(f"no significant P(d) peak (z = {score:.1f} < "
                            f"{options.detection_threshold})")
        return result
    result.status, result.depth_m = "ok", float(depth)
    result.notes.append(why)
    extent = CLASS_EXTENT_M.get(inst.label, 3.0)
    z_plane = float(np.median(contour.points_m[contour.inlier, 2]))
    sparse = sparse_radar_points(after, target.span, depth, extent_m=extent,
                                 elevation_z_m=z_plane)
    dense = shifted_mono_points(inst.mask, capture.mono_depth_m, capture.camera,
                                capture.extrinsics, reference_range_m=contour.reference_range_m,
                                depth_m=depth)
    dense = reject_outliers(dense, depth_m=depth, extent_m=extent)
    image = depth_image(sparse, dense)
    result.points_m = image.points_m
    result.diagnostics.update({"sparse_m": image.sparse_m, "dense_m": image.dense_m})
    return result


def _cancel_above_bound(samples, config, channels, spacing, span, bound) -> np.ndarray:
    """Sec. 4.3: in-span reflectors stronger than the class bound are clutter."""

    def region(heatmap: Heatmap) -> np.ndarray:
        return span.contains(heatmap.azimuth_rad)

    def threshold(heatmap: Heatmap, cells: np.ndarray) -> np.ndarray:
        return bound.magnitude(heatmap.range_m)[:, None]  # (R, 1) broadcasts over azimuth

    clean = cancel_peaks(samples, config, channels, element_spacing_m=spacing, region=region,
                         threshold=threshold, max_cycles=20)
    return clean.residual, len(clean.components)


def _cancel_known_reflectors(
    capture: Capture,
    samples: np.ndarray,
    channels: ChannelSet,
    known: list[tuple[Instance, AngularSpan]],
    target: _Target,
    options: PipelineOptions,
) -> np.ndarray:
    """Sec. 4.2 / 6.1: range a known reflector with its own contour and cancel its peaks
    (within its own span, at its depth); the target's depth is never touched because
    only reflectors clearly in front of or behind it are passed.

    A reflector is ranged from its contour columns outside the target's span (widened
    by 1 degree; its whole contour when fewer than 3 lie outside), over its own
    monocular window (:func:`_search_grid`). A reflector behind the target (monocular
    median depth) is ranged only beyond the target's monocular median depth plus
    ``_BEHIND_GAP_FRACTION``: inside the target's span the target's main lobe answers
    for its columns (a building seen within a person's span at 10 m was "ranged" at the
    person's depth, 10.5 m, and the person cancelled). The relative order of two masks'
    monocular depths is what the occlusion reasoning trusts too (Sec. 6.1).

    Returns the samples and ``(id, near, far)`` of each reflector ranged and cancelled:
    the depth interval its peaks were cancelled over, metres.
    """
    config, spacing = capture.config, capture.array.element_spacing_m
    own_depth_m = _median_depth(target.instance.mask, capture.mono_depth_m)
    cancelled = []
    for inst, inst_span in known:
        contour = extract_contour(inst.mask, capture.mono_depth_m, capture.camera,
                                  capture.extrinsics, label=inst.label,
                                  max_points=options.max_contour_points)
        contour = _outside_span(contour, target.span.widened(np.radians(1.0)))
        # only its depth window is needed: a one-bin grid is enough
        occluder_depth = _range_in_own_window(
            capture, samples, channels, contour, options,
            behind_target=_median_depth(inst.mask, capture.mono_depth_m) > own_depth_m,
            own_depth_m=own_depth_m, min_window_m=config.range_resolution_m,
            step_m=config.range_resolution_m)
        if occluder_depth is None:
            continue
        extent = CLASS_EXTENT_M.get(inst.label, 3.0)

        region_span = inst_span.widened(np.radians(0.5))

        def region(heatmap: Heatmap, span: AngularSpan = region_span) -> np.ndarray:
            return span.contains(heatmap.azimuth_rad)

        def threshold(heatmap: Heatmap, cells: np.ndarray, d=occluder_depth, e=extent):
            rows = (heatmap.range_m >= d - 0.3) & (heatmap.range_m <= d + e)
            level = np.where(rows, heatmap.noise_floor() * 10 ** (6 / 20), np.inf)
            return level[:, None]  # (R, 1) broadcasts over azimuth

        samples = cancel_peaks(samples, config, channels, element_spacing_m=spacing,
                               region=region, threshold=threshold, max_cycles=15).residual
        cancelled.append((inst.id, occluder_depth - 0.3, occluder_depth + extent))
    return samples, tuple(cancelled)


def _span_bounds(capture: Capture, target: _Target, occlusion) -> tuple[float, float]:
    """:func:`span_depth_bounds_m` of the target (its floor only for a whole mask: not cut
    by an occluder in front, nor by the image's left or right edge)."""
    inst = target.instance
    whole = not occlusion.truncated and not mask_cut_by_frame(inst.mask)
    return span_depth_bounds_m(inst.label, target.span.width_rad,
                               pixel_rad=1.0 / float(capture.camera.K[0][0]), whole=whole)


def _within_ceiling(depths_m: np.ndarray, power: np.ndarray,
                    ceiling_m: float) -> tuple[np.ndarray, bool]:
    """P(d) set to 0 beyond the size ceiling (:func:`span_depth_bounds_m`), and whether
    anything was cut. Unchanged when the ceiling is infinite, nothing non-zero lies
    beyond it, or nothing non-zero would be left.

    The search window itself reaches past the ceiling where the monocular window does
    (:func:`_search_grid` only extends it), so the window's far part can hold facades
    behind the object; the peak rules ("farther peak", "peak behind the occluder")
    then took them (notes/fusion-accuracy.md, Session 6).
    """
    if not np.isfinite(ceiling_m):
        return power, False
    beyond = depths_m > ceiling_m
    if not np.any(beyond & (power > 0)) or not np.any(~beyond & (power > 0)):
        return power, False
    return np.where(beyond, 0.0, power), True


def _returns_removed(depths_m: np.ndarray, power: np.ndarray, span_bounds, cancelled,
                     explained, *, tail_m: float) -> set[int]:
    """Ids of the instances whose return is gone from P(d) (see
    :func:`_hidden_with_returns_left` for the two guards): none when the strongest peak
    is at a depth the object's size rules out; else the unknown instances set to 0 and
    the cancelled reflectors whose interval (+- ``tail_m``) does not hold that peak."""
    best_m = float(depths_m[int(np.argmax(power))])
    if span_bounds is not None and not span_bounds[0] <= best_m <= span_bounds[1]:
        return set()
    gone = {i for i, near_m, far_m in cancelled
            if not near_m - tail_m <= best_m <= far_m + tail_m}
    return gone | {r.id for r in explained}


def _hidden_with_returns_left(occlusion, *, removed: set[int]):
    """The occlusion assessment without the hidden instances (``in_front_of``) whose
    returns are already gone from P(d): known reflectors ranged and cancelled, unknown
    instances ranged and set to 0.

    The closer-peak rule (Sec. 6.1) guards against taking the return of an instance
    the object hides for the object's own; once that return is removed, the rule has
    nothing to guard against, and a closer candidate is only near-range clutter.
    :func:`_returns_removed` counts returns as gone only when the strongest peak left is
    at a depth the object's size allows (:func:`span_depth_bounds_m`): a large
    reflector such as an oblique facade is cancelled around the depth ranged from its
    own columns, and its return inside the object's span can lie metres nearer and
    survive (held-out depth-los 51/20: facade ranged at 45.4 m, its residue at 43.3 m,
    beyond a stop sign's 36.2 m ceiling). Nor does it count a cancelled reflector whose
    cancellation interval still holds the strongest peak (seed-0 depth-los 61: a facade
    ranged and cancelled at 39.9 m still gave the strongest peak at 39.95 m inside a
    person's span). Returns ``occlusion`` itself when nothing changes.
    """
    keep = [k for k, i in enumerate(occlusion.in_front_of) if i not in removed]
    if len(keep) == len(occlusion.in_front_of):
        return occlusion
    depths = occlusion.in_front_of_mono_depth_m
    return replace(occlusion, in_front_of=tuple(occlusion.in_front_of[k] for k in keep),
                   in_front_of_mono_depth_m=tuple(depths[k] for k in keep
                                                  if k < len(depths)))


def _range_in_own_window(
    capture: Capture, samples: np.ndarray, channels: ChannelSet, contour: Contour,
    options: PipelineOptions, *, behind_target: bool, own_depth_m: float,
    min_window_m: float, step_m: float | None = None,
) -> float | None:
    """d* of another instance's ``contour`` over its own monocular window
    (:func:`_search_grid`), or None when the window is narrower than ``min_window_m``.

    An instance behind the target (``behind_target``, by monocular median depth) is
    searched only beyond (1 + ``_BEHIND_GAP_FRACTION``) x the target's monocular median
    depth ``own_depth_m``: inside the target's span the target's main lobe would answer.
    ``step_m``: grid step (:func:`depth_grid`'s default when None).
    """
    config = capture.config
    window = _search_grid(config, contour, options)
    low, high = float(window[0]), float(window[-1])
    if behind_target:
        low = max(low, (1.0 + _BEHIND_GAP_FRACTION) * own_depth_m)
    if high - low < min_window_m:
        return None
    grid = depth_grid(config, min_depth_m=low, max_depth_m=high, step_m=step_m)
    return matched_filter(samples, contour, config, channels, depths_m=grid,
                          coherent=options.coherent).best_depth_m


_BEHIND_GAP_FRACTION = 0.05
"""A known reflector behind the target is ranged beyond (1 + this) x the target's
monocular median depth: the 5 % "clearly behind" gap of :func:`_known_reflectors_in_span`
(``max(0.5 m, 5 %)``), so the cancellation window never opens on the target itself."""


def _search_reach_m(config, options: PipelineOptions) -> float:
    """Farthest depth any search goes, metres: ``options.max_depth_m``, else
    :data:`~metamoran.fusion.matched_filter.MAX_DEPTH_FRACTION` of the configuration's
    maximum range (the default far end of
    :func:`~metamoran.fusion.matched_filter.depth_grid`).

    An object whose size floor (:func:`span_depth_bounds_m`, a whole mask only) lies
    beyond it cannot be in any search window, and is reported ``not_found`` instead of
    being given the depth of a nearer reflector (the whole-range fallback of
    :func:`_search_grid` used to take one: on the suite's seed 0, a car at 23.1 m seen
    with the 21 m configuration was ranged 18.3 m short; notes/fusion-accuracy.md,
    Session 9).
    """
    return float(options.max_depth_m or MAX_DEPTH_FRACTION * config.max_range_m)


def _search_grid(config, contour: Contour, options: PipelineOptions, *,
                 span_bounds: tuple[float, float] | None = None) -> np.ndarray:
    """Depth grid of the search, limited by the monocular window when set.

    ``span_bounds`` (``(floor, ceiling)`` from :func:`span_depth_bounds_m`) raises the
    near end to the floor and extends the far end to a finite ceiling. The whole range
    is searched when the window is narrower than four range cells (the monocular depth
    then says: beyond the radar's range), and without a monocular window where the mask
    has no monocular depth.
    """
    full_low, full_high = options.min_depth_m, _search_reach_m(config, options)
    low, high = full_low, full_high
    if options.mono_window is not None and contour.monocular_known:
        reference = contour.reference_range_m
        low = max(low, options.mono_window[0] * reference)
        high = min(high, options.mono_window[1] * reference)
    if span_bounds is not None:
        floor_m, ceiling_m = span_bounds
        low = max(low, floor_m)
        if np.isfinite(ceiling_m):
            high = max(high, min(ceiling_m, full_high))
    if high - low < 4 * config.range_resolution_m:
        low, high = full_low, full_high
    return depth_grid(config, min_depth_m=low, max_depth_m=high)


def _outside_span(contour: Contour, span: AngularSpan) -> Contour:
    """The contour without its points inside ``span`` (when at least 3 remain): a
    reflector beside or partly behind the target is ranged from its own columns, not
    from the target's stronger return."""
    azimuth = np.arctan2(contour.points_m[:, 0], contour.points_m[:, 1])
    keep = contour.inlier & ~span.contains(azimuth)
    if np.count_nonzero(keep) < 3:
        return contour
    return replace(contour, inlier=keep)


_APART_M = 0.5
"""Smallest monocular median-depth difference, metres (with 5 % of the target's depth),
for which another instance's return is told from the target's: the "clearly in front or
behind" gap of :func:`_known_reflectors_in_span`."""

_UNKNOWN_OCCLUDER_EXTENT_M = 1.0
"""Depth extent credited to an unknown segmented instance behind its ranged front, metres:
the body of the largest one met (a shopping cart is ~0.8-1.0 m deep, paper Sec. 6.1's
example). The monocular offsets of its elevation-0 row (a cart's top rail) are not used:
they gave ~0.06 m and a peak inside the cart's body was taken for the object."""


class _RangedInstance(NamedTuple):
    """A segmented unknown-class instance ranged with its own contour."""

    id: int
    depth_m: float
    far_edge_m: float
    explains: bool
    """Its return is told from the target's (own columns, monocular depth apart)."""


def _unknown_instances_ranged(
    capture: Capture,
    samples: np.ndarray,
    channels: ChannelSet,
    target: _Target,
    spans: dict[int, AngularSpan],
    options: PipelineOptions,
    *,
    flagged: tuple[int, ...] = (),
) -> list[_RangedInstance]:
    """A :class:`_RangedInstance` for every segmented unknown-class instance (a
    class the pipeline cannot range as an object or clutter, in practice ``cart``) whose
    azimuth span overlaps the target's, whatever the monocular ordering says.

    Each instance is ranged with its own contour (its rows at radar elevation 0), from
    its columns outside the target's span (widened by 1 degree; an instance with fewer
    than 3 such columns is skipped: inside the span the target's own return would answer
    and the target would be "explained" away) and over its own monocular window
    (:func:`_search_grid` on its contour). On the target's window instead, which need
    not hold the instance at all (a cart at 1.7 m, a person at 5 m: window 1.9-12 m),
    its P(d) maximum would be the target's own return. An instance whose monocular
    median depth is behind the target's is ranged only beyond (1 +
    ``_BEHIND_GAP_FRACTION``) x the target's monocular median depth, as
    :func:`_cancel_known_reflectors` does for known reflectors behind it.

    Only an instance ranged from its own columns and whose monocular median depth is
    clearly apart from the target's (``max(_APART_M, 5 %)``, the gap of
    :func:`_known_reflectors_in_span`) is returned as explaining a return
    (``explains``): a cart at the target's own monocular depth was ranged
    on the target itself on the development seeds (a person at 10.5 m, its cart's
    columns answered at 10.75 m; a car at 1.1 m, 5 m deep, its cart at 1.5 m). A flagged
    occluder (``flagged``, cut the mask in front) is always ranged, with its whole
    contour when it has no own columns, for the occlusion rule's far edge only.

    The far edge is the ranged depth plus :data:`_UNKNOWN_OCCLUDER_EXTENT_M`, the body
    depth of the largest unknown occluder (a cart): the contour's own offsets only give
    the depth extent of its mask's row at elevation 0 (a cart's top rail, ~0.06 m), and
    a P(d) peak inside the cart's body is still the cart (notes/fusion-accuracy.md,
    "Session 2, lead": plos 17).
    """
    own_depth_m = _median_depth(target.instance.mask, capture.mono_depth_m)
    widened = target.span.widened(np.radians(1.0))
    ranged = []
    for inst, inst_depth_m, apart in _other_instances_in_span(capture, target, spans,
                                                              gap_m=_APART_M):
        if inst.label in KNOWN_OCCLUDER_LABELS:
            continue
        contour = extract_contour(inst.mask, capture.mono_depth_m, capture.camera,
                                  capture.extrinsics, max_points=options.max_contour_points,
                                  rows="elevation_zero")
        outside = _outside_span(contour, widened)
        explains = outside is not contour and apart
        if not explains and inst.id not in flagged:
            continue
        depth_m = _range_in_own_window(
            capture, samples, channels, outside, options,
            behind_target=inst_depth_m > own_depth_m, own_depth_m=own_depth_m,
            min_window_m=4 * capture.config.range_resolution_m)
        if depth_m is None:
            continue
        ranged.append(_RangedInstance(inst.id, float(depth_m),
                                      float(depth_m) + _UNKNOWN_OCCLUDER_EXTENT_M, explains))
    return ranged


def _without_explained(
    depths_m: np.ndarray, power: np.ndarray, explained: list[_RangedInstance], *,
    near_m: float,
) -> np.ndarray:
    """P(d) set to 0 over ``[depth - near_m, far edge]`` of each ranged unknown instance.

    A return another segmented instance explains is not the object's, in front of it or
    behind it: the camera has located that instance, and the radar has ranged it with its
    own contour (Sec. 6.1's unknown obstruction, ranged instead of only ordered). ``near_m``
    (one range resolution) covers the instance's unresolved front; the interval is then
    widened down the monotone flanks of P(d) falling away from it on both sides (its
    main lobe's skirts, which would otherwise stand as the strongest value left), up to
    the next valley, so a separate peak of the object is never touched. Unchanged when
    nothing would remain (the object's return cannot then be told from the instance's).
    """
    out = power.copy()
    for ranged in explained:
        depth_m, edge_m = ranged.depth_m, ranged.far_edge_m
        inside = np.flatnonzero((depths_m >= depth_m - near_m) & (depths_m <= edge_m))
        if inside.size == 0:
            continue
        low, high = peak_lobe(power, int(inside[0]), int(inside[-1]))
        out[low : high + 1] = 0.0
    return out if np.any(out > 0) else power


def _without_spread_peaks(result: ObjectResult, depths_m: np.ndarray, power: np.ndarray,
                          heatmap: Heatmap, span: AngularSpan, config, channels,
                          spacing: float) -> np.ndarray:
    """:func:`without_spread_peaks` on the heatmap the matched filter's samples give,
    with the one-bin level of its beam as the least concentration (a note when any
    peak is set aside)."""
    n_elements = ula_elements(channels, spacing).size
    power, spread = without_spread_peaks(
        depths_m, power, heatmap, span, half_width_m=config.range_resolution_m,
        bin_sin=config.wavelength_m / (n_elements * spacing),
        min_concentration_db=-one_bin_level_db(n_elements))
    if spread:
        result.notes.append("P(d) peaks spreading past the span set aside: " + ", ".join(
            f"{depth:.2f} m ({level:.1f} dB)" for depth, level in spread))
    return power


def _without_edge_slopes(power: np.ndarray) -> np.ndarray:
    """P(d) with the monotone runs falling away from both ends of the grid set to 0.

    A maximum at an end of the search interval is the flank of a reflector outside it
    (an occluder in front of the monocular window, the ground near the radar), not a
    peak: d* is an interior local maximum. Unchanged when nothing interior is left.
    """
    rising = np.diff(power) > 0
    if not rising.any() or rising.all():
        return power
    first = int(np.argmax(rising))  # end of the run falling from the lower edge
    last = power.size - 1 - int(np.argmax(~rising[::-1]))  # start of the run rising to the top
    if first >= last:
        return power
    out = power.copy()
    out[:first] = 0.0
    out[last + 1:] = 0.0
    return out


def _refine_on_grid(mf: MatchedFilterResult, depth_m: float) -> float:
    """Parabolic interpolation of P(d) around the chosen grid depth."""
    k = int(np.argmin(np.abs(mf.depths_m - depth_m)))
    if 0 < k < mf.power.size - 1:
        left, centre, right = mf.power[k - 1 : k + 2]
        curvature = left - 2 * centre + right
        if curvature < 0:
            offset = float(np.clip(0.5 * (left - right) / curvature, -0.5, 0.5))
            return float(mf.depths_m[k] + offset * (mf.depths_m[1] - mf.depths_m[0]))
    return float(mf.depths_m[k])


def _robust_z(power: np.ndarray, value: float) -> float:
    median = float(np.median(power))
    sigma = 1.4826 * float(np.median(np.abs(power - median)))
    return (value - median) / max(sigma, 1e-12 * max(abs(median), 1e-30))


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
