"""DBSCAN clusters of the peaks, the tightest range x cross-range box of a cluster
(:func:`box_size_m`) and the object made of it.
"""

from __future__ import annotations

import math

import numpy as np
from sklearn.cluster import DBSCAN

from .classifier import CAR, PERSON_OR_SIGN, RadarOnlyClassifier
from .record import RadarOnlyObject


def _clusters(points_m: np.ndarray, powers: np.ndarray, *, eps_m: float) -> list[np.ndarray]:
    """DBSCAN clusters on (x, y), each as member indices, strongest cluster first."""
    labels = DBSCAN(eps=eps_m, min_samples=1).fit_predict(points_m[:, :2])
    clusters = [np.flatnonzero(labels == k) for k in np.unique(labels)]
    return sorted(clusters, key=lambda members: -powers[members].max())


def box_size_m(points_m: np.ndarray) -> tuple[float, float]:
    """(length, width): range and cross-range extent in the frame of the mean bearing."""
    xy = points_m[:, :2]
    bearing = np.arctan2(xy[:, 0].mean(), xy[:, 1].mean())
    along = np.array([math.sin(bearing), math.cos(bearing)])
    across = np.array([math.cos(bearing), -math.sin(bearing)])
    return float(np.ptp(xy @ along)), float(np.ptp(xy @ across))


def _make_object(
    points_m: np.ndarray, peak_power_db: float, classifier: RadarOnlyClassifier | None
) -> RadarOnlyObject:
    ranges = np.linalg.norm(points_m, axis=1)
    azimuths = np.arctan2(points_m[:, 0], points_m[:, 1])
    length_m, width_m = box_size_m(points_m)
    label, confidence = "", 0.0
    if classifier is not None:
        centre_range_m = float(np.median(ranges))
        margin = classifier.margin(centre_range_m, length_m, width_m)
        label = CAR if margin >= 1.0 else PERSON_OR_SIGN
        confidence = 1.0 if margin == 0.0 or not np.isfinite(margin) else float(
            np.clip(0.5 + 0.5 * abs(math.log2(margin)), 0.5, 1.0)
        )
    return RadarOnlyObject(
        label=label,
        depth_m=float(ranges.min()),
        azimuth_span_rad=(float(azimuths.min()), float(azimuths.max())),
        length_m=length_m,
        width_m=width_m,
        points_m=points_m,
        peak_power_db=peak_power_db,
        confidence=confidence,
    )
