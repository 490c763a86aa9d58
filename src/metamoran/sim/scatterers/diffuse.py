""":func:`diffuse_scatterers`: rough-surface backscatter sigma0 A cos^2(theta) with a
random phase per patch (speckle; Ulaby & Dobson).
"""

from __future__ import annotations

import numpy as np

from .aspect import _towards_radar, _unit_rows
from .scatterer_set import ScattererSet


def diffuse_scatterers(
    points_m: np.ndarray,
    normals: np.ndarray,
    area_m2: np.ndarray,
    *,
    sigma0: float,
    rng: np.random.Generator,
) -> ScattererSet:
    """Rough-surface (diffuse) backscatter: sigma0 A cos^2(theta), random phase per patch.

    Parameters
    ----------
    points_m, normals : ndarray, shape (N, 3)
        Patch centres and outward normals.
    area_m2 : ndarray, shape (N,)
        Area each patch stands for.
    sigma0 : float
        Normalised backscatter coefficient at normal incidence (m^2/m^2, linear).
    rng : numpy.random.Generator
        Draws the uniform scattering phase of each patch (fixed for a scene).

    Returns
    -------
    ScattererSet
        Zero for patches facing away from the radar.

    Notes
    -----
    A Lambertian-like law sigma0(theta) = sigma0 cos^2(theta) (Ulaby & Dobson, ch. 2);
    independent uniform phases make the patches add in power on average, so the mean
    RCS of an area does not depend on how finely it is sampled.
    """
    points_m = np.asarray(points_m, float).reshape(-1, 3)
    normals = _unit_rows(np.asarray(normals, float).reshape(-1, 3))
    direction, _ = _towards_radar(points_m)
    cos_theta = np.clip(np.einsum("ij,ij->i", direction, normals), 0.0, None)
    phase = rng.uniform(0.0, 2.0 * np.pi, len(points_m))
    amplitude = np.sqrt(sigma0 * np.asarray(area_m2, float).reshape(-1)) * cos_theta
    return ScattererSet(points_m, amplitude * np.exp(1j * phase))
