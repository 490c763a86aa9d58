"""Which moving detections are one mover: :func:`mover_groups`.

A walker near the radar is several detections, one per Doppler line of its limbs, torso
and clothing, at one range and azimuth (within a resolution cell) but spread in
velocity; a car can be several too (wheels, body corners), at one velocity but spread
over its length in range. ``result.json`` lists detections (CAPTURE_FORMAT); each
entry's ``mover`` says which group it belongs to.
"""

from __future__ import annotations

import numpy as np

from ...radar.array import AntennaArray
from ...radar.config import RadarConfig
from .angles import _beam_width_sin
from .detect import GAIT_HALF_WIDTH_MPS
from .record import MovingDetection

__all__ = ["RIGID_MOVER_LENGTH_M", "mover_groups"]


RIGID_MOVER_LENGTH_M = 5.0
"""Longest rigid mover whose detections :func:`mover_groups` joins at one velocity,
metres: a car, about 4.5 m long (issue 3's scene model; the simulator's ``make_car``)."""


def mover_groups(
    detections: list[MovingDetection],
    config: RadarConfig,
    array: AntennaArray,
    *,
    range_bins: float = 2.0,
    beam_widths: float = 2.0,
    velocity_spread_mps: float = 2.0 * GAIT_HALF_WIDTH_MPS,
    rigid_length_m: float = RIGID_MOVER_LENGTH_M,
    rigid_velocity_bins: float = 2.0,
) -> list[int]:
    """Group index of each detection: the connected groups of detections linked to
    another of the group.

    Two detections within ``beam_widths`` azimuth beam widths are linked when they are
    either within ``range_bins`` range bins and ``velocity_spread_mps`` (a walker's
    Doppler lines) or within ``rigid_length_m`` and ``rigid_velocity_bins`` velocity
    bins (the scattering centres of one rigid body, e.g. a car's front and rear).

    Parameters
    ----------
    detections : list of MovingDetection
        :func:`~metamoran.fusion.moving.detect_moving`'s output.
    config : RadarConfig
        Range bin (``range_resolution_m``), velocity bin (``velocity_resolution_mps``)
        and wavelength of the capture.
    array : AntennaArray
        Its azimuth aperture ``D`` sets the beam width, ``lambda / D`` in sine of
        azimuth.
    range_bins, beam_widths : float
        2 and 2: the tolerance inside which the Doppler-integrating detector counts a
        detection as a coherent one's (:func:`metamoran.fusion.moving.integrated._unexplained`).
    velocity_spread_mps : float
        Largest velocity step between linked detections of a walker,
        ``2 GAIT_HALF_WIDTH_MPS`` (3 m/s).
    rigid_length_m : float
        :data:`RIGID_MOVER_LENGTH_M`.
    rigid_velocity_bins : float
        Velocity tolerance of a rigid body's centres, in velocity bins.

    Returns
    -------
    list of int
        Per detection its group, numbered from 0 in the order the groups first appear
        (the detections come strongest first, so group 0 holds the strongest).

    Notes
    -----
    Single linkage: the connected components
    (:func:`scipy.sparse.csgraph.connected_components`) of the graph of links.
    Velocities are the alias-resolved ones; a wrongly resolved alias splits a group.
    """
    if not detections:
        return []
    from scipy.sparse.csgraph import connected_components

    range_m = np.array([d.range_m for d in detections])
    sin_azimuth = np.sin([d.azimuth_rad for d in detections])
    velocity_mps = np.array([d.velocity_mps for d in detections])
    range_gap = np.abs(range_m[:, None] - range_m[None, :])
    velocity_gap = np.abs(velocity_mps[:, None] - velocity_mps[None, :])
    beside = (np.abs(sin_azimuth[:, None] - sin_azimuth[None, :])
              <= beam_widths * _beam_width_sin(config, array))
    walker = ((range_gap <= range_bins * config.range_resolution_m)
              & (velocity_gap <= velocity_spread_mps))
    rigid = ((range_gap <= rigid_length_m)
             & (velocity_gap <= rigid_velocity_bins * config.velocity_resolution_mps))
    _, labels = connected_components(beside & (walker | rigid), directed=False)
    order = {label: k for k, label in enumerate(dict.fromkeys(labels.tolist()))}
    return [order[label] for label in labels.tolist()]
