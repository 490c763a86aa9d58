"""Error metrics of the paper's evaluation (Sec. 10.1 and 10.3).

References
----------
Paper Sec. 10.3 ("Depth Imaging"): imaging error is the modified Hausdorff distance
``min{median_a min_b d(a, b), median_b min_a d(b, a)}`` between a method's point
cloud and the lidar's. Sec. 10.1: medians and means are both reported because RF
errors have long tails.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np
from scipy.spatial import cKDTree

__all__ = ["modified_hausdorff_m", "error_summary"]


def modified_hausdorff_m(points_a_m: np.ndarray, points_b_m: np.ndarray) -> float:
    """The paper's modified Hausdorff distance between two point clouds.

    Parameters
    ----------
    points_a_m, points_b_m : ndarray, shape (n, 3) and (m, 3)
        Point clouds in metres, same frame.

    Returns
    -------
    float
        ``min(median over a of the distance to the nearest b, median over b of the
        distance to the nearest a)``; ``nan`` when either cloud is empty.

    Notes
    -----
    Equivalent to the literal double loop over pairs; nearest neighbours come from a
    k-d tree (``scipy.spatial.cKDTree``), O((n + m) log(n + m)) instead of O(n m).
    """
    a = _as_cloud(points_a_m, "points_a_m")
    b = _as_cloud(points_b_m, "points_b_m")
    if len(a) == 0 or len(b) == 0:
        return math.nan
    a_to_b = cKDTree(b).query(a)[0]
    b_to_a = cKDTree(a).query(b)[0]
    return float(min(np.median(a_to_b), np.median(b_to_a)))


def error_summary(errors_m: Iterable[float]) -> dict:
    """``{"median", "mean", "std", "n"}`` of absolute errors, NaNs (missing) excluded.

    A method that produced no estimate for a scene contributes no error here; count
    those separately (``n`` is the number of finite errors).
    """
    values = np.abs(np.asarray([e for e in errors_m if e is not None], dtype=float))
    values = values[np.isfinite(values)]
    if values.size == 0:
        return {"median": None, "mean": None, "std": None, "n": 0}
    return {
        "median": float(np.median(values)),
        "mean": float(np.mean(values)),
        "std": float(np.std(values)),
        "n": int(values.size),
    }


def _as_cloud(points: np.ndarray, name: str) -> np.ndarray:
    cloud = np.asarray(points, dtype=float)
    if cloud.size == 0:
        return cloud.reshape(0, 3)
    if cloud.ndim != 2 or cloud.shape[1] != 3:
        raise ValueError(f"{name} must have shape (n, 3), got {cloud.shape}")
    return cloud
