""":func:`lobe_scatterers`: compact features (wheels, corners, window reflectors) with a
peak RCS and a cos^q lobe.
"""

from __future__ import annotations

import numpy as np

from .aspect import _towards_radar, _unit_rows
from .scatterer_set import ScattererSet


def lobe_scatterers(
    points_m: np.ndarray,
    axes: np.ndarray,
    *,
    peak_rcs_m2: np.ndarray | float,
    exponent: float,
    phase_rad: np.ndarray | float = 0.0,
) -> ScattererSet:
    """Compact features with a broad lobe: sigma = sigma_peak max(cos(angle to axis), 0)^q.

    Parameters
    ----------
    points_m : ndarray, shape (N, 3)
        Feature positions.
    axes : ndarray, shape (N, 3)
        Direction of each lobe's maximum (a zero vector: isotropic).
    peak_rcs_m2 : float or ndarray
        RCS on the lobe axis.
    exponent : float
        q; the half-power half-width is arccos(0.5 ** (1/q)) (q = 2: 45 deg).
    phase_rad : float or ndarray
        Scattering phase of each feature.

    Notes
    -----
    Corner reflectors (trihedral sigma = 12 pi a^4 / lambda^2), wheel housings, bumper
    corners and edges are the scattering centres of car models such as Buhren & Yang
    (2006) and Schuler et al. (2008); their lobes are tens of degrees wide.
    """
    points_m = np.asarray(points_m, float).reshape(-1, 3)
    axes = np.asarray(axes, float).reshape(-1, 3)
    direction, _ = _towards_radar(points_m)
    isotropic = np.linalg.norm(axes, axis=1) < 1e-9
    cos_angle = np.einsum("ij,ij->i", direction, _unit_rows(axes))
    pattern = np.where(isotropic, 1.0, np.clip(cos_angle, 0.0, None) ** exponent)
    peak = np.broadcast_to(np.asarray(peak_rcs_m2, float), (len(points_m),))
    phase = np.broadcast_to(np.asarray(phase_rad, float), (len(points_m),))
    return ScattererSet(points_m, np.sqrt(peak * pattern) * np.exp(1j * phase))
