"""The composite objects of the simulator, as tuples of primitives with the
dimensions of the paper's objects (Sec. 8): :func:`car_surfaces`, :func:`person_surfaces`,
:func:`stop_sign_surfaces`, :func:`cart_surfaces` (the partial occluder) and the clutter
(:func:`facade_surfaces`, :func:`fence_surfaces`, :func:`lamp_post_surfaces`,
:func:`tree_surfaces`).
"""

from __future__ import annotations

import numpy as np

from .primitives import _UP, Box, Cylinder, Disc, Plate, Sphere, _vec3, heading_vector


def _ground_point(base_m: object) -> np.ndarray:
    return _vec3(base_m, "base_m")


def car_surfaces(
    center_m: object,
    yaw_rad: float = 0.0,
    *,
    length_m: float = 4.5,
    width_m: float = 1.8,
    height_m: float = 1.5,
) -> tuple:
    """A passenger car: a lower body box and a cabin box.

    Parameters
    ----------
    center_m : array_like, shape (3,)
        Centre of the car's footprint **on the ground** (z = ground height).
    yaw_rad : float
        Heading (azimuth convention: 0 drives away from the radar along +y).
    length_m, width_m, height_m : float
        Overall size; defaults are a mid-size sedan (≈4.5 × 1.8 × 1.5 m).

    Returns
    -------
    tuple of Box
        Body (ground clearance 0.15 m to 0.6 height, full length and width) and cabin
        (55 % of the length, 90 % of the width, set 5 % of the length rearward).
    """
    base = _ground_point(center_m)
    heading = heading_vector(yaw_rad)
    clearance_m = 0.15
    body_top_m = 0.6 * height_m
    body = Box(
        base + _UP * (clearance_m + body_top_m) / 2,
        (length_m, width_m, body_top_m - clearance_m),
        yaw_rad,
    )
    cabin_height_m = height_m - body_top_m
    cabin = Box(
        base - heading * 0.05 * length_m + _UP * (body_top_m + cabin_height_m / 2),
        (0.55 * length_m, 0.9 * width_m, cabin_height_m),
        yaw_rad,
    )
    return (body, cabin)


def person_surfaces(
    base_m: object, *, height_m: float = 1.75, yaw_rad: float = 0.0, width_m: float = 0.5
) -> tuple:
    """A standing person of ``height_m`` (≈1.75 m) and shoulder width ``width_m``.

    ``base_m`` is the point between the feet on the ground; ``yaw_rad`` the facing
    direction. Legs, torso, arms and head are vertical cylinders (legs 49 %, torso to
    82 %, head 13 % of the height; anthropometric proportions).
    """
    base = _ground_point(base_m)
    lateral = np.cross(heading_vector(yaw_rad), _UP)
    leg_height_m = 0.49 * height_m
    torso_top_m = 0.82 * height_m
    head_height_m = 0.13 * height_m
    arm_radius_m = 0.05 * width_m / 0.5
    torso_radius_m = width_m / 2 - 2 * arm_radius_m
    leg_radius_m = 0.18 * width_m
    parts = [
        Cylinder(base + side * lateral * leg_radius_m * 1.05, leg_radius_m, leg_height_m)
        for side in (-1.0, 1.0)
    ]
    parts.append(Cylinder(base + _UP * leg_height_m, torso_radius_m, torso_top_m - leg_height_m))
    arm_offset_m = width_m / 2 - arm_radius_m
    arm_length_m = 0.36 * height_m
    for side in (-1.0, 1.0):
        parts.append(Cylinder(
            base + side * lateral * arm_offset_m + _UP * (torso_top_m - arm_length_m),
            arm_radius_m, arm_length_m,
        ))
    neck_m = height_m - torso_top_m - head_height_m
    parts.append(Cylinder(base + _UP * torso_top_m, 0.4 * torso_radius_m, neck_m + 0.01))
    parts.append(Cylinder(
        base + _UP * (height_m - head_height_m), 0.55 * torso_radius_m, head_height_m
    ))
    return tuple(parts)


def stop_sign_surfaces(
    base_m: object,
    yaw_rad: float = 0.0,
    *,
    across_flats_m: float = 0.762,
    mounting_height_m: float = 2.1,
    pole_radius_m: float = 0.03,
) -> tuple:
    """A stop sign: octagonal plate of ``across_flats_m`` (0.762 m, as in the paper, Sec.
    9.1) whose bottom edge is ``mounting_height_m`` (2.1 m, MUTCD 2A.18 urban minimum)
    above the ground, on a round pole.

    ``yaw_rad = 0`` turns the face towards the radar (face normal −y); positive yaw
    rotates it about the vertical like a heading.
    """
    base = _ground_point(base_m)
    face_normal = -heading_vector(yaw_rad)
    sign_center = base + _UP * (mounting_height_m + across_flats_m / 2)
    behind_m = pole_radius_m + 0.01
    plate = Disc(sign_center, face_normal, across_flats_m / 2, n_sides=8)
    pole = Cylinder(
        base - face_normal * behind_m, pole_radius_m, mounting_height_m + across_flats_m / 2
    )
    return (plate, pole)


