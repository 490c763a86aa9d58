"""Velodyne VLP-16 ground-truth lidar, by ray casting the scene's surfaces.

The paper's ground truth is a VLP-16 "Puck" (Sec. 8 "Ground Truth"): 16 lasers, 3 cm
ranging error, rated to 100 m, yet with useful point density only to ~20-30 m. That
limit is geometry: the 16 beams are 2 degrees apart, so at 30 m neighbouring beams are
1.05 m apart vertically and a person is crossed by one or two of them; nothing here
thins the cloud artificially.

Geometry (Velodyne VLP-16 User Manual, rev. D, "Specifications"): 16 channels at
elevations -15 ... +15 degrees in 2 degree steps; 360 degree horizontal field of view;
azimuth resolution 0.1-0.4 degrees (0.2 degrees at 10 Hz, the default here); range
accuracy up to +-3 cm (modelled as 3 cm 1-sigma Gaussian, as the paper states);
measurement range up to 100 m.
"""

from __future__ import annotations

import numpy as np

from .geometry import GroundPlane, cast_rays
from .scene import Scene

__all__ = [
    "VLP16_ELEVATIONS_DEG",
    "VLP16_AZIMUTH_STEP_DEG",
    "VLP16_RANGE_NOISE_M",
    "VLP16_MAX_RANGE_M",
    "DEFAULT_LIDAR_ORIGIN_M",
    "simulate_lidar",
    "simulate_lidar_labelled",
]

VLP16_ELEVATIONS_DEG = tuple(float(e) for e in range(-15, 16, 2))
"""Elevation of the 16 lasers, -15 to +15 degrees in 2 degree steps (VLP-16 manual)."""

VLP16_AZIMUTH_STEP_DEG = 0.2
"""Azimuth step at a 10 Hz rotation rate (VLP-16 manual: 0.1-0.4 degrees)."""

VLP16_RANGE_NOISE_M = 0.03
"""Ranging error, 1 sigma (paper Sec. 8; VLP-16 manual: up to +-3 cm)."""

VLP16_MAX_RANGE_M = 100.0
"""Rated measurement range (VLP-16 manual; paper Sec. 1)."""

DEFAULT_LIDAR_ORIGIN_M = (0.0, 0.0, 0.3)
"""Lidar centre 30 cm above the radar on the sensor rig (an assumption of this project:
the paper mounts it beside the radar/camera but gives no offset)."""


def simulate_lidar(
    scene: Scene,
    *,
    rng: np.random.Generator,
    origin_m: tuple[float, float, float] = DEFAULT_LIDAR_ORIGIN_M,
    azimuth_fov_deg: float = 360.0,
    azimuth_step_deg: float = VLP16_AZIMUTH_STEP_DEG,
    elevations_deg: tuple[float, ...] = VLP16_ELEVATIONS_DEG,
    range_noise_m: float = VLP16_RANGE_NOISE_M,
    max_range_m: float = VLP16_MAX_RANGE_M,
    include_ground: bool = True,
) -> np.ndarray:
    """One lidar sweep of the scene as a point cloud in the radar frame.

    Parameters
    ----------
    scene : Scene
    rng : numpy.random.Generator
        Range-noise generator.
    origin_m : 3 floats
        Lidar centre in the radar frame (mounted level, axes parallel to the radar's).
    azimuth_fov_deg : float
        Azimuth span kept, centred on the radar boresight (+y); 360 for a full sweep.
    azimuth_step_deg, elevations_deg, range_noise_m, max_range_m
        Sensor geometry, VLP-16 by default.
    include_ground : bool
        Keep returns from the ground plane.

    Returns
    -------
    ndarray, float32, (N, 3)
        Points in the radar frame (the ``lidar.npy`` of a capture, CAPTURE_FORMAT.md).

    Notes
    -----
    Each laser firing is one ray (the ~3 mrad beam divergence is not modelled); the
    nearest surface within ``max_range_m`` returns, with Gaussian range noise along the
    ray. Surface reflectivity is not modelled: the paper (Sec. 9.3) sees dark car fronts
    vanish at 25-30 m and retro-reflectors return to 115 m, so the returns here are the
    geometric best case.

    References
    ----------
    Paper Sec. 8 ("Ground Truth") and Sec. 9.3 (lidar benchmark).
    """
    points_m, _ = simulate_lidar_labelled(
        scene, rng=rng, origin_m=origin_m, azimuth_fov_deg=azimuth_fov_deg,
        azimuth_step_deg=azimuth_step_deg, elevations_deg=elevations_deg,
        range_noise_m=range_noise_m, max_range_m=max_range_m, include_ground=include_ground,
    )
    return points_m


