"""Builders of scene objects: surfaces (sim-camera's geometry) plus radar scatterers.

Each builder returns one :class:`metamoran.sim.scene.SceneObject` whose ``primitives``
come from :mod:`metamoran.sim.geometry` (camera, lidar and radar occlusion) and whose
``scatterers`` are this package's radar scattering centres
(:mod:`metamoran.sim.scatterers`), evaluated for a radar at the origin. Positions are
ground points (``z = ground_z_m``), yaw follows the azimuth convention (0 = heading
away from the radar along +y), velocities are in the radar frame.

Objects of interest: :func:`make_car` (~4.5 x 1.8 x 1.5 m), :func:`make_person`,
:func:`make_stop_sign` (0.762 m octagon on a pole). Clutter: :func:`make_facade`,
:func:`make_lamp_post`, :func:`make_fence`, :func:`make_tree`, :func:`make_wall`
(long wall), :func:`make_train` (long metal body), :func:`make_cart` (partial occluder),
:func:`make_ground`; parked cars and bystanders are :func:`make_car` /
:func:`make_person` with ``of_interest=False``. :func:`with_ground_bounce` adds an
object's three ground-bounce (multipath) paths over the asphalt to any builder's output.
Every builder ends in one assembly step (``_assemble``: surfaces + concatenated scatterer
parts moving with the object).

RCS figures the models produce (REFERENCE.md §1, checked in ``tests/test_sim_radar*``):
car 10-20 dBsm broadside, 5-10 dBsm end-on, person about -4 dBsm, lamp posts 10-20
dBsm, facades 20-40 dBsm per resolution cell (corner-rich window recesses), stop sign
strong only near normal incidence of its face.

References
----------
Buhren & Yang, "Simulation of automotive radar target lists using a novel approach of
object representation", IEEE IV 2006 (cars as a few aspect-dependent scattering
centres: wheel housings, corners, panels); Schuler et al., "Extraction of virtual
scattering centers of vehicles by ray-tracing simulations", IEEE TAP 2008;
Chen, *The Micro-Doppler Effect in Radar* (2011), ch. 4 (walking-human kinematics);
Nathanson, *Radar Design Principles*, constant-gamma clutter sigma0 = gamma sin(psi).
Paper Sec. 7 (objects, clutter sources of the test sites).
"""

from __future__ import annotations

import copy
import dataclasses
import itertools
from collections.abc import Callable

import numpy as np

from . import geometry
from .scatterers import (
    ScattererSet,
    concat_scatterers,
    curved_panel_scatterer,
    cylinder_scatterers,
    diffuse_scatterers,
    facet_scatterers,
    ground_bounce_scatterers,
    lobe_scatterers,
)
from .scene import SceneObject

__all__ = [
    "make_car",
    "make_person",
    "gait_rate_rad_per_s",
    "make_stop_sign",
    "make_facade",
    "make_lamp_post",
    "make_fence",
    "make_tree",
    "make_wall",
    "make_train",
    "make_cart",
    "make_ground",
    "with_ground_bounce",
    "METAL_REFLECTIVITY",
    "GLASS_REFLECTIVITY",
    "SKIN_REFLECTIVITY",
    "CONCRETE_REFLECTIVITY",
    "WOOD_REFLECTIVITY",
]

_UP = np.array([0.0, 0.0, 1.0])

METAL_REFLECTIVITY = 1.0
"""|Gamma| of painted sheet metal / aluminium: a perfect conductor at 77 GHz."""
GLASS_REFLECTIVITY = 0.5
"""|Gamma| of ~5 mm laminated automotive glass at 77 GHz (eps_r ~ 6.5; slab reflection
-6 dB; Kong, *Electromagnetic Wave Theory*, slab formula)."""
SKIN_REFLECTIVITY = 0.6
"""|Gamma| of human skin at 77 GHz (power reflectivity ~0.35, Alekseev & Ziskin,
Bioelectromagnetics 2007); clothing is nearly transparent at mm-waves."""
CONCRETE_REFLECTIVITY = 0.45
"""|Gamma| of concrete/brick at normal incidence, 60-80 GHz (eps_r ~ 5-6; Langen et al.,
"Reflection and transmission behaviour of building materials at 60 GHz", PIMRC 1994)."""
WOOD_REFLECTIVITY = 0.3
"""|Gamma| of moist wood / tree bark at 77 GHz (eps_r ~ 2.5-4)."""

