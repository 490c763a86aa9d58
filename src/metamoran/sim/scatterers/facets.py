""":func:`facet_scatterers`: small flat patches in physical optics, whose coherent sum is a
flat plate's PO integral, near field included (Knott ch. 5).
"""

from __future__ import annotations

import numpy as np

from .aspect import _plane_axes, _roughness_amplitude_loss, _sinc, _towards_radar, _unit_rows
from .scatterer_set import ScattererSet


def facet_scatterers(
    points_m: np.ndarray,
    normals: np.ndarray,
    area_m2: np.ndarray,
    *,
    wavelength_m: float,
    reflectivity: float = 1.0,
    roughness_rms_m: float = 0.0,
) -> ScattererSet:
    """Physical-optics facets: one scatterer per small flat square patch.

    Parameters
    ----------
    points_m, normals : ndarray, shape (N, 3)
        Patch centres and outward unit normals (e.g. from
        :func:`metamoran.sim.geometry.surface_points`).
    area_m2 : ndarray, shape (N,)
        Patch areas; each patch is taken as a square of side sqrt(area).
    wavelength_m : float
        Carrier wavelength.
    reflectivity : float
        Amplitude reflection coefficient |Gamma| of the material (1 for metal).
    roughness_rms_m : float
        Surface height rms; scales the coherent return by the Ruze factor.

    Returns
    -------
    ScattererSet
        ``sqrt_rcs = -|Gamma| sqrt(4 pi) A cos(theta) sinc(k a u) sinc(k a v) / lambda``
        (the minus sign is the PEC reflection phase), zero for patches facing away.

    Notes
    -----
    Monostatic PO of a flat plate (Knott eq. 5.33): the surface integral of
    exp(j 2 k d.r) over the patch gives a^2 sinc(k a u) sinc(k a v), with u, v the
    in-plane components of the unit direction d to the radar. The patch's own phase is
    left to the radar model's exact path length, so a coherent sum over patches is the
    PO integral of the whole surface, valid in the near field as long as each patch is
    smaller than a Fresnel zone sqrt(lambda R / 2).
    """
    points_m = np.asarray(points_m, float).reshape(-1, 3)
    normals = _unit_rows(np.asarray(normals, float).reshape(-1, 3))
    side_m = np.sqrt(np.asarray(area_m2, float).reshape(-1))
    direction, _ = _towards_radar(points_m)
    cos_theta = np.einsum("ij,ij->i", direction, normals)
    axis_u, axis_v = _plane_axes(normals)
    k = 2.0 * np.pi / wavelength_m
    u = np.einsum("ij,ij->i", direction, axis_u)
    v = np.einsum("ij,ij->i", direction, axis_v)
    pattern = _sinc(k * side_m * u) * _sinc(k * side_m * v)
    coherent = _roughness_amplitude_loss(roughness_rms_m, np.clip(cos_theta, 0, 1), wavelength_m)
    amplitude = (
        -reflectivity * np.sqrt(4.0 * np.pi) * side_m**2 * np.clip(cos_theta, 0.0, None)
        * pattern * coherent / wavelength_m
    )
    return ScattererSet(points_m, amplitude.astype(complex))
