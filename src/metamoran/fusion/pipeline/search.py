"""The depths searched for one object.

The grid over what the configuration can range (``_search_reach_m``), limited to the
monocular window (``_search_grid``), and the bounds a whole object of its class spanning
its mask puts on its depth (``_span_bounds``, ``_within_ceiling``;
:mod:`metamoran.fusion.size_prior`).
"""

from __future__ import annotations

import numpy as np

from ...types import Capture
from ..contour import Contour
from ..geometry import mask_cut_by_frame
from ..matched_filter import MAX_DEPTH_FRACTION, depth_grid
from ..size_prior import span_depth_bounds_m
from .options import PipelineOptions, _Target


def _span_bounds(capture: Capture, target: _Target, occlusion) -> tuple[float, float]:
    """:func:`span_depth_bounds_m` of the target (its floor only for a mask whose width is
    whole: not cut at a side by an occluder in front, nor by the image's left or right
    edge; an occluder within the mask's width, as a cart before a car, hides part of its
    height only, ``OcclusionAssessment.occluders_within_width``)."""
    inst = target.instance
    width_cut = occlusion.truncated and not occlusion.occluders_within_width
    whole = not width_cut and not mask_cut_by_frame(inst.mask)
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

