"""Which moving detections are one mover: :func:`mover_groups`.

A walker near the radar is several detections, one per Doppler line of its limbs, torso
and clothing, at the same range and azimuth (within a resolution cell) and within its
gait's velocity spread; a car can be several too (wheels, body). ``result.json`` lists
detections (CAPTURE_FORMAT); each entry's ``mover`` says which group it belongs to.
"""

from __future__ import annotations

import math

import numpy as np

from ...radar.array import AntennaArray
from ...radar.config import RadarConfig
from .detect import GAIT_HALF_WIDTH_MPS
from .record import MovingDetection

__all__ = ["mover_groups"]


def mover_groups(
    detections: list[MovingDetection],
    config: RadarConfig,
    array: AntennaArray,
    *,
    range_bins: float = 2.0,
    beam_widths: float = 2.0,
    velocity_spread_mps: float = 2.0 * GAIT_HALF_WIDTH_MPS,
) -> list[int]:
    """Group index of each detection: the connected groups of detections that lie
    within ``range_bins`` range bins, ``beam_widths`` azimuth beam widths and
    ``velocity_spread_mps`` of another of the group.

    Parameters
    ----------
    detections : list of MovingDetection
        :func:`~metamoran.fusion.moving.detect_moving`'s output.
    config : RadarConfig
        Range bin (``range_resolution_m``) and wavelength of the capture.
    array : AntennaArray
        Its azimuth aperture sets the beam width, ``lambda / D`` in sine of azimuth.
    range_bins, beam_widths : float
        The range and azimuth tolerances: 2 and 2, the tolerance inside which the
        Doppler-integrating detector counts a detection as a coherent one's
        (:func:`metamoran.fusion.moving.integrated._unexplained`).
    velocity_spread_mps : float
        Largest velocity step within a group: a walker's Doppler spread,
        ``2 GAIT_HALF_WIDTH_MPS`` (3 m/s).

    Returns
    -------
    list of int
        Per detection its group, numbered from 0 in the order the groups first appear
        (the detections come strongest first, so group 0 holds the strongest).

    Notes
    -----
    Single linkage: :class:`sklearn.cluster.DBSCAN` with ``min_samples=1`` and
    ``eps=1`` under the Chebyshev metric on (range / range tolerance, sin(azimuth) /
    azimuth tolerance, velocity / ``velocity_spread_mps``), i.e. the connected
    components of the graph linking two detections inside all three tolerances.
    Velocities are the alias-resolved ones; a wrongly resolved alias splits a group.
    """
    if not detections:
        return []
    from sklearn.cluster import DBSCAN

    aperture_m = array.azimuth_ula()[0].size * array.element_spacing_m
    scale = np.array([range_bins * config.range_resolution_m,
                      beam_widths * config.wavelength_m / aperture_m, velocity_spread_mps])
    features = np.array([[d.range_m, math.sin(d.azimuth_rad), d.velocity_mps]
                         for d in detections]) / scale
    labels = DBSCAN(eps=1.0, min_samples=1, metric="chebyshev").fit(features).labels_
    order = {label: k for k, label in enumerate(dict.fromkeys(labels.tolist()))}
    return [order[label] for label in labels.tolist()]
