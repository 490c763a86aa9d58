"""The object contour C of Algorithm 1: S = M . P, one robust point per mask column.

References
----------
Paper Sec. 5.1, Algorithm 1 (``S = M . P``, ``C = GetShapeContour(S)``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..types import CameraModel, Extrinsics
from .geometry import elevation_zero_rows, pixels_to_radar_points

__all__ = ["Contour", "extract_contour", "CLASS_EXTENT_M"]

CLASS_EXTENT_M = {"car": 5.0, "person": 1.0, "stop sign": 0.6}
"""Largest plausible depth extent of an object seen from one side, metres (a car's
length ~4.5-5 m, a person's ~0.5-1 m with arms, a 0.76 m sign plate on its post; paper
Sec. 8 objects). Contour offsets beyond it are monocular edge smear and are clipped."""

EDGE_MARGIN_PX = 8.0
"""Distance from the mask boundary, pixels, inside which monocular depth is not read.
Monocular networks blur depth across object boundaries over a few pixels (AdaBins
predicts at half resolution and upsamples; the simulator's model, ``sim/vision_errors``,
blends with a 3 px Gaussian blur, weight ``exp(-d^2 / 18)``), and segmentation masks
themselves wander by a pixel or two. At 8 px the blend weight is 3 % for a 3 px blur:
on a 6 m sign against a 60 m background that is still ~1.6 m for one pixel, but the
per-column median of the band and the cross-column outlier test remove it."""

_DEFAULT_EXTENT_M = 3.0
"""Depth extent, metres, for a label not in :data:`CLASS_EXTENT_M`: between a person's
and a car's (a project choice, no paper number; the pipeline ranges only those three
classes)."""

_MAD_TO_SIGMA = 1.4826  # median absolute deviation -> standard deviation of a Gaussian


@dataclass(frozen=True)
class Contour:
    """Contour points of one object, with a robust reference depth.

    Attributes
    ----------
    points_m : ndarray, shape (P, 3)
        Radar-frame contour points at their monocular depth.
    columns, rows : ndarray of int, shape (P,)
        The image column of each point and the row it was placed at.
    inlier : ndarray of bool, shape (P,)
        False for points rejected as outliers (edge smear onto the background).
    reference_range_m : float
        The robust "closest depth" of the contour (a low percentile of inlier ranges).
    offsets_m : ndarray, shape (P,)
        Range of each point minus the reference, clipped to the class extent.
    monocular_known : bool
        False when the mask holds no finite monocular depth: the points are then at the
        fallback depth, a flat contour that says nothing about the object's depth.
    """

    points_m: np.ndarray
    columns: np.ndarray
    rows: np.ndarray
    inlier: np.ndarray
    reference_range_m: float
    offsets_m: np.ndarray
    monocular_known: bool = True

    @property
    def range_m(self) -> np.ndarray:
        return np.linalg.norm(self.points_m, axis=1)

    @property
    def directions(self) -> np.ndarray:
        """Unit vectors from the radar origin to each point."""
        return self.points_m / self.range_m[:, None]

    def shifted_to(self, depth_m: float | np.ndarray, *, inliers_only: bool = True) -> np.ndarray:
        """Points moved radially so that the reference point lies at ``depth_m``.

        ``ShiftByDepth(C, d)`` of Algorithm 1: every point keeps its direction from the
        radar and gets range ``d + offset``. With an array of depths (D,), returns
        (D, P, 3).
        """
        keep = self.inlier if inliers_only else np.ones(len(self.inlier), bool)
        directions, offsets = self.directions[keep], self.offsets_m[keep]
        depth = np.asarray(depth_m, dtype=np.float64)
        ranges = depth[..., None] + offsets
        return directions * ranges[..., None]


def extract_contour(
    mask: np.ndarray,
    depth_m: np.ndarray,
    camera: CameraModel,
    extrinsics: Extrinsics,
    *,
    label: str | None = None,
    band_rows: int = 5,
    max_points: int = 500,
    azimuth_step_rad: float | None = np.radians(0.35),
    reference_percentile: float = 10.0,
    outlier_sigmas: float = 3.0,
    smooth_columns: int = 15,
    min_shape_span_rad: float = np.radians(2.8),
    edge_margin_px: float = EDGE_MARGIN_PX,
    rows: str = "nearest",
    column_percentile: float = 10.0,
    fallback_depth_m: float = 20.0,
) -> Contour:
    """Extract the contour of an object from its mask and the monocular depth.

    Parameters
    ----------
    mask : ndarray of bool, shape (H, W)
        The instance mask P.
    depth_m : ndarray, shape (H, W)
        The monocular depth M (camera z, metres, NaN where unknown).
    camera, extrinsics : CameraModel, Extrinsics
    label : str, optional
        Object class; sets the clip of contour offsets (:data:`CLASS_EXTENT_M`).
    band_rows : int, optional
        Per column, the ``band_rows`` mask rows closest to radar elevation 0 are pooled
        and their median depth taken (robust against single bad pixels and against a
        zero-elevation row that grazes the mask boundary).
    max_points : int, optional
        Columns are thinned evenly to at most this many points.
    azimuth_step_rad : float or None, optional
        After the reference depth is taken from every column, the contour keeps one
        point (the median-range one) per azimuth cell of this width: a quarter of the
        86-element array's 1.4 degree beam, so the template loses nothing the radar
        could resolve. ``None`` keeps every column.
    reference_percentile : float, optional
        Percentile of inlier ranges used as the reference ("closest depth"). The raw
        minimum of a noisy contour is biased toward the radar by the noise's lower
        tail (metres at long range); a low percentile is not.
    outlier_sigmas : float, optional
        Points farther than this many robust sigmas (1.4826 MAD, at least a quarter of
        the class extent) from the median range are outliers.
    smooth_columns : int, optional
        Running median over this many neighbouring inlier columns before the reference
        and the offsets are taken. Per-pixel monocular noise (a few % of the range: ~1 m
        at 40 m) would otherwise set the low percentile ~1.3 sigma in front of the
        surface and bias d* toward the radar by as much; the object's shape varies
        slowly across columns and survives the filter.
    min_shape_span_rad : float, optional
        Objects narrower than this (two 1.4 degree beams of the 86-element array) get
        a flat contour (all offsets 0): the radar cannot resolve their shape, and the
        few columns of such an object are mostly monocular edge smear, whose clipped
        offsets would move d* by up to the class extent.
    edge_margin_px : float, optional
        Only mask pixels at least this far (Euclidean, pixels) from the mask boundary are
        read (:data:`EDGE_MARGIN_PX`); columns with no such pixel are dropped. A mask
        too thin for the margin uses half its largest inner distance instead (its core),
        and ``0`` reads every mask pixel.
    rows : {"nearest", "elevation_zero"}, optional
        Which pixels of a column give its contour point. ``"nearest"`` (default): the
        pixel at the ``column_percentile`` of the column's radar ranges, i.e. the
        object's nearest surface at that azimuth over all its heights. ``"elevation_zero"``:
        the median of the ``band_rows`` rows nearest radar elevation 0, the paper's
        literal row of S (Sec. 5.1, "a row chosen from S").
    column_percentile : float, optional
        Percentile of a column's pixel ranges taken as its nearest surface (robust to
        single bad pixels; a vertical face fills many rows at the same range, so the
        10th percentile sits on it).
    fallback_depth_m : float, optional
        Depth for columns without any finite monocular depth (and for every column when
        the mask has none: then ``monocular_known`` is False).

    Returns
    -------
    Contour

    Notes
    -----
    ``S = M . P`` is never formed as an image: the masked depths are read directly.

    The rows nearest radar elevation 0 often lie on the mask's boundary (a stop sign's
    plate above the radar: its bottom edge), where monocular depth mixes object and
    background (paper Sec. 6: monocular edges "deviate quite significantly"). Such
    columns read 2-10x the plate's depth; clipped at the class extent they become a
    template whose bulk sits one extent behind its reference, so d* lands one extent in
    front of the object. Reading the mask's interior (``edge_margin_px``) removes them.

    The radar's elevation beam covers an object's whole height at once (the 144
    elevation-0 virtual channels the pipeline uses have no elevation aperture,
    REFERENCE.md Sec. 1), so at each azimuth
    it ranges the object's nearest surface at any height, and the truth depth is that
    nearest surface (CAPTURE_FORMAT.md ``depth_m``, the paper's d* "closest depth",
    Sec. 5.1). A car's row at radar elevation 0 often grazes the top of its body and
    reads the cabin, ~1 m behind the body's front (simulated ``depth-los`` car at
    28 m: the elevation-0 contour's nearest point sat 1.5 degrees from the lidar's,
    and its far end 2.5 m too close); ``rows="nearest"`` reads the body.
    """
    if rows not in ("nearest", "elevation_zero"):
        raise ValueError(f"rows must be 'nearest' or 'elevation_zero', got {rows!r}")
    core = _interior_mask(mask, edge_margin_px)
    if not core.any():
        raise ValueError("empty mask has no contour")
    if rows == "nearest":
        cols_arr, rows_arr, depths = _nearest_surface_columns(
            core, depth_m, camera, extrinsics, percentile=column_percentile)
    else:
        cols_arr, rows_arr, depths = _elevation_zero_columns(
            core, depth_m, camera, extrinsics, band_rows=band_rows,
            fallback_depth_m=fallback_depth_m)
    if cols_arr.size > 4 * max_points:
        pick = np.round(np.linspace(0, cols_arr.size - 1, 4 * max_points)).astype(int)
        cols_arr, rows_arr, depths = cols_arr[pick], rows_arr[pick], depths[pick]
    monocular_known = bool(np.any(np.isfinite(depths)))
    if not monocular_known:
        depths[:] = fallback_depth_m
    depths[~np.isfinite(depths)] = np.nanmedian(depths)
    points = pixels_to_radar_points(
        np.column_stack([cols_arr, rows_arr]), depths, camera, extrinsics
    )
    extent_m = CLASS_EXTENT_M.get(label or "", _DEFAULT_EXTENT_M)
    ranges = np.linalg.norm(points, axis=1)
    inlier = _range_inliers(ranges, sigmas=outlier_sigmas, floor_m=0.25 * extent_m)
    smooth = _running_median(ranges, inlier, smooth_columns)
    reference = float(np.percentile(smooth[inlier], reference_percentile))
    offsets = np.clip(smooth - reference, -extent_m, extent_m)
    azimuth = np.arctan2(points[inlier, 0], points[inlier, 1])
    if np.ptp(azimuth) < min_shape_span_rad:
        offsets = np.zeros_like(offsets)
    keep = _thin(points, ranges, azimuth_step_rad, max_points)
    return Contour(points[keep], cols_arr[keep], rows_arr[keep], inlier[keep], reference,
                   offsets[keep], monocular_known=monocular_known)


def _elevation_zero_columns(core, depth_m, camera, extrinsics, *, band_rows: int,
                            fallback_depth_m: float):
    """Per column: the median depth of the ``band_rows`` rows nearest radar elevation 0
    (paper Sec. 5.1's row of S), its column, its middle row."""
    by_column = elevation_zero_rows(core, depth_m, camera, extrinsics,
                                    fallback_depth_m=fallback_depth_m)
    columns = np.array(sorted(by_column))
    rows_out, depths = [], []
    for col in columns:
        band = by_column[int(col)][0][:band_rows]
        values = depth_m[band, col]
        values = values[np.isfinite(values) & (values > 0)]
        rows_out.append(int(np.median(band)))
        depths.append(float(np.median(values)) if values.size else np.nan)
    return columns, np.asarray(rows_out, dtype=int), np.asarray(depths, dtype=np.float64)


def _nearest_surface_columns(core, depth_m, camera, extrinsics, *, percentile: float,
                             max_pixels: int = 60000):
    """Per column: the pixel at the ``percentile`` of the column's radar ranges (each
    pixel at its monocular depth): its column, row and monocular depth.

    The depth is first median-filtered over 5 x 5 pixels (:func:`_median_blurred`): a
    low percentile of per-pixel noise sits ~1.3 sigma in front of the surface (1 % noise
    at 30 m: 0.38 m), of 25-pixel medians ~4x less. The core lies ``edge_margin_px``
    (> 2 px) inside the mask, so the 5 x 5 window reads object pixels only.
    Columns without a finite positive depth are dropped (all of them: every column at
    NaN depth, for the caller's fallback). Rows are thinned evenly to keep at most
    ``max_pixels`` pixels (a car at 3 m covers ~10^5).
    """
    rows, cols = np.nonzero(core)
    depth = _median_blurred(depth_m, rows, cols)
    good = np.isfinite(depth) & (depth > 0)
    if not good.any():
        columns = np.unique(cols)
        return columns, np.full(columns.size, int(np.median(rows))), np.full(columns.size,
                                                                            np.nan)
    rows, cols, depth = rows[good], cols[good], depth[good]
    if rows.size > max_pixels:
        step = int(np.ceil(rows.size / max_pixels))
        keep = (rows - rows.min()) % step == 0
        rows, cols, depth = rows[keep], cols[keep], depth[keep]
    ranges = np.linalg.norm(
        pixels_to_radar_points(np.column_stack([cols, rows]), depth, camera, extrinsics), axis=1)
    order = np.lexsort((ranges, cols))
    rows, cols, depth = rows[order], cols[order], depth[order]
    starts = np.flatnonzero(np.r_[True, np.diff(cols) != 0])
    counts = np.diff(np.r_[starts, cols.size])
    chosen = starts + np.round(percentile / 100.0 * (counts - 1)).astype(int)
    return cols[chosen], rows[chosen], depth[chosen]


def _median_blurred(depth_m: np.ndarray, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
    """5 x 5 median of ``depth_m`` at ``(rows, cols)`` (non-finite or non-positive
    depths stay NaN; computed on the pixels' bounding box only)."""
    import cv2

    depth = np.asarray(depth_m, dtype=np.float64)
    r0, r1 = max(int(rows.min()) - 2, 0), min(int(rows.max()) + 3, depth.shape[0])
    c0, c1 = max(int(cols.min()) - 2, 0), min(int(cols.max()) + 3, depth.shape[1])
    crop = depth[r0:r1, c0:c1]
    bad = ~np.isfinite(crop) | (crop <= 0)
    filled = np.where(bad, np.nanmax(np.where(bad, np.nan, crop)) if not bad.all() else 1.0,
                      crop).astype(np.float32)
    blurred = cv2.medianBlur(filled, 5).astype(np.float64)
    blurred[bad] = np.nan
    return blurred[rows - r0, cols - c0]


def _interior_mask(mask: np.ndarray, margin_px: float) -> np.ndarray:
    """Mask pixels at least ``margin_px`` from its boundary (half the largest inner
    distance when the mask is thinner; the mask itself for ``margin_px <= 0``)."""
    import cv2

    mask = np.asarray(mask, dtype=bool)
    if margin_px <= 0 or not mask.any():
        return mask
    padded = np.pad(mask, 1).astype(np.uint8)
    inner_px = cv2.distanceTransform(padded, cv2.DIST_L2, 5)[1:-1, 1:-1]
    margin = min(float(margin_px), 0.5 * float(inner_px.max()))
    return mask & (inner_px >= max(margin, 1.0))


def _running_median(values: np.ndarray, inlier: np.ndarray, window: int) -> np.ndarray:
    """Running median over inlier neighbours (window shrinks for short contours)."""
    from scipy.ndimage import median_filter

    out = values.copy()
    good = np.flatnonzero(inlier)
    size = min(int(window), max(1, good.size // 3))
    if size > 1:
        out[good] = median_filter(values[good], size=size, mode="nearest")
    return out


def _thin(points_m: np.ndarray, ranges_m: np.ndarray, step_rad: float | None,
          max_points: int) -> np.ndarray:
    """Indices of one median-range point per azimuth cell, at most ``max_points``."""
    index = np.arange(len(points_m))
    if step_rad:
        cells = np.floor(np.arctan2(points_m[:, 0], points_m[:, 1]) / step_rad).astype(int)
        chosen = []
        for cell in np.unique(cells):
            members = index[cells == cell]
            order = np.argsort(ranges_m[members])
            chosen.append(members[order[len(order) // 2]])
        index = np.sort(np.array(chosen))
    if index.size > max_points:
        index = index[np.round(np.linspace(0, index.size - 1, max_points)).astype(int)]
    return index


def _range_inliers(ranges_m: np.ndarray, *, sigmas: float, floor_m: float) -> np.ndarray:
    median = np.median(ranges_m)
    sigma = _MAD_TO_SIGMA * np.median(np.abs(ranges_m - median))
    return np.abs(ranges_m - median) <= max(sigmas * sigma, floor_m)
