"""Depth imaging (Algorithm 2): sparse radar peaks near d* fused with the shifted contour.

References
----------
Paper Sec. 6, Algorithm 2: ``MM_sparse = GenerateSparseImage(d*, h)``,
``C = ShiftToDepth(C, d*)``, ``C* = RejectOutliers(C)`` ("the number of points detected
per azimuth bin in monocular estimates fall off sharply at the edges ... a simple
threshold based outlier detection"), ``MM_dense = Fuse(MM_sparse, C*)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage
from scipy.spatial import cKDTree

from ..types import CameraModel, Extrinsics
from .clutter import point_on_plane
from .geometry import AngularSpan, azimuth_elevation, pixels_to_radar_points
from .heatmap import Heatmap

__all__ = [
    "DepthImage",
    "sparse_radar_points",
    "shifted_mono_points",
    "reject_outliers",
    "depth_image",
    "modified_hausdorff_m",
]


@dataclass(frozen=True)
class DepthImage:
    """Fused object point cloud (radar frame) and its two parts."""

    points_m: np.ndarray
    sparse_m: np.ndarray
    dense_m: np.ndarray


def sparse_radar_points(
    heatmap: Heatmap,
    span: AngularSpan,
    depth_m: float,
    *,
    extent_m: float,
    elevation_z_m: float = 0.0,
    relative_level_db: float = -10.0,
    min_snr_db: float = 10.0,
) -> np.ndarray:
    """Local heatmap peaks in ``span`` between d* - 0.3 m and d* + extent (radar frame).

    Peaks within ``relative_level_db`` of the strongest one in that window and
    ``min_snr_db`` above the median are kept; each becomes a point at its range and
    azimuth, at height ``elevation_z_m`` (the radar has no elevation resolution).
    """
    rows = (heatmap.range_m >= depth_m - 0.3) & (heatmap.range_m <= depth_m + extent_m)
    cols = span.contains(heatmap.azimuth_rad)
    if not rows.any() or not cols.any():
        return np.zeros((0, 3))
    magnitude = heatmap.magnitude
    local = magnitude == ndimage.maximum_filter(magnitude, size=(3, 3), mode="nearest")
    window = np.zeros_like(local)
    window[np.ix_(rows, cols)] = True
    peak_max = magnitude[window].max()
    keep = (local & window & (magnitude >= peak_max * 10 ** (relative_level_db / 20))
            & (magnitude >= heatmap.noise_floor() * 10 ** (min_snr_db / 20)))
    r_idx, u_idx = np.nonzero(keep)
    points = point_on_plane(heatmap.range_m[r_idx], heatmap.sin_azimuth[u_idx])
    points[:, 2] = elevation_z_m
    return points


def shifted_mono_points(
    mask: np.ndarray,
    mono_depth_m: np.ndarray,
    camera: CameraModel,
    extrinsics: Extrinsics,
    *,
    reference_range_m: float,
    depth_m: float,
    max_points: int = 6000,
) -> np.ndarray:
    """All mask pixels at their monocular depth, moved radially by ``d* - reference``.

    ``ShiftToDepth`` of Algorithm 2: removes the monocular absolute error while keeping
    its relative shape.
    """
    rows, cols = np.nonzero(mask & np.isfinite(mono_depth_m) & (mono_depth_m > 0))
    if rows.size == 0:
        return np.zeros((0, 3))
    if rows.size > max_points:
        pick = np.round(np.linspace(0, rows.size - 1, max_points)).astype(int)
        rows, cols = rows[pick], cols[pick]
    points = pixels_to_radar_points(
        np.column_stack([cols, rows]), mono_depth_m[rows, cols], camera, extrinsics
    )
    ranges = np.linalg.norm(points, axis=1)
    new_ranges = np.maximum(ranges + (depth_m - reference_range_m), 0.1)
    return points * (new_ranges / ranges)[:, None]


def reject_outliers(
    points_m: np.ndarray,
    *,
    depth_m: float,
    extent_m: float,
    bin_rad: float = np.radians(0.25),
    min_count_fraction: float = 0.3,
    sigmas: float = 3.0,
) -> np.ndarray:
    """Keep points of well-populated azimuth bins that lie on the main contour.

    Points are binned in radar azimuth; bins with fewer than ``min_count_fraction`` of
    the median count (the sharp fall-off at the smeared object edges) are dropped, and
    inside each bin points farther than ``sigmas`` robust sigmas (or outside
    ``[d* - 0.3 m, d* + extent]``) from the bin's median range are dropped.
    """
    if len(points_m) == 0:
        return points_m
    azimuth, _ = azimuth_elevation(points_m)
    ranges = np.linalg.norm(points_m, axis=1)
    bins = np.floor(azimuth / bin_rad).astype(int)
    labels, inverse, counts = np.unique(bins, return_inverse=True, return_counts=True)
    keep = counts[inverse] >= min_count_fraction * np.median(counts)
    keep &= (ranges >= depth_m - 0.3) & (ranges <= depth_m + extent_m)
    for k in range(len(labels)):
        members = np.flatnonzero((inverse == k) & keep)
        if members.size < 3:
            continue
        median = np.median(ranges[members])
        sigma = 1.4826 * np.median(np.abs(ranges[members] - median))
        bad = np.abs(ranges[members] - median) > max(sigmas * sigma, 0.05)
        keep[members[bad]] = False
    return points_m[keep]


def depth_image(sparse_m: np.ndarray, dense_m: np.ndarray) -> DepthImage:
    """``Fuse``: the union of the sparse radar points and the retained shifted contour."""
    points = np.concatenate([np.reshape(sparse_m, (-1, 3)), np.reshape(dense_m, (-1, 3))])
    return DepthImage(points, np.reshape(sparse_m, (-1, 3)), np.reshape(dense_m, (-1, 3)))


def modified_hausdorff_m(points_a_m: np.ndarray, points_b_m: np.ndarray) -> float:
    """The paper's imaging error: min{median_a min_b d(a, b), median_b min_a d(b, a)}.

    References
    ----------
    Paper Sec. 10.3 / REFERENCE.md §2 (imaging error between a method's and the lidar's
    point clouds).
    """
    a, b = np.reshape(points_a_m, (-1, 3)), np.reshape(points_b_m, (-1, 3))
    if len(a) == 0 or len(b) == 0:
        return float("nan")
    a_to_b = cKDTree(b).query(a)[0]
    b_to_a = cKDTree(a).query(b)[0]
    return float(min(np.median(a_to_b), np.median(b_to_a)))
