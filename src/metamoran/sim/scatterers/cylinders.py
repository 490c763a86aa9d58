""":func:`cylinder_scatterers`: vertical poles and trunks as short cylinder segments, each
with the PO pattern of a finite cylinder (Knott ch. 5).
"""

from __future__ import annotations

import numpy as np

from .aspect import _sinc, _towards_radar
from .scatterer_set import ScattererSet


def cylinder_scatterers(
    base_m: np.ndarray,
    *,
    radius_m: float,
    height_m: float,
    wavelength_m: float,
    segment_m: float = 0.1,
    reflectivity: float = 1.0,
) -> ScattererSet:
    """A vertical cylinder (pole, trunk, post) as short PO cylinder segments.

    Parameters
    ----------
    base_m : array_like, shape (3,)
        Centre of the bottom face.
    radius_m, height_m : float
        Cylinder size.
    wavelength_m : float
        Carrier wavelength.
    segment_m : float
        Segment length; keep below the Fresnel zone sqrt(lambda R / 2) at the closest
        range so the coherent sum stays a valid PO integral.
    reflectivity : float
        Amplitude reflection coefficient (1 metal, ~0.3 wood).

    Returns
    -------
    ScattererSet
        One centre per segment on the side facing the radar, with
        ``sigma = 2 pi a l^2 / lambda cos(el) sinc^2(k l sin(el))`` (Knott eq. 5.38, a
        finite cylinder of length l tilted by el from broadside).
    """
    base = np.asarray(base_m, float)
    n_segments = max(1, int(np.ceil(height_m / segment_m)))
    length_m = height_m / n_segments
    z = base[2] + (np.arange(n_segments) + 0.5) * length_m
    axis_points = np.column_stack([np.full(n_segments, base[0]), np.full(n_segments, base[1]), z])
    horizontal = -axis_points[:, :2]
    horizontal /= np.maximum(np.linalg.norm(horizontal, axis=1, keepdims=True), 1e-9)
    points = axis_points.copy()
    points[:, :2] += horizontal * radius_m
    direction, _ = _towards_radar(points)
    sin_el = direction[:, 2]
    cos_el = np.sqrt(np.clip(1.0 - sin_el**2, 0.0, 1.0))
    k = 2.0 * np.pi / wavelength_m
    sigma = (
        2.0 * np.pi * radius_m * length_m**2 / wavelength_m * cos_el
        * _sinc(k * length_m * sin_el) ** 2
    )
    return ScattererSet(points, (-reflectivity * np.sqrt(sigma)).astype(complex))
