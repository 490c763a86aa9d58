"""The other reflectors in an object's span (paper Sec. 5.2 and 7.1).

Segmented objects of known class clearly in front of or behind the target are ranged in
their own window and cancelled (``_known_reflectors_in_span``, ``_cancel_known_reflectors``);
segmented unknown instances (carts) are ranged and their returns set aside in P(d)
(``_unknown_instances_ranged``, ``_without_explained``); an instance hidden behind the
target whose return is already gone no longer counts (``_hidden_with_returns_left``).
"""

from __future__ import annotations

from dataclasses import replace
from typing import NamedTuple

import numpy as np

from ...types import Capture, Instance
from ..clutter import cancel_peaks
from ..contour import CLASS_EXTENT_M, Contour, extract_contour
from ..geometry import AngularSpan
from ..heatmap import Heatmap
from ..matched_filter import depth_grid, matched_filter
from ..occlusion import (
    KNOWN_OCCLUDER_LABELS,
    _median_depth,
    ground_contact_order,
    peak_lobe,
)
from ..template import ChannelSet
from .options import PipelineOptions, _Target
from .search import _search_grid


def _known_reflectors_in_span(
    capture: Capture, target: _Target, spans: dict[int, AngularSpan], *, gap_m: float = 0.5,
    guard_rad: float = np.radians(2.0),
) -> list[Instance]:
    """Known-class instances overlapping the target's span (plus the CLEAN guard band),
    clearly in front or behind.

    They are strong reflectors the camera has located (Sec. 5.2) whose main lobe the
    guard band protected from :func:`cancel_clutter`, or known occluders (Sec. 7.1);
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



def _cancel_known_reflectors(
    capture: Capture,
    samples: np.ndarray,
    channels: ChannelSet,
    known: list[tuple[Instance, AngularSpan]],
    target: _Target,
    options: PipelineOptions,
) -> np.ndarray:
    """Sec. 5.2 / 7.1: range a known reflector with its own contour and cancel its peaks
    (within its own span, at its depth); the target's depth is never touched because
    only reflectors clearly in front of or behind it are passed.

    A reflector is ranged from its contour columns outside the target's span (widened
    by 1 degree; its whole contour when fewer than 3 lie outside), over its own
    monocular window (:func:`_search_grid`). A reflector behind the target
    (:func:`_behind_target`) is ranged only beyond the target's monocular median depth
    plus ``_BEHIND_GAP_FRACTION``: inside the target's span the target's main lobe
    answers for its columns (a building seen within a person's span at 10 m was "ranged"
    at the person's depth, 10.5 m, and the person cancelled). The order is the one the
    occlusion reasoning trusts too (Sec. 7.1, :func:`assess_occlusion`).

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
            behind_target=_behind_target(target.instance, inst, own_depth_m,
                                         _median_depth(inst.mask, capture.mono_depth_m)),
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

    The closer-peak rule (Sec. 7.1) guards against taking the return of an instance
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


def _behind_target(target: Instance, inst: Instance, own_depth_m: float,
                   inst_depth_m: float) -> bool:
    """Whether ``inst`` stands behind ``target``: by :func:`ground_contact_order` where it
    decides (as :func:`assess_occlusion` orders the pair), else by the monocular medians
    ``inst_depth_m > own_depth_m``."""
    order = ground_contact_order(target, inst)
    return order > 0 if order else inst_depth_m > own_depth_m


def _range_in_own_window(
    capture: Capture, samples: np.ndarray, channels: ChannelSet, contour: Contour,
    options: PipelineOptions, *, behind_target: bool, own_depth_m: float,
    min_window_m: float, step_m: float | None = None,
) -> float | None:
    """d* of another instance's ``contour`` over its own monocular window
    (:func:`_search_grid`), or None when the window is narrower than ``min_window_m``.

    An instance behind the target (``behind_target``, :func:`_behind_target`) is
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
the body of the largest one met (a shopping cart is ~0.8-1.0 m deep, paper Sec. 7.1's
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
    its P(d) maximum would be the target's own return. An instance behind the target
    (:func:`_behind_target`) is ranged only beyond (1 +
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
            behind_target=_behind_target(target.instance, inst, own_depth_m, inst_depth_m),
            own_depth_m=own_depth_m,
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
    own contour (Sec. 7.1's unknown obstruction, ranged instead of only ordered). ``near_m``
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