_PAINTED_METAL_SIGMA0 = 10 ** (-15 / 10)
"""Diffuse sigma0 of car bodywork (panel gaps, trim, seams): -15 dB, an assumption at the
level of the diffuse floor in Buhren & Yang's measured car patterns."""
_CLOTHING_SIGMA0 = 10 ** (-20 / 10)
"""Diffuse sigma0 of a clothed body (folds, buttons): -20 dB (assumption; keeps the
person's total near -4 dBsm, within the -10..0 dBsm of REFERENCE.md §1)."""
_BUILDING_SIGMA0 = 10 ** (-10 / 10)
"""Diffuse sigma0 of brick/concrete facades near normal incidence at 77 GHz, -10 dB
(Ulaby & Dobson-class values for rough man-made surfaces at mm-waves)."""
_FOLIAGE_SIGMA0 = 10 ** (-10 / 10)
"""Diffuse sigma0 of tree crowns at 77 GHz, about -10 dB (Ulaby & Dobson, trees)."""
_MESH_SIGMA0 = 10 ** (-8 / 10)
"""Diffuse sigma0 of wire mesh (fences, cart baskets), -8 dB: wires of a few mm at
~5 cm pitch scatter strongly at lambda = 3.9 mm (assumption)."""
_ASPHALT_GAMMA = 10 ** (-15 / 10)
"""Constant-gamma parameter of asphalt at 77 GHz, -15 dB: sigma0 = gamma sin(psi) gives
-25 dB at 6 deg and -33 dB at 1 deg grazing, as measured by Sarabandi et al.,
"Millimeter-wave radar phenomenology of asphalt and concrete", IEEE TGRS 1997."""


def _heading(yaw_rad: float) -> np.ndarray:
    return geometry.heading_vector(yaw_rad)


def _lateral(yaw_rad: float) -> np.ndarray:
    """Unit vector to the right of the heading."""
    return np.cross(_heading(yaw_rad), _UP)


def _velocity(velocity_mps: object) -> np.ndarray:
    v = np.zeros(3) if velocity_mps is None else np.asarray(velocity_mps, float).reshape(3)
    return v


_EDGE_FACET_M = 0.03
"""Largest PO facet on plates whose off-normal return is edge diffraction (sign face,
licence plates): ~8 wavelengths, so the sampled outline carries the edges."""


def _po_spacing_m(position_m: np.ndarray, wavelength_m: float, *, largest_m: float) -> float:
    """PO patch / segment size valid at the object's range: a third of the first Fresnel
    zone sqrt(lambda R / 2), so the phase error inside a patch (x^2 / R) stays below
    ~0.1 rad, capped at ``largest_m``. Coarser patches at long range keep the coherent
    sum a valid PO integral with far fewer scatterers."""
    range_m = max(_horizontal_range_m(position_m), 1.0)
    return float(min(largest_m, np.sqrt(wavelength_m * range_m / 2.0) / 3.0))


def _horizontal_range_m(position_m: np.ndarray) -> float:
    """Ground distance from the radar (m): what range-dependent sampling choices use, so
    that an object built for a radar at another height (ground-bounce views,
    :func:`with_ground_bounce`) is sampled the same way."""
    return float(np.hypot(position_m[0], position_m[1]))


def _assemble(
    instance_id: int, label: str, primitives: tuple, parts: list[ScattererSet], *,
    color_rgb: tuple[float, float, float], velocity_mps: object = None,
    of_interest: bool = False,
) -> SceneObject:
    """The one assembly step of every builder: surfaces plus the concatenated scatterer
    parts, all moving with the object's ``velocity_mps`` (parts carry only their motion
    relative to the object, e.g. a walker's limbs)."""
    velocity = _velocity(velocity_mps)
    return SceneObject(
        instance_id=instance_id, label=label, primitives=tuple(primitives),
        scatterers=concat_scatterers(parts).with_velocity(velocity), of_interest=of_interest,
        velocity_mps=velocity, color_rgb=color_rgb,
    )