def simulate_lidar_labelled(
    scene: Scene,
    *,
    rng: np.random.Generator,
    origin_m: tuple[float, float, float] = DEFAULT_LIDAR_ORIGIN_M,
    azimuth_fov_deg: float = 360.0,
    azimuth_step_deg: float = VLP16_AZIMUTH_STEP_DEG,
    elevations_deg: tuple[float, ...] = VLP16_ELEVATIONS_DEG,
    range_noise_m: float = VLP16_RANGE_NOISE_M,
    max_range_m: float = VLP16_MAX_RANGE_M,
    include_ground: bool = True,
) -> tuple[np.ndarray, np.ndarray]:
    """As :func:`simulate_lidar`, plus the instance id of each point (0 = ground).

    Returns
    -------
    points_m : ndarray, float32, (N, 3)
    instance_ids : ndarray, int32, (N,)
        ``SceneObject.instance_id`` of the surface each point lies on, 0 for the ground.
    """
    origin = np.asarray(origin_m, dtype=np.float64).reshape(3)
    directions = _beam_directions(azimuth_fov_deg, azimuth_step_deg, elevations_deg)
    surfaces = [obj.primitives for obj in scene.objects]
    if include_ground:
        surfaces.append((GroundPlane(scene.ground_z_m),))
    t_m, hit_object = cast_rays(surfaces, origin, directions, max_range_m=max_range_m)
    hit = np.flatnonzero(hit_object >= 0)
    measured_m = t_m[hit] + rng.normal(0.0, range_noise_m, size=hit.size)
    points_m = origin + measured_m[:, None] * directions[hit]
    ids = np.array([obj.instance_id for obj in scene.objects] + [0], dtype=np.int32)
    return points_m.astype(np.float32), ids[hit_object[hit]]


def _beam_directions(
    azimuth_fov_deg: float, azimuth_step_deg: float, elevations_deg: tuple[float, ...]
) -> np.ndarray:
    """Unit directions (N, 3) of every firing, azimuth-major, radar-frame convention."""
    if not 0 < azimuth_fov_deg <= 360:
        raise ValueError(f"azimuth_fov_deg must be in (0, 360], got {azimuth_fov_deg}")
    if not azimuth_step_deg > 0:
        raise ValueError(f"azimuth_step_deg must be > 0, got {azimuth_step_deg}")
    n_azimuth = int(round(azimuth_fov_deg / azimuth_step_deg))
    if azimuth_fov_deg < 360:
        n_azimuth += 1  # both edges of a partial sweep
        azimuth_deg = -azimuth_fov_deg / 2 + azimuth_step_deg * np.arange(n_azimuth)
    else:
        azimuth_deg = -180.0 + azimuth_step_deg * np.arange(n_azimuth)
    azimuth = np.radians(azimuth_deg)[:, None]
    elevation = np.radians(np.asarray(elevations_deg, dtype=np.float64))[None, :]
    directions = np.stack(
        np.broadcast_arrays(
            np.sin(azimuth) * np.cos(elevation),
            np.cos(azimuth) * np.cos(elevation),
            np.sin(elevation),
        ),
        axis=-1,
    )
    return directions.reshape(-1, 3)
