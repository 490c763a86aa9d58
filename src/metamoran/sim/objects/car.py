"""The car (:func:`make_car`, ~4.5 x 1.8 x 1.5 m): GO body panels and cabin glass, wheels
and wheel housings, bumper corners, mirrors, grille, underbody, PO licence plates and
diffuse bodywork (Buhren & Yang 2006; Schuler et al. 2008).
"""

from __future__ import annotations

import numpy as np

from .. import geometry
from ..scatterers import ScattererSet, curved_panel_scatterer, facet_scatterers, lobe_scatterers
from ..scene import SceneObject
from .assembly import (
    _EDGE_FACET_M,
    _UP,
    _assemble,
    _diffuse_on,
    _heading,
    _horizontal_range_m,
    _lateral,
    _po_spacing_m,
    _rect_facets,
    _velocity,
)
from .materials import _PAINTED_METAL_SIGMA0, GLASS_REFLECTIVITY, METAL_REFLECTIVITY


def make_car(
    instance_id: int,
    center_m: object,
    *,
    yaw_rad: float = 0.0,
    velocity_mps: object = None,
    wavelength_m: float,
    rng: np.random.Generator,
    of_interest: bool = True,
    length_m: float = 4.5,
    width_m: float = 1.8,
    height_m: float = 1.5,
    diffuse_spacing_m: float | None = None,
    color_rgb: tuple[float, float, float] = (0.55, 0.1, 0.1),
) -> SceneObject:
    """A passenger car: body panels (GO), wheels, corners, plates, diffuse skin.

    Parameters
    ----------
    instance_id : int
        Scene id.
    center_m : array_like, shape (3,)
        Centre of the footprint on the ground.
    yaw_rad : float
        Heading (0 = driving away from the radar).
    velocity_mps : array_like, shape (3,), optional
        Constant velocity (zero: parked).
    wavelength_m : float
        Radar wavelength (``config.wavelength_m``).
    rng : numpy.random.Generator
        Phases of the diffuse and compact scatterers.
    of_interest : bool
        False for parked out-of-interest cars (clutter).
    length_m, width_m, height_m : float
        Size (sim-camera's :func:`~metamoran.sim.geometry.car_surfaces` boxes).
    diffuse_spacing_m : float, optional
        Grid of the diffuse skin scatterers: 0.25 m for a car of interest within 60 m,
        0.4 m for clutter cars and beyond 60 m (where a 30-60 cm x 1.4 deg cell holds
        many of them anyway); the mean diffuse power does not depend on it.
    color_rgb : tuple
        Paint colour for the camera.

    Returns
    -------
    SceneObject
        Label ``car``.

    Notes
    -----
    Scattering centres (Buhren & Yang 2006; Schuler et al. 2008):

    - four curved body panels (GO specular points, :func:`curved_panel_scatterer`):
      door skins are nearly flat in plan (normal turns +-0.05 rad over the length,
      radius 45 m) and gently curved in section (-0.1..+0.15 rad over 0.75 m, radius
      3 m); front and rear are round (+-0.6 / +-0.5 rad across the width). Broadside
      this gives pi R1 R2 ~ 26 dBsm far away (the broadside "flash") and ~13 dBsm at
      4 m (finite-range GO: a near mirror), end-on ~7 dBsm;
    - cabin glass (reflectivity 0.5) with tumblehome 0.2..0.5 rad, windscreen and rear
      window ~1 rad: seldom specular from a ground-level radar;
    - wheels (0 dBsm, cos^4 lobe about the side normal), wheel-housing cavities
      (5 dBsm, cos^6), bumper corners (-5 dBsm), mirrors, grille and rear underbody;
    - licence plates as PO facets (0.52 x 0.11 m, tilted 3 deg down, 0.3 mm emboss);
    - diffuse painted-metal floor, sigma0 = -15 dB, on every face (0.25 m grid).
    """
    base = np.asarray(center_m, float)
    heading, lateral = _heading(yaw_rad), _lateral(yaw_rad)
    velocity = _velocity(velocity_mps)
    primitives = geometry.car_surfaces(
        base, yaw_rad, length_m=length_m, width_m=width_m, height_m=height_m
    )
    clearance_m, body_top_m = 0.15, 0.6 * height_m
    body_mid_m = 0.5 * (clearance_m + body_top_m)
    body_half_h = 0.5 * (body_top_m - clearance_m)
    half_l, half_w = length_m / 2, width_m / 2
    lam = wavelength_m
    parts: list[ScattererSet] = []

    def panel(center, normal, axis, hw, hh, tilt_h, tilt_v, refl=METAL_REFLECTIVITY):
        parts.append(curved_panel_scatterer(
            center, normal, axis, half_width_m=hw, half_height_m=hh,
            horizontal_tilt_rad=tilt_h, vertical_tilt_rad=tilt_v, wavelength_m=lam,
            reflectivity=refl,
        ))

    body_centre = base + _UP * body_mid_m
    for side in (1.0, -1.0):
        panel(body_centre + side * lateral * half_w, side * lateral, heading,
              half_l, body_half_h, (-0.05, 0.05), (-0.1, 0.15))
    panel(body_centre + heading * half_l, heading, lateral, half_w, body_half_h,
          (-0.6, 0.6), (-0.2, 0.6))
    panel(body_centre - heading * half_l, -heading, lateral, half_w, body_half_h,
          (-0.5, 0.5), (-0.2, 0.5))
    cabin_height = height_m - body_top_m
    cabin_centre = base - heading * 0.05 * length_m + _UP * (body_top_m + cabin_height / 2)
    for side in (1.0, -1.0):
        panel(cabin_centre + side * lateral * 0.45 * width_m, side * lateral, heading,
              0.275 * length_m, cabin_height / 2, (-0.15, 0.15), (0.2, 0.5),
              GLASS_REFLECTIVITY)
    panel(cabin_centre + heading * 0.275 * length_m, heading, lateral, 0.45 * width_m,
          cabin_height / 2, (-0.3, 0.3), (0.9, 1.1), GLASS_REFLECTIVITY)
    panel(cabin_centre - heading * 0.275 * length_m, -heading, lateral, 0.45 * width_m,
          cabin_height / 2, (-0.3, 0.3), (0.7, 0.9), GLASS_REFLECTIVITY)

    # compact features: wheels, housings, corners, mirrors, grille, underbody
    wheel_z = 0.33
    axle_x = half_l - 0.8
    points, axes, peaks = [], [], []
    for sl in (1.0, -1.0):
        for sw in (1.0, -1.0):
            centre = base + heading * sl * axle_x + lateral * sw * half_w + _UP * wheel_z
            points += [centre, centre + _UP * 0.3]
            axes += [sw * lateral, sw * lateral]
            peaks += [(1.0, 4.0), (3.0, 6.0)]
            corner = base + heading * sl * 0.97 * half_l + lateral * sw * 0.92 * half_w
            points.append(corner + _UP * body_mid_m)
            axes.append((sl * heading + sw * lateral) / np.sqrt(2))
            peaks.append((0.3, 2.0))
            mirror = base + heading * (half_l - 1.5) + lateral * sw * (half_w + 0.1)
            points.append(mirror + _UP * (body_top_m + 0.1))
            axes.append(heading)
            peaks.append((0.3, 2.0))
    points.append(base + heading * half_l + _UP * body_mid_m)
    axes.append(heading)
    peaks.append((2.0, 3.0))
    points.append(base - heading * 0.8 * half_l + _UP * 0.3)
    axes.append(-heading)
    peaks.append((1.0, 2.0))
    points, axes = np.array(points), np.array(axes)
    for exponent in sorted({q for _, q in peaks}):
        sel = np.array([q == exponent for _, q in peaks])
        parts.append(lobe_scatterers(
            points[sel], axes[sel], peak_rcs_m2=np.array([s for s, _ in peaks])[sel],
            exponent=exponent, phase_rad=rng.uniform(0, 2 * np.pi, int(sel.sum())),
        ))

    # licence plates (PO facets), tilted 3 degrees downwards
    for sl in (1.0, -1.0):
        tilt = np.deg2rad(3.0)
        normal = sl * heading * np.cos(tilt) - _UP * np.sin(tilt)
        centre = base + heading * sl * (half_l + 0.005) + _UP * 0.5
        pts, nrm, area = _rect_facets(centre, normal, lateral, width_m=0.52, height_m=0.11,
                                      spacing_m=_po_spacing_m(centre, lam,
                                                              largest_m=_EDGE_FACET_M))
        parts.append(facet_scatterers(pts, nrm, area, wavelength_m=lam,
                                      reflectivity=METAL_REFLECTIVITY, roughness_rms_m=3e-4))

    far = _horizontal_range_m(base) > 60.0
    spacing = diffuse_spacing_m or (0.4 if not of_interest or far else 0.25)
    parts.append(_diffuse_on(primitives, spacing_m=spacing, sigma0=_PAINTED_METAL_SIGMA0,
                             rng=rng))
    return _assemble(instance_id, "car", primitives, parts, color_rgb=color_rgb,
                     velocity_mps=velocity, of_interest=of_interest)