def facade_surfaces(
    center_m: object,
    *,
    width_m: float = 20.0,
    height_m: float = 10.0,
    depth_m: float = 8.0,
    yaw_rad: float = 0.0,
) -> tuple:
    """A building: a box whose front face (``width_m`` × ``height_m``) faces ``-heading``.

    ``center_m`` is the centre of the front face's bottom edge, on the ground; the
    building extends ``depth_m`` along the heading ``yaw_rad`` (0: away from the radar).
    """
    base = _ground_point(center_m)
    heading = heading_vector(yaw_rad)
    center = base + heading * depth_m / 2 + _UP * height_m / 2
    return (Box(center, (depth_m, width_m, height_m), yaw_rad),)


def fence_surfaces(
    start_m: object,
    end_m: object,
    *,
    height_m: float = 1.2,
    post_spacing_m: float = 2.5,
    post_radius_m: float = 0.04,
) -> tuple:
    """A fence from ``start_m`` to ``end_m`` (ground points): solid panels between posts."""
    start = _ground_point(start_m)
    end = _ground_point(end_m)
    span = end - start
    length_m = float(np.linalg.norm(span[:2]))
    if length_m == 0:
        raise ValueError("fence start_m and end_m must differ horizontally")
    along = np.array([span[0], span[1], 0.0]) / length_m
    normal = np.cross(_UP, along)
    n_panels = max(1, int(np.ceil(length_m / post_spacing_m)))
    panel_m = length_m / n_panels
    parts: list = []
    for k in range(n_panels + 1):
        parts.append(Cylinder(start + along * k * panel_m, post_radius_m, height_m + 0.05))
    for k in range(n_panels):
        center = start + along * (k + 0.5) * panel_m + _UP * height_m / 2
        parts.append(Plate(center, normal, panel_m - 2 * post_radius_m, height_m))
    return tuple(parts)


def lamp_post_surfaces(
    base_m: object, *, height_m: float = 6.0, radius_m: float = 0.1, yaw_rad: float = 0.0
) -> tuple:
    """A lamp post: a pole of ``height_m`` and an arm with a lamp head along ``yaw_rad``."""
    base = _ground_point(base_m)
    heading = heading_vector(yaw_rad)
    arm_m = 1.2
    pole = Cylinder(base, radius_m, height_m)
    arm = Box(base + heading * arm_m / 2 + _UP * (height_m - 0.1), (arm_m, 0.08, 0.08), yaw_rad)
    head = Box(base + heading * arm_m + _UP * (height_m - 0.2), (0.6, 0.3, 0.15), yaw_rad)
    return (pole, arm, head)


def tree_surfaces(
    base_m: object, *, trunk_height_m: float = 2.5, trunk_radius_m: float = 0.15,
    crown_radius_m: float = 1.5,
) -> tuple:
    """A tree: trunk cylinder and a spherical crown sitting on it."""
    base = _ground_point(base_m)
    trunk = Cylinder(base, trunk_radius_m, trunk_height_m + 0.2 * crown_radius_m)
    crown = Sphere(base + _UP * (trunk_height_m + crown_radius_m * 0.8), crown_radius_m)
    return (trunk, crown)


def cart_surfaces(
    base_m: object, yaw_rad: float = 0.0, *, length_m: float = 0.9, width_m: float = 0.55,
    height_m: float = 1.0,
) -> tuple:
    """A shopping cart (the paper's partial occluder, Sec. 7): basket box on four legs
    and a handle bar. ``base_m`` is the footprint centre on the ground."""
    base = _ground_point(base_m)
    heading = heading_vector(yaw_rad)
    lateral = np.cross(heading, _UP)
    basket_bottom_m = 0.4 * height_m
    basket = Box(
        base + _UP * (basket_bottom_m + height_m) / 2,
        (length_m, width_m, height_m - basket_bottom_m),
        yaw_rad,
    )
    legs = [
        Cylinder(
            base + heading * sl * (length_m / 2 - 0.05) + lateral * sw * (width_m / 2 - 0.05),
            0.015, basket_bottom_m,
        )
        for sl in (-1.0, 1.0) for sw in (-1.0, 1.0)
    ]
    handle = Box(
        base - heading * (length_m / 2 + 0.05) + _UP * (height_m + 0.02),
        (0.04, width_m, 0.04), yaw_rad,
    )
    return (basket, *legs, handle)

