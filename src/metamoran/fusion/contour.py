"""The object contour C of Algorithm 1: S = M . P, one robust point per mask column.

References
----------
Paper Sec. 4.1, Algorithm 1 (``S = M . P``, ``C = GetShapeContour(S)``).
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
Sec. 7 objects). Contour offsets beyond it are monocular edge smear and are clipped."""

_DEFAULT_EXTENT_M = 3.0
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
    """

    points_m: np.ndarray
    columns: np.ndarray
    rows: np.ndarray
    inlier: np.ndarray
    reference_range_m: float
    offsets_m: np.ndarray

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
    fallback_depth_m : float, optional
        Depth for columns without any finite monocular depth.

    Returns
    -------
    Contour

    Notes
    -----
    ``S = M . P`` is never formed as an image: the masked depths are read directly.
    """
    by_column = elevation_zero_rows(
        mask, depth_m, camera, extrinsics, fallback_depth_m=fallback_depth_m
    )
    if not by_column:
        raise ValueError("empty mask has no contour")
    columns = np.array(sorted(by_column))
    if columns.size > 4 * max_points:
        columns = columns[np.round(np.linspace(0, columns.size - 1, 4 * max_points)).astype(int)]
    cols_out, rows_out, depths = [], [], []
    for col in columns:
        rows, _ = by_column[int(col)]
        band = rows[:band_rows]
        values = depth_m[band, col]
        values = values[np.isfinite(values) & (values > 0)]
        cols_out.append(col)
        rows_out.append(int(np.median(band)))
        depths.append(float(np.median(values)) if values.size else np.nan)
    depths = np.asarray(depths)
    if np.all(~np.isfinite(depths)):
        depths[:] = fallback_depth_m
    depths[~np.isfinite(depths)] = np.nanmedian(depths)
    cols_arr, rows_arr = np.asarray(cols_out), np.asarray(rows_out)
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
                   offsets[keep])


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
