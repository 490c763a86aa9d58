"""Depth bounds from an object's class and its mask's azimuth span.

A whole object of a known class has a horizontal extent within a known interval, and a
mask spanning ``w`` radians at depth ``d`` holds an extent of about ``w d``. So the span
alone bounds the depth from both sides, independently of the monocular network:

- **ceiling** ``d <= W_max / w``: valid for any mask, even one cut by an occluder or the
  image border (a cut mask spans *less* than the whole object, which only loosens it);
- **floor** ``d >= W_min / w - D``: valid only for a whole mask (a cut mask spans less
  than the object, which would push the floor past it). ``D`` allows for the silhouette
  points that set the span lying behind the near surface that the radar ranges.

Both use the span widened/narrowed by :data:`MASK_EDGE_UNCERTAINTY_PX` at each edge, so
that a mask eroded or dilated by the segmentation network (a few pixels at the 28 x 28
mask head's resolution; far, small masks lose a larger share) does not break them.

References
----------
Paper Sec. 4 (segmentation gives each object's angular span and class; monocular depth
is wrong by tens of metres beyond ~30 m, Sec. 1 and 4.1). notes/fusion-accuracy.md,
Session 6, for the measurements behind the choice.
"""

from __future__ import annotations

import numpy as np

__all__ = ["CLASS_WIDTH_RANGE_M", "MASK_EDGE_UNCERTAINTY_PX", "span_depth_bounds_m"]

CLASS_WIDTH_RANGE_M = {"car": (1.5, 5.5), "person": (0.25, 1.0), "stop sign": (0.3, 0.8)}
"""``(W_min, W_max)``, metres: bounds on ``span x near-surface depth`` of a whole object
over all aspects. Car: 1.5 m, a small car's width end-on (REFERENCE.md's car is
4.5 x 1.8 m); 5.5 m, above the 5.25 m that a 5.0 x 1.9 m car reaches seen from 3 m on
(the near corner is nearer than the centre; the diagonal alone is 5.3 m). Person: chest
depth ~0.25 m side-on (adult anthropometry) to ~1 m with swinging arms. Stop sign: the
0.762 m plate (REFERENCE.md) turned to ~67 deg (more edge-on it is no longer recognisable
as a sign), 0.3 m, up to the plate face-on, 0.8 m."""

CLASS_SPAN_DEPTH_OFFSET_M = {"car": 1.0, "person": 0.5, "stop sign": 0.5}
"""``D``, metres: ``W_min / span`` exceeds the near-surface depth by at most this much.
Checked numerically over 10^5 random poses per body (centre 3-95 m, azimuth +-31 deg,
any yaw; exact silhouette span of the box outline): at most 0.58 m for a 4.5 x 1.8 m
car and 0.71 m for a 5.0 x 1.9 m one, 0.01 m for a 0.5 x 0.25 m walker."""

MASK_EDGE_UNCERTAINTY_PX = 3.0
"""Pixels a mask edge may sit inside or outside the object's true silhouette: instance
segmentation masks are predicted at 28 x 28 and upsampled (Mask R-CNN / Detectron2), so
edges are off by one to a few pixels; 3 px covers about 3 sigma of the simulator's
boundary model (0.7 px jitter + 2 % of sqrt(area), 0.8 px dilation, sim.vision_errors)."""


def span_depth_bounds_m(
    label: str, span_rad: float, *, pixel_rad: float, whole: bool,
    edge_uncertainty_px: float = MASK_EDGE_UNCERTAINTY_PX,
) -> tuple[float, float]:
    """Depth interval ``(floor, ceiling)`` in which an object of ``label`` spanning
    ``span_rad`` can lie.

    Parameters
    ----------
    label : str
        Object class; a class not in :data:`CLASS_WIDTH_RANGE_M` gives ``(0, inf)``.
    span_rad : float
        Azimuth width of the mask, radians.
    pixel_rad : float
        Angle of one image column at the image centre, ``1 / fx`` radians (pixels off
        the centre are smaller, so this widens the bounds, never narrows them).
    whole : bool
        Whether the mask holds the whole object (not cut by an occluder or the image
        border). A cut mask keeps only the ceiling (the floor is 0).
    edge_uncertainty_px : float, optional
        Pixels each mask edge may be off (:data:`MASK_EDGE_UNCERTAINTY_PX`).

    Returns
    -------
    (float, float)
        ``floor_m`` (0 when unknown) and ``ceiling_m`` (``inf`` when unknown).

    Notes
    -----
    Small-angle: an extent ``W`` across the line of sight at depth ``d`` spans
    ``2 atan(W / 2d) <= W / d``, so ``d <= W_max / w``; and the silhouette points that
    set the span lie little behind the near surface, so ``d >= W_min / w - D``. Both
    constants come from exact silhouettes (:data:`CLASS_WIDTH_RANGE_M`,
    :data:`CLASS_SPAN_DEPTH_OFFSET_M`).
    """
    if label not in CLASS_WIDTH_RANGE_M or not np.isfinite(span_rad) or span_rad <= 0:
        return 0.0, float("inf")
    if not np.isfinite(pixel_rad) or pixel_rad <= 0:
        raise ValueError(f"pixel_rad must be a positive angle, found {pixel_rad!r}")
    width_min_m, width_max_m = CLASS_WIDTH_RANGE_M[label]
    margin_rad = 2.0 * edge_uncertainty_px * pixel_rad
    narrowest_rad = span_rad - margin_rad
    ceiling_m = width_max_m / narrowest_rad if narrowest_rad > 0 else float("inf")
    floor_m = 0.0
    if whole:
        floor_m = max(0.0, width_min_m / (span_rad + margin_rad)
                      - CLASS_SPAN_DEPTH_OFFSET_M[label])
    return float(floor_m), float(ceiling_m)
