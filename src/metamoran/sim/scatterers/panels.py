""":func:`curved_panel_scatterer`: a smooth doubly-curved panel in geometrical optics, one
specular point with the finite-range GO RCS of principal radii R1, R2 (Knott ch. 5).
"""

from __future__ import annotations

import numpy as np

from .aspect import _towards_radar, _unit_rows
from .scatterer_set import ScattererSet


def _go_rcs_m2(range_m: float, radius_1_m: float, radius_2_m: float) -> float:
    """Monostatic GO RCS of a convex surface seen from a point source at ``range_m``.

    The reflected ray tube from a source at R off a surface with principal radii R_i
    has caustic distances rho_i = 1 / (1/R + 2/R_i); the power back at the source equals
    the radar equation with sigma = 4 pi R^2 rho_1 rho_2 / ((rho_1 + R)(rho_2 + R)).
    Limits: pi R1 R2 far away (Knott eq. 6.9), pi R^2 for a flat mirror (R_i = inf).
    """
    rho = []
    for radius_m in (radius_1_m, radius_2_m):
        rho.append(range_m if np.isinf(radius_m) else 1.0 / (1.0 / range_m + 2.0 / radius_m))
    return 4.0 * np.pi * range_m**2 * rho[0] * rho[1] / ((rho[0] + range_m) * (rho[1] + range_m))


def curved_panel_scatterer(
    center_m: np.ndarray,
    normal: np.ndarray,
    horizontal_axis: np.ndarray,
    *,
    half_width_m: float,
    half_height_m: float,
    horizontal_tilt_rad: tuple[float, float] = (0.0, 0.0),
    vertical_tilt_rad: tuple[float, float] = (0.0, 0.0),
    wavelength_m: float,
    reflectivity: float = 1.0,
) -> ScattererSet:
    """The specular point of a smooth panel whose normal turns across its extent (GO).

    Parameters
    ----------
    center_m : array_like, shape (3,)
        Panel centre (on the object's surface).
    normal : array_like, shape (3,)
        Outward normal at the centre.
    horizontal_axis : array_like, shape (3,)
        In-plane unit axis along the panel's width (the vertical axis completes it).
    half_width_m, half_height_m : float
        Half extents along the two axes.
    horizontal_tilt_rad, vertical_tilt_rad : (float, float)
        Normal tilt at the (negative, positive) ends of each axis, towards that axis;
        e.g. a car side bulging in plan view has (-0.28, 0.28). The tilt is linear in
        position (constant curvature), so the radii are extent / tilt span (inf if flat).
    wavelength_m : float
        Carrier wavelength (Fresnel-zone width of the shadow boundary).
    reflectivity : float
        Amplitude reflection coefficient (1 metal, ~0.5 glass or concrete).

    Returns
    -------
    ScattererSet
        One centre at the specular point (clamped to the panel), with the finite-range
        GO RCS ``4 pi R^2 rho1 rho2 / ((rho1+R)(rho2+R))``, ``rho_i = 1/(1/R + 2/R_i)``,
        times |Gamma|^2, times exp(-(e/w_F)^2) when the specular point falls a distance
        e outside the panel (w_F = sqrt(lambda R / 2), the first Fresnel zone radius:
        beyond it only edge diffraction, modelled by separate lobe scatterers, remains).
        The RCS never exceeds the PO far-field maximum 4 pi A^2 / lambda^2.

    Notes
    -----
    Knott ch. 6 (specular GO scattering from doubly curved surfaces). The specular point
    moves with aspect (along the panel), as on real car bodies.
    """
    center = np.asarray(center_m, float)
    normal = _unit_rows(np.asarray(normal, float)[None])[0]
    axis_h = _unit_rows(np.asarray(horizontal_axis, float)[None])[0]
    axis_v = np.cross(normal, axis_h)
    if axis_v[2] < 0:
        axis_v = -axis_v
    direction, range_m = _towards_radar(center[None])
    direction, range_m = direction[0], float(range_m[0])
    d_n, d_h, d_v = direction @ normal, direction @ axis_h, direction @ axis_v
    if d_n <= 0:
        return ScattererSet(np.zeros((0, 3)), np.zeros(0, complex))
    angle_h = np.arctan2(d_h, d_n)
    angle_v = np.arctan2(d_v, np.hypot(d_n, d_h))
    offsets, excess, radii = [], [], []
    for angle, (lo, hi), half in (
        (angle_h, horizontal_tilt_rad, half_width_m),
        (angle_v, vertical_tilt_rad, half_height_m),
    ):
        span = hi - lo
        if span <= 1e-9:  # flat along this axis: the foot of the perpendicular
            radius = np.inf
            position = range_m * np.tan(angle)
        else:
            radius = 2.0 * half / span
            position = -half + (angle - lo) / span * 2.0 * half
        clamped = float(np.clip(position, -half, half))
        offsets.append(clamped)
        excess.append(abs(position - clamped))
        radii.append(radius)
    point = center + axis_h * offsets[0] + axis_v * offsets[1]
    distance = float(np.linalg.norm(point))
    sigma = _go_rcs_m2(distance, radii[0], radii[1]) * reflectivity**2
    area = 4.0 * half_width_m * half_height_m
    sigma = min(sigma, 4.0 * np.pi * area**2 / wavelength_m**2 * reflectivity**2)
    fresnel_m = np.sqrt(wavelength_m * distance / 2.0)
    sigma *= np.exp(-(excess[0] ** 2 + excess[1] ** 2) / fresnel_m**2)
    return ScattererSet(point[None], np.array([-np.sqrt(sigma)], complex))
