"""Clutter of the paper's test sites: building facades (:func:`make_facade`), lamp posts,
fences, long walls, trains, trees, carts (partial occluders) and the asphalt ground
(:func:`make_ground`, constant gamma).
"""

from __future__ import annotations

import numpy as np

from .. import geometry
from ..scatterers import ScattererSet, curved_panel_scatterer, cylinder_scatterers, lobe_scatterers
from ..scene import SceneObject
from .assembly import _UP, _assemble, _diffuse_on, _heading, _lateral
from .materials import (
    _ASPHALT_GAMMA,
    _BUILDING_SIGMA0,
    _FOLIAGE_SIGMA0,
    _MESH_SIGMA0,
    _PAINTED_METAL_SIGMA0,
    CONCRETE_REFLECTIVITY,
    GLASS_REFLECTIVITY,
    WOOD_REFLECTIVITY,
)


def make_facade(
    instance_id: int,
    center_m: object,
    *,
    width_m: float = 20.0,
    height_m: float = 10.0,
    depth_m: float = 8.0,
    yaw_rad: float = 0.0,
    wavelength_m: float,
    rng: np.random.Generator,
    window_pitch_m: float = 3.0,
    floor_height_m: float = 3.2,
    diffuse_spacing_m: float = 0.9,
    color_rgb: tuple[float, float, float] = (0.6, 0.55, 0.5),
) -> SceneObject:
    """A building facade: flat wall (GO mirror), window recesses (corners), rough surface.

    Notes
    -----
    - wall face: flat GO panel, concrete reflectivity 0.45 (a mirror return pi R^2
      |Gamma|^2 when the foot of the perpendicular from the radar is on the wall);
    - each window (pitch 3 m, one row per 3.2 m floor) is recessed: its four inner
      corners are trihedral-like reflectors sigma = 12 pi a^4 / lambda^2 with a drawn in
      5-12 cm (11-26 dBsm), cos^2 lobes about the wall normal; window glass a GO panel;
    - diffuse brick/concrete sigma0 = -10 dB on a 0.9 m grid.
    A 20 m facade at 20-40 m then holds 20-40 dBsm in the strongest resolution cells
    (REFERENCE.md §1).
    """
    base = np.asarray(center_m, float)
    primitives = geometry.facade_surfaces(base, width_m=width_m, height_m=height_m,
                                          depth_m=depth_m, yaw_rad=yaw_rad)
    normal = -_heading(yaw_rad)
    along = np.cross(_UP, normal)
    lam = wavelength_m
    parts = [curved_panel_scatterer(
        base + _UP * height_m / 2, normal, along, half_width_m=width_m / 2,
        half_height_m=height_m / 2, wavelength_m=lam, reflectivity=CONCRETE_REFLECTIVITY,
    )]
    n_cols = max(1, int(width_m // window_pitch_m))
    n_rows = max(1, int(height_m // floor_height_m))
    corners, sizes = [], []
    for col in range(n_cols):
        u = (col + 0.5) * width_m / n_cols - width_m / 2
        for row in range(n_rows):
            z = row * floor_height_m + 1.0
            centre = base + along * u + _UP * (z + 0.7)
            parts.append(curved_panel_scatterer(
                centre, normal, along, half_width_m=0.6, half_height_m=0.7,
                wavelength_m=lam, reflectivity=GLASS_REFLECTIVITY,
            ))
            for su in (-1, 1):
                for sv in (-1, 1):
                    corners.append(centre + along * su * 0.6 + _UP * sv * 0.7)
                    sizes.append(rng.uniform(0.05, 0.12))
    if corners:
        a = np.array(sizes)
        parts.append(lobe_scatterers(
            np.array(corners), np.tile(normal, (len(corners), 1)),
            peak_rcs_m2=12 * np.pi * a**4 / lam**2, exponent=2.0,
            phase_rad=rng.uniform(0, 2 * np.pi, len(corners)),
        ))
    parts.append(_diffuse_on(primitives, spacing_m=diffuse_spacing_m, sigma0=_BUILDING_SIGMA0,
                             rng=rng))
    return _assemble(instance_id, "building", primitives, parts, color_rgb=color_rgb)


def make_lamp_post(
    instance_id: int,
    base_m: object,
    *,
    height_m: float = 6.0,
    radius_m: float = 0.1,
    yaw_rad: float = 0.0,
    wavelength_m: float,
    rng: np.random.Generator,
    color_rgb: tuple[float, float, float] = (0.35, 0.35, 0.38),
) -> SceneObject:
    """A steel lamp post: PO cylinder segments, base flange and lamp head (label ``pole``).

    A 0.1 m-radius pole is a near-field line source at 5-60 m: its coherent return is
    the pole's Fresnel zone, pi a R-like, about 10-20 dBsm (REFERENCE.md §1). The base
    (door, flange bolts) adds a 5 dBsm lobe and the lamp head a 0 dBsm one.
    """
    base = np.asarray(base_m, float)
    primitives = geometry.lamp_post_surfaces(base, height_m=height_m, radius_m=radius_m,
                                             yaw_rad=yaw_rad)
    parts = [cylinder_scatterers(base, radius_m=radius_m, height_m=height_m,
                                 wavelength_m=wavelength_m, segment_m=0.1)]
    head = base + _heading(yaw_rad) * 1.2 + _UP * (height_m - 0.2)
    parts.append(lobe_scatterers(
        np.array([base + _UP * 0.4, head]), np.zeros((2, 3)),
        peak_rcs_m2=np.array([10 ** 0.5, 1.0]), exponent=0.0,
        phase_rad=rng.uniform(0, 2 * np.pi, 2),
    ))
    return _assemble(instance_id, "pole", primitives, parts, color_rgb=color_rgb)


def make_fence(
    instance_id: int,
    start_m: object,
    end_m: object,
    *,
    height_m: float = 1.2,
    wavelength_m: float,
    rng: np.random.Generator,
    diffuse_spacing_m: float = 0.4,
    color_rgb: tuple[float, float, float] = (0.45, 0.45, 0.42),
) -> SceneObject:
    """A metal fence: steel posts (PO cylinders) and wire-mesh panels (diffuse, -8 dB)."""
    primitives = geometry.fence_surfaces(start_m, end_m, height_m=height_m)
    parts = []
    for primitive in primitives:
        if isinstance(primitive, geometry.Cylinder):
            parts.append(cylinder_scatterers(
                primitive.base_center_m, radius_m=primitive.radius_m,
                height_m=primitive.height_m, wavelength_m=wavelength_m, segment_m=0.15,
            ))
    panels = tuple(p for p in primitives if isinstance(p, geometry.Plate))
    parts.append(_diffuse_on(panels, spacing_m=diffuse_spacing_m, sigma0=_MESH_SIGMA0, rng=rng))
    return _assemble(instance_id, "fence", primitives, parts, color_rgb=color_rgb)


def make_wall(
    instance_id: int,
    start_m: object,
    end_m: object,
    *,
    height_m: float = 2.5,
    wavelength_m: float,
    rng: np.random.Generator,
    diffuse_spacing_m: float = 0.6,
    color_rgb: tuple[float, float, float] = (0.55, 0.52, 0.48),
) -> SceneObject:
    """A long concrete wall (label ``wall``): flat GO panels per 5 m plus diffuse -10 dB."""
    start, end = np.asarray(start_m, float), np.asarray(end_m, float)
    span = end - start
    length_m = float(np.linalg.norm(span[:2]))
    along = np.array([span[0], span[1], 0.0]) / length_m
    normal = np.cross(_UP, along)
    if normal @ (-(start + end) / 2) < 0:  # face the radar
        normal = -normal
    centre = (start + end) / 2 + _UP * height_m / 2
    plate = geometry.Plate(centre, normal, length_m, height_m)
    primitives = (plate,)
    n_panels = max(1, int(np.ceil(length_m / 5.0)))
    parts = []
    for k in range(n_panels):
        c = start + along * (k + 0.5) * length_m / n_panels + _UP * height_m / 2
        parts.append(curved_panel_scatterer(
            c, normal, along, half_width_m=length_m / n_panels / 2, half_height_m=height_m / 2,
            wavelength_m=wavelength_m, reflectivity=CONCRETE_REFLECTIVITY,
        ))
    parts.append(_diffuse_on(primitives, spacing_m=diffuse_spacing_m, sigma0=_BUILDING_SIGMA0,
                             rng=rng))
    return _assemble(instance_id, "wall", primitives, parts, color_rgb=color_rgb)


def make_train(
    instance_id: int,
    center_m: object,
    *,
    yaw_rad: float = 0.0,
    length_m: float = 25.0,
    wavelength_m: float,
    rng: np.random.Generator,
    diffuse_spacing_m: float = 0.6,
    color_rgb: tuple[float, float, float] = (0.3, 0.35, 0.4),
) -> SceneObject:
    """A parked rail car (label ``train``): a long metal box with ribbed sides.

    The side is a GO metal panel per 2.5 m rib section (slight curvature +-0.05 rad),
    with door/rib corners every 2.5 m (0-10 dBsm lobes) and bogies (10 dBsm), plus the
    painted-metal diffuse floor.
    """
    base = np.asarray(center_m, float)
    width_m, height_m = 3.0, 3.8
    body = geometry.Box(base + _UP * (0.9 + height_m / 2), (length_m, width_m, height_m),
                        yaw_rad)
    primitives = (body,)
    heading, lateral = _heading(yaw_rad), _lateral(yaw_rad)
    side = lateral if lateral @ (-base) > 0 else -lateral
    parts = []
    n_ribs = max(1, int(length_m // 2.5))
    corners = []
    for k in range(n_ribs):
        u = (k + 0.5) * length_m / n_ribs - length_m / 2
        c = base + heading * u + side * width_m / 2 + _UP * (0.9 + height_m / 2)
        parts.append(curved_panel_scatterer(
            c, side, heading, half_width_m=length_m / n_ribs / 2, half_height_m=height_m / 2,
            horizontal_tilt_rad=(-0.05, 0.05), vertical_tilt_rad=(-0.1, 0.1),
            wavelength_m=wavelength_m,
        ))
        corners.append(c + heading * length_m / n_ribs / 2)
    corners = np.array(corners)
    parts.append(lobe_scatterers(
        corners, np.tile(side, (len(corners), 1)),
        peak_rcs_m2=10 ** rng.uniform(0.0, 1.0, len(corners)), exponent=2.0,
        phase_rad=rng.uniform(0, 2 * np.pi, len(corners)),
    ))
    bogies = np.array([base + heading * s * (length_m / 2 - 3) + side * width_m / 2
                       + _UP * 0.5 for s in (-1, 1)])
    parts.append(lobe_scatterers(bogies, np.tile(side, (2, 1)), peak_rcs_m2=10.0,
                                 exponent=2.0, phase_rad=rng.uniform(0, 2 * np.pi, 2)))
    parts.append(_diffuse_on(primitives, spacing_m=diffuse_spacing_m,
                             sigma0=_PAINTED_METAL_SIGMA0, rng=rng))
    return _assemble(instance_id, "train", primitives, parts, color_rgb=color_rgb)


def make_tree(
    instance_id: int,
    base_m: object,
    *,
    wavelength_m: float,
    rng: np.random.Generator,
    trunk_height_m: float = 2.5,
    trunk_radius_m: float = 0.15,
    crown_radius_m: float = 1.5,
    diffuse_spacing_m: float = 0.4,
    color_rgb: tuple[float, float, float] = (0.2, 0.45, 0.15),
) -> SceneObject:
    """A tree (label ``tree``): wooden trunk (PO cylinder, |Gamma| 0.3), crown diffuse -10 dB."""
    base = np.asarray(base_m, float)
    primitives = geometry.tree_surfaces(base, trunk_height_m=trunk_height_m,
                                        trunk_radius_m=trunk_radius_m,
                                        crown_radius_m=crown_radius_m)
    trunk, crown = primitives
    parts = [cylinder_scatterers(base, radius_m=trunk_radius_m, height_m=trunk_height_m,
                                 wavelength_m=wavelength_m, reflectivity=WOOD_REFLECTIVITY),
             _diffuse_on((crown,), spacing_m=diffuse_spacing_m, sigma0=_FOLIAGE_SIGMA0,
                         rng=rng)]
    return _assemble(instance_id, "tree", primitives, parts, color_rgb=color_rgb)


def make_cart(
    instance_id: int,
    base_m: object,
    *,
    yaw_rad: float = 0.0,
    wavelength_m: float,
    rng: np.random.Generator,
    color_rgb: tuple[float, float, float] = (0.7, 0.7, 0.72),
) -> SceneObject:
    """A shopping cart (label ``cart``), the paper's partial occluder (Sec. 7.1).

    Wire-mesh basket (diffuse -8 dB), legs and handle (PO cylinders / lobes). For radar
    occlusion a cart is partly transparent: see ``OCCLUSION_LOSS_DB_BY_LABEL`` in
    :mod:`metamoran.sim.radar_signal`.
    """
    base = np.asarray(base_m, float)
    primitives = geometry.cart_surfaces(base, yaw_rad)
    basket = primitives[0]
    parts = [_diffuse_on((basket,), spacing_m=0.1, sigma0=_MESH_SIGMA0, rng=rng)]
    for leg in primitives[1:5]:
        parts.append(cylinder_scatterers(leg.base_center_m, radius_m=leg.radius_m,
                                         height_m=leg.height_m, wavelength_m=wavelength_m,
                                         segment_m=0.1))
    return _assemble(instance_id, "cart", primitives, parts, color_rgb=color_rgb)


def make_ground(
    instance_id: int,
    *,
    ground_z_m: float,
    max_range_m: float,
    rng: np.random.Generator,
    min_range_m: float = 1.5,
    half_fov_rad: float = np.deg2rad(75.0),
    n_points: int = 1000,
) -> SceneObject:
    """Asphalt ground clutter (label ``ground``, no primitives: the scene's plane).

    ``n_points`` random patches over the annular sector in front of the radar, each
    standing for an equal share of its area, with the constant-gamma law
    sigma0 = gamma sin(psi), gamma = -15 dB (psi the grazing angle) and random phase.
    Patches are spread uniformly in log-range so every range holds a similar number of
    them (each standing for area proportional to R^2), then area-weighted exactly.
    """
    log_r = rng.uniform(np.log(min_range_m), np.log(max_range_m), n_points)
    r = np.exp(log_r)
    az = rng.uniform(-half_fov_rad, half_fov_rad, n_points)
    points = np.column_stack([r * np.sin(az), r * np.cos(az), np.full(n_points, ground_z_m)])
    # area per point: sector area density r dr daz over a log-uniform density in r
    d_log_r = np.log(max_range_m / min_range_m)
    area = r**2 * d_log_r * 2 * half_fov_rad / n_points
    grazing = np.arctan2(-ground_z_m, r)
    sigma = _ASPHALT_GAMMA * np.sin(grazing) * area
    amplitude = np.sqrt(sigma) * np.exp(1j * rng.uniform(0, 2 * np.pi, n_points))
    return SceneObject(instance_id=instance_id, label="ground", primitives=(),
                       scatterers=ScattererSet(points, amplitude), color_rgb=(0.3, 0.3, 0.3))
