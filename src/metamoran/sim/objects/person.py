"""The walker (:func:`make_person`): a GO specular point per body segment, skin
reflectivity, limbs and torso swaying through the gait cycle at Boulic's gait rate
(:func:`gait_rate_rad_per_s`), diffuse clothing (Chen 2011, ch. 4).
"""

from __future__ import annotations

import numpy as np

from .. import geometry
from ..scatterers import curved_panel_scatterer
from ..scene import SceneObject
from .assembly import _UP, _assemble, _diffuse_by_primitive, _horizontal_range_m, _velocity
from .materials import _CLOTHING_SIGMA0, SKIN_REFLECTIVITY

_TORSO_SWAY_FRACTION = 0.14
"""Torso velocity swing of a walker, as a fraction of the walking speed: +-0.2 m/s at
1.4 m/s (van Dorp and Groen, "Human walking estimation with radar", IEE Proc. Radar
Sonar Navig. 150(5), 2003), twice per gait cycle."""

_HIP_HEIGHT_FRACTION = 0.49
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
    torso = (_TORSO_SWAY_FRACTION, 2)
    sway = [(0.8, 1), (-0.8, 1), torso, (-0.5, 1), (0.5, 1), torso, torso]
    gait_rate = (gait_rate_rad_per_s(speed_mps, hip_height_m=_HIP_HEIGHT_FRACTION * height_m)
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