def _diffuse_on(
    primitives: tuple, *, spacing_m: float, sigma0: float, rng: np.random.Generator
) -> ScattererSet:
    samples = geometry.surface_points(primitives, spacing_m)
    return diffuse_scatterers(
        samples.points_m, samples.normals, samples.area_m2, sigma0=sigma0, rng=rng
    )


def _diffuse_by_primitive(
    primitives: tuple, *, spacing_m: float, sigma0: float, rng: np.random.Generator
) -> list[ScattererSet]:
    """:func:`_diffuse_on`'s scatterers (the same draws from ``rng``), split by the
    primitive they lie on."""
    pieces = geometry.surface_points_by_primitive(primitives, spacing_m)
    points, normals, area = (np.concatenate(arrays) for arrays in zip(*pieces, strict=True))
    together = diffuse_scatterers(points, normals, area, sigma0=sigma0, rng=rng)
    edges = np.cumsum([0] + [len(piece.points_m) for piece in pieces])
    return [together.select(slice(lo, hi)) for lo, hi in itertools.pairwise(edges)]


def _rect_facets(
    center_m: np.ndarray, normal: np.ndarray, axis_u: np.ndarray, *, width_m: float,
    height_m: float, spacing_m: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Square facets tiling a rectangle (centre, normal, width along ``axis_u``)."""
    axis_v = np.cross(normal, axis_u)
    nu = max(1, int(np.ceil(width_m / spacing_m)))
    nv = max(1, int(np.ceil(height_m / spacing_m)))
    du, dv = width_m / nu, height_m / nv
    uu, vv = np.meshgrid((np.arange(nu) + 0.5) * du - width_m / 2,
                         (np.arange(nv) + 0.5) * dv - height_m / 2)
    points = center_m + uu.reshape(-1, 1) * axis_u + vv.reshape(-1, 1) * axis_v
    return points, np.tile(normal, (len(points), 1)), np.full(len(points), du * dv)


# --- objects of interest ---------------------------------------------------------------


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


_TORSO_SWAY = 0.14
"""Torso velocity swing of a walker, as a fraction of the walking speed: +-0.2 m/s at
1.4 m/s (van Dorp and Groen, "Human walking estimation with radar", IEE Proc. Radar
Sonar Navig. 150(5), 2003), twice per gait cycle."""

_HIP_HEIGHT = 0.49
"""Hip (thigh) height as a fraction of body height: the legs of
:func:`metamoran.sim.geometry.person_surfaces`."""


def gait_rate_rad_per_s(speed_mps: float, *, hip_height_m: float) -> float:
    """Angular frequency of a walker's gait cycle (one stride: two steps), rad/s.

    Boulic's relative cycle length ``RL_c = 1.346 sqrt(RV)`` in hip heights ``H_t``,
    ``RV = v / H_t`` the relative speed (per second), so the cycle lasts
    ``RL_c H_t / v`` seconds: ``Omega = 2 pi v / (1.346 sqrt(v H_t))``. A 1.75 m walker
    (hip 0.86 m) at 1.4 m/s takes a 1.47 m stride at 0.95 Hz.

    References
    ----------
    R. Boulic, N. Magnenat-Thalmann, D. Thalmann, "A global human walking model with
    real-time kinematic personification", The Visual Computer 6(6), 1990, Sec. 3.
    """
    if speed_mps <= 0 or hip_height_m <= 0:
        raise ValueError(f"speed_mps and hip_height_m must be > 0, got {speed_mps}, "
                         f"{hip_height_m}")
    cycle_length_m = 1.346 * np.sqrt(speed_mps / hip_height_m) * hip_height_m
    return float(2.0 * np.pi * speed_mps / cycle_length_m)


def make_person(
    instance_id: int,
    base_m: object,
    *,
    yaw_rad: float = 0.0,
    velocity_mps: object = None,
    wavelength_m: float,
    rng: np.random.Generator,
    of_interest: bool = True,
    height_m: float = 1.75,
    gait_phase: float | None = None,
    color_rgb: tuple[float, float, float] = (0.2, 0.3, 0.6),
) -> SceneObject:
    """A standing or walking person: a specular point per body segment, diffuse clothing.

    Parameters
    ----------
    instance_id : int
        Scene id.
    base_m : array_like, shape (3,)
        Point between the feet, on the ground.
    yaw_rad : float
        Facing direction.
    velocity_mps : array_like, shape (3,), optional
        Walking velocity of the torso (zero: standing).
    wavelength_m : float
        Radar wavelength.
    rng : numpy.random.Generator
        Diffuse phases and the gait phase (if ``gait_phase`` is None).
    of_interest : bool
        False for bystanders (clutter).
    height_m : float
        Body height.
    gait_phase : float, optional
        Phase of the gait cycle in [0, 1) at time 0, for a walking person.
    color_rgb : tuple
        Clothing colour.

    Returns
    -------
    SceneObject
        Label ``person``.

    Notes
    -----
    Segments are sim-camera's cylinders (legs, torso, arms, neck, head); each returns a
    GO specular point (:func:`curved_panel_scatterer`) with its horizontal radius from
    the cylinder and a vertical radius of curvature of 1 m (limbs), 0.5 m (torso) or the
    head's radius, skin reflectivity 0.6. The total is about -4 dBsm (REFERENCE.md §1:
    pedestrians -10..0 dBsm). Walking, each segment and the clothing on it sway about
    the body's uniform motion (:meth:`ScattererSet.with_sway`): its velocity is
    ``v (1 + c sin(h theta(t)))``, ``theta(t) = Omega t + 2 pi phase``, with ``c = +-0.8``
    for the legs, ``-+0.5`` for the arms (``h = 1``; Chen (2011) ch. 4, Boulic model:
    limb speeds up to ~2x the torso speed) and ``c = 0.14`` for the torso, neck and
    head (``h = 2``: the torso's +-0.2 m/s bounce at 1.4 m/s, twice per cycle; van Dorp
    and Groen 2003). The gait's angular frequency ``Omega`` is that of Boulic's relative
    cycle length (:func:`gait_rate_rad_per_s`; 0.95 Hz at 1.4 m/s for a 1.75 m walker),
    so the limbs accelerate through a frame (a leg's velocity changes by up to 0.3 m/s,
    ~8 Doppler bins of ``PRESETS["range-320m"]``, in 50 ms) and the gait moves on from
    frame to frame. Each segment's RCS and its specular point stay those of time 0 (the
    limbs' tilt is not modelled).
    """
    base = np.asarray(base_m, float)
    velocity = _velocity(velocity_mps)
    primitives = geometry.person_surfaces(base, height_m=height_m, yaw_rad=yaw_rad)
    speed_mps = float(np.linalg.norm(velocity))
    phase = rng.uniform() if gait_phase is None else float(gait_phase)
    # segments of person_surfaces: leg, leg, torso, arm, arm, neck, head
    vertical_radius_m = [1.0, 1.0, 0.5, 1.0, 1.0, 0.3, None]
    # (c, h) of each segment's sway, velocity v (1 + c sin(h theta(t))) (see Notes)
    sway = [(0.8, 1), (-0.8, 1), (_TORSO_SWAY, 2), (-0.5, 1), (0.5, 1), (_TORSO_SWAY, 2),
            (_TORSO_SWAY, 2)]
    gait_rate = (gait_rate_rad_per_s(speed_mps, hip_height_m=_HIP_HEIGHT * height_m)
                 if speed_mps > 0 else 0.0)
    segments = []
    for cylinder, r_v in zip(primitives, vertical_radius_m, strict=True):
        axis_point = cylinder.base_center_m + _UP * cylinder.height_m / 2
        towards = -axis_point.copy()
        towards[2] = 0.0
        towards /= max(np.linalg.norm(towards), 1e-9)
        radius = cylinder.radius_m
        r_v = radius if r_v is None else r_v
        half_h = cylinder.height_m / 2
        half_arc = np.pi / 2 * radius
        tilt_v = min(half_h / r_v, np.pi / 2)
        segment = curved_panel_scatterer(
            axis_point + towards * radius, towards, np.cross(_UP, towards),
            half_width_m=half_arc, half_height_m=half_h,
            horizontal_tilt_rad=(-np.pi / 2, np.pi / 2), vertical_tilt_rad=(-tilt_v, tilt_v),
            wavelength_m=wavelength_m, reflectivity=SKIN_REFLECTIVITY,
        )
        segments.append(segment)
    clothing = _diffuse_by_primitive(
        primitives, spacing_m=0.1 if _horizontal_range_m(base) < 30 else 0.2,
        sigma0=_CLOTHING_SIGMA0, rng=rng)
    parts = segments + clothing
    if gait_rate > 0:  # each segment and its clothing sway about the body's uniform motion
        parts = [piece.with_sway(velocity * fraction / (harmonic * gait_rate),
                                 rate_rad_per_s=harmonic * gait_rate,
                                 phase_rad=harmonic * 2 * np.pi * phase - np.pi / 2)
                 for piece, (fraction, harmonic) in zip(parts, sway + sway, strict=True)]
    return _assemble(instance_id, "person", primitives, parts, color_rgb=color_rgb,
                     velocity_mps=velocity, of_interest=of_interest)


def make_stop_sign(
    instance_id: int,
    base_m: object,
    *,
    yaw_rad: float = 0.0,
    velocity_mps: object = None,
    wavelength_m: float,
    rng: np.random.Generator,
    of_interest: bool = True,
    color_rgb: tuple[float, float, float] = (0.8, 0.05, 0.05),
) -> SceneObject:
    """A stop sign: 0.762 m aluminium octagon (PO facets, both faces) on a steel pole.

    Parameters
    ----------
    instance_id : int
        Scene id.
    base_m : array_like, shape (3,)
        Foot of the pole on the ground.
    yaw_rad : float
        0 turns the face towards the radar (sim-camera's convention).
    velocity_mps : array_like, optional
        A carried or wheeled sign (paper Sec. 8.3); zero by default.
    wavelength_m : float
        Radar wavelength.
    rng : numpy.random.Generator
        Phases of the bracket scatterers.
    of_interest : bool
        Normally True.
    color_rgb : tuple
        Face colour.

    Notes
    -----
    The face is 3 cm PO facets (below a third of the Fresnel zone at 4 m, and fine
    enough, ~8 lambda, that the staircase outline of the octagon reproduces its edge
    diffraction: 1.5 cm facets change the 10-to-50 m fall-off by 13 %, 10 cm ones by
    2x), so the coherent sum is the plate's PO integral at any range: very strong within a fraction
    of a degree of normal incidence (near field: a mirror, amplitude ~1/R), edge
    diffraction otherwise. The face's centre is 2.48 m above the ground (MUTCD 2.1 m
    bottom edge), so a radar 1 m above the ground sees it 20 deg off normal in elevation
    at 4 m and 1.7 deg at 50 m. Retro-reflective sheeting is optical only. The pole is
    PO cylinder segments (radius 0.03 m); the bracket two -15 dBsm lobes.
    """
    base = np.asarray(base_m, float)
    velocity = _velocity(velocity_mps)
    primitives = geometry.stop_sign_surfaces(base, yaw_rad)
    plate, pole = primitives
    samples = geometry.surface_points(
        (plate,), _po_spacing_m(plate.center_m, wavelength_m, largest_m=_EDGE_FACET_M))
    parts = []
    for side in (1.0, -1.0):
        parts.append(facet_scatterers(
            samples.points_m + side * plate.normal * 1e-3, side * samples.normals,
            samples.area_m2, wavelength_m=wavelength_m, reflectivity=METAL_REFLECTIVITY,
            roughness_rms_m=2e-4,
        ))
    parts.append(cylinder_scatterers(
        pole.base_center_m, radius_m=pole.radius_m, height_m=pole.height_m,
        wavelength_m=wavelength_m, reflectivity=METAL_REFLECTIVITY,
        segment_m=_po_spacing_m(pole.base_center_m, wavelength_m, largest_m=0.1),
    ))
    bracket = plate.center_m - plate.normal * 0.02
    parts.append(lobe_scatterers(
        np.array([bracket + _UP * 0.25, bracket - _UP * 0.25]), np.zeros((2, 3)),
        peak_rcs_m2=10 ** (-15 / 10), exponent=0.0, phase_rad=rng.uniform(0, 2 * np.pi, 2),
    ))
    return _assemble(instance_id, "stop sign", primitives, parts, color_rgb=color_rgb,
                     velocity_mps=velocity, of_interest=of_interest)


# --- ground multipath ----------------------------------------------------------------


def with_ground_bounce(
    builder: Callable[..., SceneObject],
    instance_id: int,
    *points_m: object,
    ground_z_m: float,
    wavelength_m: float,
    rng: np.random.Generator,
    view_options: dict | None = None,
    **options,
) -> SceneObject:
    """An object from ``builder`` with its ground-bounce (multipath) scatterers added.

    Parameters
    ----------
    builder : callable
        One of the ``make_*`` builders of this module (``builder(instance_id, *points_m,
        wavelength_m=..., rng=..., **options)``).
    instance_id : int
        Scene id.
    *points_m : array_like, shape (3,)
        The builder's positional points (a ground point; a wall's or fence's two ends).
    ground_z_m : float
        Height of the ground plane in the radar frame (< 0: the radar above it).
    wavelength_m : float
        Radar wavelength.
    rng : numpy.random.Generator
        As for ``builder``; consumed exactly as one call of ``builder`` would.
    view_options : dict, optional
        Options that replace ``options`` in the two bounce views only, e.g. a coarser
        ``diffuse_spacing_m`` for extended clutter (the mean diffuse power does not depend
        on the grid; only the number of speckle samples per cell does, and the views'
        diffuse phases are then independent draws).
    **options
        Passed on to ``builder`` (yaw, velocity, ...).

    Returns
    -------
    SceneObject
        The direct object (surfaces, label, velocity) whose scatterers also hold the
        double ground bounce (image points) and the two mixed paths
        (:func:`metamoran.sim.scatterers.ground_bounce_scatterers`): two extra entries
        (image point, merged mixed point) per scattering centre of each view.

    Notes
    -----
    Every scatterer model evaluates its aspect-dependent RCS for a radar at the origin,
    so "the object seen from a radar at height z" is the object built ``-z`` higher,
    seen from the origin. The double bounce is exactly the object seen from the radar's
    image at ``2 ground_z_m`` (image theory); the bistatic mixed paths use the
    monostatic view from the bisector, a radar at ground level ``ground_z_m``. Each view
    is built again (its own specular points: a door's specular point for the mixed
    paths lies near its bottom edge, the door-ground dihedral), with a copy of ``rng``
    so the diffuse and compact scatterers keep their phases in every view. The
    reflection is the Fresnel coefficient of asphalt times the Ament roughness factor
    (:func:`metamoran.sim.scatterers.ground_reflection_coefficient`).

    References
    ----------
    L. V. Blake, *Radar Range-Performance Analysis* (1980), ch. 6 (flat-earth
    multipath); R. E. Kell, "On the derivation of bistatic RCS from monostatic
    measurements", Proc. IEEE 53(8), 1965. Paper Sec. 8 (radar on a tripod over the
    test sites' asphalt).
    """
    if ground_z_m >= 0:
        raise ValueError(f"ground_z_m must be below the radar (< 0), got {ground_z_m}")
    points = [np.asarray(p, float) for p in points_m]
    view_rngs = [copy.deepcopy(rng) for _ in range(2)]
    direct = builder(instance_id, *points, wavelength_m=wavelength_m, rng=rng, **options)
    views = []
    for radar_z_m, view_rng in zip((ground_z_m, 2.0 * ground_z_m), view_rngs, strict=True):
        shift_m = np.array([0.0, 0.0, -radar_z_m])
        seen = builder(instance_id, *(p + shift_m for p in points), wavelength_m=wavelength_m,
                       rng=view_rng, **{**options, **(view_options or {})}).scatterers
        views.append(dataclasses.replace(seen, positions_m=seen.positions_m - shift_m))
    bounces = ground_bounce_scatterers(views[0], views[1], ground_z_m=ground_z_m,
                                       wavelength_m=wavelength_m)
    return dataclasses.replace(
        direct, scatterers=concat_scatterers([direct.scatterers, bounces])
    )


# --- clutter ------------------------------------------------------------------------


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
    """A shopping cart (label ``cart``), the paper's partial occluder (Sec. 6.1).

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
