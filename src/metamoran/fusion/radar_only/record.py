""":class:`RadarOnlyObject`: one object the radar-only mode found (its cluster's points,
box, class and depth).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class RadarOnlyObject:
    """One object found without the camera.

    Attributes
    ----------
    label : str
        ``"car"`` or ``"person/sign"`` (``""`` when no classifier was given).
    depth_m : float
        Range of the nearest point of the cluster (the paper's d*).
    azimuth_span_rad : (float, float)
        Azimuth interval of the cluster's points.
    length_m, width_m : float
        Range and cross-range extent of the tightest box around the points, in the
        frame of the cluster's mean bearing.
    points_m : ndarray (n, 3)
        The cluster's peaks in the radar frame: the sparse depth image.
    peak_power_db : float
        Power of the strongest peak of the cluster, dB (arbitrary reference).
    confidence : float
        0.5 at the classifier's threshold, towards 1 far from it.
    """

    label: str
    depth_m: float
    azimuth_span_rad: tuple[float, float]
    length_m: float
    width_m: float
    points_m: np.ndarray
    peak_power_db: float
    confidence: float

    @property
    def range_m(self) -> float:
        """Range of the box centre along the mean bearing (the classifier's range)."""
        return float(np.median(np.linalg.norm(self.points_m[:, :2], axis=1)))
