"""One object ranged (paper Algorithm 1 in its span): ``_range_object``.

In-span cancellation above the class's strength bound, known reflectors cancelled, the
matched filter P(d) over the search window, the class-consistency, concentration and
size-prior rules, the occlusion rule's choice of d*, its confidence, and the depth image.
"""

from __future__ import annotations

import numpy as np

from ...types import Capture
from ..baselines import monocular_depth, naive_fusion_depth
from ..clutter import cancel_peaks
from ..concentration import one_bin_level_db, without_spread_peaks
from ..confidence import (
    ConfidenceModel,
    choice_features,
    depth_confidence,
)
from ..consistency import BAND_BELOW_BOUND_DB, class_consistent_power
from ..contour import CLASS_EXTENT_M
from ..geometry import AngularSpan
from ..heatmap import Heatmap, range_azimuth_heatmap, ula_elements
from ..imaging import depth_image, reject_outliers, shifted_mono_points, sparse_radar_points
from ..matched_filter import MatchedFilterResult, matched_filter
from ..occlusion import (
    assess_occlusion,
    choose_peak,
)
from ..result import ObjectResult
from ..template import ChannelSet
from ..weak import WeakBounds
from .options import PipelineOptions, _Target
from .reflectors import (
    _cancel_known_reflectors,
    _hidden_with_returns_left,
    _known_reflectors_in_span,
    _returns_removed,
    _unknown_instances_ranged,
    _without_explained,
)
from .search import _search_grid, _search_reach_m, _span_bounds, _within_ceiling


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
    """Sec. 5.3: in-span reflectors stronger than the class bound are clutter."""

    def region(heatmap: Heatmap) -> np.ndarray:
        return span.contains(heatmap.azimuth_rad)

    def threshold(heatmap: Heatmap, cells: np.ndarray) -> np.ndarray:
        return bound.magnitude(heatmap.range_m)[:, None]  # (R, 1) broadcasts over azimuth

    clean = cancel_peaks(samples, config, channels, element_spacing_m=spacing, region=region,
                         threshold=threshold, max_cycles=20)
    return clean.residual, len(clean.components)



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

