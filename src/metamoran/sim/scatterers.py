"""Radar scattering centres with aspect-dependent RCS (physical and geometrical optics).

A :class:`ScattererSet` is what the radar model sees of an object: point scattering
centres in the radar frame, each with a complex square-root RCS (sqrt(m^2); its modulus
squared is the RCS towards the radar, its phase the scattering phase) and a motion (a
velocity, and for a walker's limbs a periodic sway about it).
The radar sits at the origin of the radar frame in every scene, so the aspect-dependent
RCS is evaluated once, when an object is built, for the direction towards the origin
(the 0.2 m baseline between TX and RX elements changes the aspect by < 0.1 deg at 1 m).

The builders here turn surfaces into scatterers with four standard models:

- :func:`facet_scatterers` - small flat patches, physical optics (PO): each patch of
  area A = a^2 returns sqrt(4 pi) A / lambda cos(theta) sinc(k a u) sinc(k a v). Summed
  coherently with exact path phases they reproduce a flat plate's PO integral, including
  its near-field behaviour (used for the stop-sign face and licence plates).
- :func:`curved_panel_scatterer` - a smooth doubly-curved metal/glass panel (car body,
  wall) in geometrical optics (GO): one specular point where the surface normal points
  at the radar, with the finite-range GO RCS of a surface with principal radii R1, R2.
- :func:`cylinder_scatterers` - vertical poles/trunks as short cylinder segments, each
  with the PO pattern of a finite cylinder; coherent sums give the near-field line.
- :func:`lobe_scatterers` - compact features (wheels, corners, window reflectors) with a
  peak RCS and a cos^q lobe; :func:`diffuse_scatterers` - rough-surface backscatter
  sigma0 A cos^2(theta) with a random phase per patch (speckle).

Ground multipath: :func:`ground_reflection_coefficient` (Fresnel x Ament roughness) and
:func:`ground_bounce_scatterers` (the 4-path model over a flat ground as extra entries:
image points for the double bounce, merged points for the two mixed paths).

References
----------
E. Knott, J. Shaeffer, M. Tuley, *Radar Cross Section*, 2nd ed., ch. 5-6 (PO flat plate
sigma = 4 pi A^2 / lambda^2 sinc^2, cylinder 2 pi a L^2 / lambda, GO specular
pi R1 R2, roughness (Ruze) loss exp(-(4 pi h cos(theta) / lambda)^2)).
F. Ulaby, M. C. Dobson, *Handbook of Radar Scattering Statistics for Terrain* (sigma0).
Paper Sec. 4.1 (objects as sets of reflectors on their surfaces) and Sec. 8.1-8.2
(reflectivity and orientation microbenchmarks the models are checked against).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from .link_budget import DEFAULT_LINK_BUDGET, LinkBudget, element_gain_linear

__all__ = [
    "ScattererSet",
    "concat_scatterers",
    "facet_scatterers",
    "diffuse_scatterers",
    "curved_panel_scatterer",
    "cylinder_scatterers",
    "lobe_scatterers",
    "ground_reflection_coefficient",
    "ground_bounce_scatterers",
    "ASPHALT_PERMITTIVITY",
    "ASPHALT_ROUGHNESS_RMS_M",
]

_RADAR_POSITION_M = np.zeros(3)
"""The radar sits at the origin of the radar frame (CAPTURE_FORMAT.md)."""


@dataclass(frozen=True)
class ScattererSet:
    """Point scattering centres seen by a radar at the origin.

    Parameters
    ----------
    positions_m : ndarray, shape (N, 3)
        Positions at time 0 (the start of the capture's first frame), radar frame.
    sqrt_rcs_m : ndarray of complex, shape (N,)
        Complex square root of the RCS towards the radar, sqrt(m^2).
    velocities_mps : ndarray, shape (N, 3)
        Mean velocity of each centre (constant over the capture unless it sways).
    sway_m : ndarray, shape (N, 3), optional
        Amplitude vector ``a`` of a periodic displacement about the uniform motion (a
        walker's swinging limbs, :func:`metamoran.sim.objects.make_person`); zero: none.
    sway_rate_rad_per_s : ndarray, shape (N,), optional
        Its angular frequency ``Omega``.
    sway_phase_rad : ndarray, shape (N,), optional
        Its phase ``phi`` at time 0.

    Notes
    -----
    The centre's position at time ``t`` is ``p + v t + a (sin(Omega t + phi) - sin phi)``
    and its velocity ``v + a Omega cos(Omega t + phi)`` (:meth:`positions_at`,
    :meth:`velocities_at`): exactly the uniform motion ``p + v t`` where ``a = 0``.
    """

    positions_m: np.ndarray
    sqrt_rcs_m: np.ndarray
    velocities_mps: np.ndarray = field(default=None)
    sway_m: np.ndarray = field(default=None)
    sway_rate_rad_per_s: np.ndarray = field(default=None)
    sway_phase_rad: np.ndarray = field(default=None)

    def __post_init__(self) -> None:
        positions = np.asarray(self.positions_m, dtype=float).reshape(-1, 3)
        amplitude = np.asarray(self.sqrt_rcs_m, dtype=complex).reshape(-1)
        if len(amplitude) != len(positions):
            raise ValueError(
                f"sqrt_rcs_m has {len(amplitude)} entries for {len(positions)} positions"
            )
        n = len(positions)
        object.__setattr__(self, "positions_m", positions)
        object.__setattr__(self, "sqrt_rcs_m", amplitude)
        for name, shape in (("velocities_mps", (n, 3)), ("sway_m", (n, 3)),
                            ("sway_rate_rad_per_s", (n,)), ("sway_phase_rad", (n,))):
            value = getattr(self, name)
            value = (np.zeros(shape) if value is None
                     else np.broadcast_to(np.asarray(value, float), shape).copy())
            object.__setattr__(self, name, value)
        if np.any(self.sway_rate_rad_per_s[np.any(self.sway_m != 0, axis=1)] <= 0):
            raise ValueError("a swaying scatterer needs sway_rate_rad_per_s > 0")

    def __len__(self) -> int:
        return len(self.sqrt_rcs_m)

    @property
    def rcs_m2(self) -> np.ndarray:
        """RCS of each centre, |sqrt_rcs|^2 (m^2)."""
        return np.abs(self.sqrt_rcs_m) ** 2

    @property
    def total_rcs_dbsm(self) -> float:
        """Incoherent total RCS in dBsm (the mean RCS over random relative phases)."""
        total = float(self.rcs_m2.sum())
        return 10.0 * np.log10(total) if total > 0 else -np.inf

    @property
    def sways(self) -> np.ndarray:
        """(N,) bool: centres with a periodic displacement."""
        return np.any(self.sway_m != 0, axis=1)

    @property
    def moves(self) -> np.ndarray:
        """(N,) bool: centres that move at all (a velocity or a sway)."""
        return np.any(self.velocities_mps != 0, axis=1) | self.sways

    @property
    def motions(self) -> np.ndarray:
        """(N, 8) each centre's motion parameters (velocity, sway amplitude, rate, phase):
        equal rows move together (a rigid group)."""
        return np.column_stack([self.velocities_mps, self.sway_m, self.sway_rate_rad_per_s,
                                self.sway_phase_rad])

    def positions_at(self, times_s: np.ndarray) -> np.ndarray:
        """(N, T, 3) positions at ``times_s`` (T,) seconds after time 0."""
        t = np.asarray(times_s, float).reshape(1, -1, 1)
        out = self.positions_m[:, None, :] + self.velocities_mps[:, None, :] * t
        if self.sways.any():
            angle = self.sway_rate_rad_per_s[:, None, None] * t + self.sway_phase_rad[:, None, None]
            out += self.sway_m[:, None, :] * (np.sin(angle)
                                              - np.sin(self.sway_phase_rad)[:, None, None])
        return out

    def velocities_at(self, times_s: np.ndarray) -> np.ndarray:
        """(N, T, 3) velocities at ``times_s`` (T,) seconds after time 0."""
        t = np.asarray(times_s, float).reshape(1, -1, 1)
        out = np.broadcast_to(self.velocities_mps[:, None, :],
                              (len(self), t.shape[1], 3)).copy()
        if self.sways.any():
            rate = self.sway_rate_rad_per_s[:, None, None]
            out += self.sway_m[:, None, :] * rate * np.cos(rate * t
                                                           + self.sway_phase_rad[:, None, None])
        return out

    def with_velocity(self, velocity_mps: np.ndarray) -> ScattererSet:
        """The same centres, all moving with ``velocity_mps`` (3,) added."""
        return dataclasses.replace(self,
                                   velocities_mps=self.velocities_mps + np.asarray(velocity_mps))

    def with_sway(self, sway_m: np.ndarray, *, rate_rad_per_s: float,
                  phase_rad: float) -> ScattererSet:
        """The same centres, all swaying with amplitude ``sway_m`` (3,), angular frequency
        ``rate_rad_per_s`` and phase ``phase_rad`` (see the class Notes); they must not
        sway already."""
        if self.sways.any():
            raise ValueError("with_sway: these scatterers already sway")
        if not np.any(np.asarray(sway_m) != 0):
            return self
        return dataclasses.replace(self, sway_m=sway_m, sway_rate_rad_per_s=rate_rad_per_s,
                             sway_phase_rad=phase_rad)

    def select(self, keep: np.ndarray) -> ScattererSet:
        """The subset where the boolean or index array ``keep`` selects."""
        return ScattererSet(
            self.positions_m[keep], self.sqrt_rcs_m[keep], self.velocities_mps[keep],
            self.sway_m[keep], self.sway_rate_rad_per_s[keep], self.sway_phase_rad[keep],
        )

    def scaled(self, amplitude_factor: np.ndarray | float) -> ScattererSet:
        """Amplitudes multiplied by ``amplitude_factor`` (e.g. an occlusion loss)."""
        return dataclasses.replace(self, sqrt_rcs_m=self.sqrt_rcs_m * amplitude_factor)

    def mirrored_motion(self) -> ScattererSet:
        """The same centres with the vertical components of their motion (velocity and
        sway) negated: the motion of their images in a horizontal ground plane."""
        flip = np.array([1.0, 1.0, -1.0])
        return dataclasses.replace(self, velocities_mps=self.velocities_mps * flip,
                             sway_m=self.sway_m * flip)


def concat_scatterers(sets: list[ScattererSet] | tuple[ScattererSet, ...]) -> ScattererSet:
    """One set holding all centres of ``sets`` (in order)."""
    sets = [s for s in sets if s is not None and len(s)]
    if not sets:
        return ScattererSet(np.zeros((0, 3)), np.zeros(0, complex))
    return ScattererSet(
        np.concatenate([s.positions_m for s in sets]),
        np.concatenate([s.sqrt_rcs_m for s in sets]),
        np.concatenate([s.velocities_mps for s in sets]),
        np.concatenate([s.sway_m for s in sets]),
        np.concatenate([s.sway_rate_rad_per_s for s in sets]),
        np.concatenate([s.sway_phase_rad for s in sets]),
    )


# --- helpers --------------------------------------------------------------------------


def _unit_rows(vectors: np.ndarray) -> np.ndarray:
    norm = np.linalg.norm(vectors, axis=-1, keepdims=True)
    return vectors / np.where(norm > 0, norm, 1.0)


def _towards_radar(points_m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit directions from points to the radar and the distances (m)."""
    offset = _RADAR_POSITION_M - np.asarray(points_m, float)
    distance = np.linalg.norm(offset, axis=-1)
    return offset / np.maximum(distance, 1e-9)[..., None], distance


def _plane_axes(normals: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two in-plane unit axes per normal: horizontal (n x z) and the one completing it."""
    up = np.array([0.0, 0.0, 1.0])
    horizontal = np.cross(normals, up)
    flat = np.linalg.norm(horizontal, axis=-1) < 1e-6  # horizontal faces: use x
    horizontal[flat] = np.array([1.0, 0.0, 0.0])
    horizontal = _unit_rows(horizontal)
    return horizontal, _unit_rows(np.cross(normals, horizontal))


def _sinc(x: np.ndarray) -> np.ndarray:
    """sin(x) / x (numpy's sinc is normalised by pi)."""
    return np.sinc(np.asarray(x) / np.pi)


def _roughness_amplitude_loss(
    roughness_rms_m: float, cos_theta: np.ndarray, wavelength_m: float
) -> np.ndarray:
    """Coherent (specular) amplitude kept by a rough surface: exp(-(4 pi h cos / lambda)^2 / 2).

    Ruze / Beckmann: the mean-square phase error of the reflected wave is
    (4 pi h cos(theta) / lambda)^2 for surface height rms h (Knott ch. 6).
    """
    phase_rms = 4.0 * np.pi * roughness_rms_m * cos_theta / wavelength_m
    return np.exp(-0.5 * phase_rms**2)


# --- models ---------------------------------------------------------------------------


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


# --- ground multipath -----------------------------------------------------------------

ASPHALT_PERMITTIVITY = 3.0 - 0.1j
"""Complex relative permittivity of dry asphalt at 77 GHz (eps' ~ 2.5-3.5, loss tangent
~0.03): the order of the values Kurz et al. derive from Fresnel fits of road-surface
reflections in the 77 GHz band ("Road surface characteristics for the automotive 77 GHz
band", Adv. Radio Sci. 19, 165-172, 2021) and of Sarabandi et al.'s asphalt
measurements (IEEE TGRS 35(5), 1997). At the grazing angles that matter here
(< 15 deg) |Gamma| depends only weakly on it."""
ASPHALT_ROUGHNESS_RMS_M = 0.5e-3
"""Rms surface height of dense road asphalt seen by the coherent (specular) ground
bounce, 0.5 mm (macro-texture depths of dense asphalt are 0.5-1.5 mm, ISO 13473-1; the
rms height is a fraction of the texture depth). Assumption, documented."""


def ground_reflection_coefficient(
    grazing_rad: np.ndarray,
    *,
    wavelength_m: float,
    permittivity: complex = ASPHALT_PERMITTIVITY,
    roughness_rms_m: float = ASPHALT_ROUGHNESS_RMS_M,
    polarization: str = "horizontal",
) -> np.ndarray:
    """Coherent (specular) reflection coefficient of a flat, slightly rough ground.

    Parameters
    ----------
    grazing_rad : array_like
        Grazing angle psi of the bounce (0 = along the ground).
    wavelength_m : float
        Carrier wavelength.
    permittivity : complex
        Relative permittivity of the ground (``ASPHALT_PERMITTIVITY``).
    roughness_rms_m : float
        Rms surface height (``ASPHALT_ROUGHNESS_RMS_M``).
    polarization : {"horizontal", "vertical"}
        E-field parallel to the ground (horizontal) or in the plane of incidence.

    Returns
    -------
    ndarray of complex
        Gamma(psi) = Fresnel coefficient times the Ament roughness factor
        exp(-2 (k h sin psi)^2), k = 2 pi / lambda.

    Notes
    -----
    Fresnel equations for a half space (Born & Wolf; Blake, *Radar Range-Performance
    Analysis*, ch. 6): Gamma_H = (sin psi - sqrt(eps - cos^2 psi)) / (sin psi +
    sqrt(eps - cos^2 psi)), Gamma_V = (eps sin psi - sqrt(eps - cos^2 psi)) / (eps sin
    psi + sqrt(eps - cos^2 psi)); both tend to -1 at grazing incidence. The specular
    amplitude of a Gaussian rough surface is reduced by exp(-2 (k h sin psi)^2)
    (Ament 1953; Beckmann & Spizzichino 1963). The radar's polarization is not stated
    by the paper; TI's cascade board is taken as horizontally polarized (assumption).
    """
    if polarization not in ("horizontal", "vertical"):
        raise ValueError(f"polarization must be 'horizontal' or 'vertical', not {polarization!r}")
    if wavelength_m <= 0 or roughness_rms_m < 0:
        raise ValueError("wavelength_m must be > 0 and roughness_rms_m >= 0")
    sin_psi = np.sin(np.asarray(grazing_rad, float))
    root = np.sqrt(permittivity - (1.0 - sin_psi**2) + 0j)
    if polarization == "horizontal":
        fresnel = (sin_psi - root) / (sin_psi + root)
    else:
        fresnel = (permittivity * sin_psi - root) / (permittivity * sin_psi + root)
    k = 2.0 * np.pi / wavelength_m
    return fresnel * np.exp(-2.0 * (k * roughness_rms_m * sin_psi) ** 2)


def _mirror_in_ground(points_m: np.ndarray, ground_z_m: float) -> np.ndarray:
    mirrored = np.array(points_m, float, copy=True)
    mirrored[..., 2] = 2.0 * ground_z_m - mirrored[..., 2]
    return mirrored


def _bounce_grazing_rad(points_m: np.ndarray, ground_z_m: float) -> np.ndarray:
    """Grazing angle of the specular ground bounce between the radar (origin) and
    ``points_m``: the slope of the line from the radar's image to the point."""
    height_m = points_m[:, 2] - 2.0 * ground_z_m  # above the radar's image
    return np.arctan2(height_m, np.hypot(points_m[:, 0], points_m[:, 1]))


def ground_bounce_scatterers(
    mixed_view: ScattererSet,
    image_view: ScattererSet,
    *,
    ground_z_m: float,
    wavelength_m: float,
    permittivity: complex = ASPHALT_PERMITTIVITY,
    roughness_rms_m: float = ASPHALT_ROUGHNESS_RMS_M,
    polarization: str = "horizontal",
    budget: LinkBudget = DEFAULT_LINK_BUDGET,
) -> ScattererSet:
    """Extra scatterer entries for the three ground-bounce paths of an object (4-path model).

    Parameters
    ----------
    mixed_view : ScattererSet
        The object's scattering centres as seen by a radar at ground level below the
        real one, (0, 0, ``ground_z_m``) (positions in the radar frame): the monostatic
        stand-in for the two bistatic paths radar -> ground -> object -> radar and
        radar -> object -> ground -> radar.
    image_view : ScattererSet
        The object as seen by the radar's image below the ground, (0, 0, 2 ground_z_m):
        the path radar -> ground -> object -> ground -> radar.
    ground_z_m : float
        Height of the (flat) ground plane in the radar frame (< 0).
    wavelength_m : float
        Carrier wavelength.
    permittivity, roughness_rms_m, polarization
        Ground properties (:func:`ground_reflection_coefficient`).
    budget : LinkBudget
        Element pattern used to correct the mixed paths' two different leg directions.

    Returns
    -------
    ScattererSet
        The double bounce as the image point p' (p mirrored in the ground; exact: the
        path length from every element to p' equals the bounced one, amplitude
        Gamma^2 times the image view's), and the two mixed paths as one entry per
        centre with amplitude 2 Gamma times the mixed view's, placed along the direction
        of p' at range (|p| + |p'|) / 2 (the mean of the two legs), with the spreading
        and element gain corrected to those of the true legs: factor
        sqrt(G(p) / G(p')) R_q^2 / (|p| |p'|).

    Notes
    -----
    Image theory over a flat ground with the Fresnel / Ament coefficient Gamma(psi)
    (Blake, ch. 6; Barton, *Radar Equations for Modern Radar*, ch. 8: the pattern
    propagation factor F = 1 + Gamma exp(-j k Delta)). Unlike a propagation factor
    applied to the direct return, every path is its own entry with its own delay, so at
    fine range resolution (4.2 cm at 4-20 m) the paths fall into separate range bins
    and at coarse resolution or long range they interfere in one bin.
    Approximations: the two mixed paths are bistatic; their RCS is the monostatic one at
    the bisector of the two illumination directions (the monostatic-bistatic
    equivalence theorem, Kell, IEEE TAP 1965, valid for small bistatic angles; the
    bisector points at the ground point below the radar). They are merged into one
    point whose delay at the array centre is exact and whose horizontal direction is
    that of p; across the 86-element azimuth ULA (all at elevation 0) the residual
    phase error is second order, ~x_a X (1/R_q - 1/R_p') (< 0.1 rad beyond 10 m); the
    elevation rows TX1-TX3 (up to 11.7 mm high) see up to z_a (Z_p' - Z_p) / R of path
    error. An exact per-leg model needs the synthesis kernel to take separate TX-leg
    and RX-leg points (see notes/sim-radar.md).
    """
    parts = []
    if len(image_view):
        image = _mirror_in_ground(image_view.positions_m, ground_z_m)
        gamma = ground_reflection_coefficient(
            _bounce_grazing_rad(image_view.positions_m, ground_z_m), wavelength_m=wavelength_m,
            permittivity=permittivity, roughness_rms_m=roughness_rms_m,
            polarization=polarization,
        )
        parts.append(dataclasses.replace(
            image_view.mirrored_motion(), positions_m=image,
            sqrt_rcs_m=image_view.sqrt_rcs_m * gamma**2,
        ))
    if len(mixed_view):
        direct = mixed_view.positions_m
        image = _mirror_in_ground(direct, ground_z_m)
        range_direct = np.linalg.norm(direct, axis=1)
        range_image = np.linalg.norm(image, axis=1)
        range_mean = 0.5 * (range_direct + range_image)
        towards_image = image / range_image[:, None]
        gain_direct = element_gain_linear(direct / range_direct[:, None], budget)
        gain_image = element_gain_linear(towards_image, budget)
        with np.errstate(divide="ignore", invalid="ignore"):
            gain_ratio = np.where(gain_image > 0, gain_direct / gain_image, 0.0)
        correction = np.sqrt(gain_ratio) * range_mean**2 / (range_direct * range_image)
        gamma = ground_reflection_coefficient(
            _bounce_grazing_rad(direct, ground_z_m), wavelength_m=wavelength_m,
            permittivity=permittivity, roughness_rms_m=roughness_rms_m,
            polarization=polarization,
        )
        parts.append(dataclasses.replace(
            mixed_view, positions_m=towards_image * range_mean[:, None],
            sqrt_rcs_m=2.0 * gamma * correction * mixed_view.sqrt_rcs_m,
        ))
    return concat_scatterers(parts)
