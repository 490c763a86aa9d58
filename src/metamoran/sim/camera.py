"""Pinhole camera with OpenCV distortion: projection, pixel rays and scene rendering.

Frames (CAPTURE_FORMAT.md, "Coordinate frames"): the camera frame is OpenCV's (x right,
y down, z forward); ``types.Extrinsics`` maps it into the radar frame (x right, y
forward, z up) as ``p_radar = R p_cam + t``. The default mounting is the paper's: the
camera 15 cm above the radar, looking along the radar's boresight (Sec. 8, "System
Hardware"), ``R = [[1,0,0],[0,0,1],[0,-1,0]]``, ``t_m = [0, 0, 0.15]``.

Distortion is OpenCV's five-coefficient model ``(k1, k2, p1, p2, k3)`` (radial and
tangential), the model the paper's calibration removes (Sec. 8, "Calibration").
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import cv2
import numpy as np

from ..calib.camera import project_points as project_camera_points
from ..types import CameraModel, Extrinsics
from .geometry import GroundPlane, cast_rays
from .scene import Scene

__all__ = [
    "CameraRender",
    "default_camera_model",
    "default_extrinsics",
    "project_points",
    "pixel_rays",
    "unproject_pixels",
    "render",
]

DEFAULT_WIDTH_PX = 1224
DEFAULT_HEIGHT_PX = 1024
"""Image size of the capture bundles (CAPTURE_FORMAT.md, capture.json ``camera``)."""

DEFAULT_HORIZONTAL_FOV_DEG = 60.0
"""Horizontal field of view of the default camera: a Blackfly S (IMX530, 1.1") behind a
~12 mm lens, downsampled to 1224 px wide, sees about 60 degrees."""

DEFAULT_DIST = (-0.08, 0.012, 0.0004, -0.0003, 0.0)
"""Mild barrel distortion typical of a C-mount machine-vision lens (k1, k2, p1, p2, k3)."""

CAMERA_OFFSET_M = 0.15
"""Camera 15 cm from the radar (paper Sec. 8; REFERENCE.md §2)."""

_UNDISTORT_CRITERIA = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 30, 1e-9)
"""Iterate the undistortion to convergence (OpenCV's default is 5 fixed iterations)."""

_SKY_ZENITH_RGB = np.array([0.33, 0.52, 0.84])
"""RGB (0-1) of the sky overhead (a rendering choice of this project, for a readable
image; no camera measurement behind it). The sky is a vertical gradient to
:data:`_SKY_HORIZON_RGB`."""

_SKY_HORIZON_RGB = np.array([0.80, 0.86, 0.93])
"""RGB (0-1) of the sky at the horizon, also the colour distant surfaces fade to
(:data:`_HAZE_DISTANCE_M`); a rendering choice."""

_GROUND_RGB = np.array([0.42, 0.41, 0.40])
"""Albedo of the ground (grey asphalt; a rendering choice)."""

_AMBIENT = 0.35
"""Lambertian shading: the ambient share of a surface's albedo (light from the sky
hemisphere; dimensionless, a rendering choice with :data:`_DIFFUSE`)."""

_DIFFUSE = 0.75
"""Lambertian shading: the weight of the sunlit term (``max(0, n . sun)``, zero in a cast
shadow) on a surface's albedo (dimensionless, a rendering choice with :data:`_AMBIENT`)."""

_HAZE_DISTANCE_M = 1500.0
"""Aerial perspective: contrast falls by 1/e over this distance (clear day, ~5 km
visibility by Koschmieder's 3.9 / extinction)."""


@dataclass(frozen=True)
class CameraRender:
    """One rendered frame.

    Attributes
    ----------
    rgb : ndarray, uint8, (H, W, 3), or None
        None when :func:`render` was asked not to shade (``shade=False``).
    instance_map : ndarray, int32, (H, W)
        ``SceneObject.instance_id`` of the surface each pixel sees; 0 for ground and sky.
    z_depth_m : ndarray, float32, (H, W)
        Camera-frame z of the surface (OpenCV depth), NaN for sky.
    labels : dict
        ``{instance_id: label}`` for every object of the scene (visible or not).
    """

    rgb: np.ndarray | None
    instance_map: np.ndarray
    z_depth_m: np.ndarray
    labels: dict


def default_camera_model(
    *,
    width: int = DEFAULT_WIDTH_PX,
    height: int = DEFAULT_HEIGHT_PX,
    horizontal_fov_deg: float = DEFAULT_HORIZONTAL_FOV_DEG,
    dist: tuple = DEFAULT_DIST,
) -> CameraModel:
    """A camera model with square pixels and the principal point at the image centre.

    ``fx = fy = (width / 2) / tan(horizontal_fov / 2)``; ``cx = (width - 1) / 2`` since
    pixel (0, 0) is the centre of the top-left pixel.
    """
    if width <= 0 or height <= 0:
        raise ValueError(f"image size must be positive, got {width} x {height}")
    if not 0 < horizontal_fov_deg < 180:
        raise ValueError(f"horizontal_fov_deg must be in (0, 180), got {horizontal_fov_deg}")
    focal_px = (width / 2) / np.tan(np.radians(horizontal_fov_deg) / 2)
    K = np.array([
        [focal_px, 0.0, (width - 1) / 2],
        [0.0, focal_px, (height - 1) / 2],
        [0.0, 0.0, 1.0],
    ])
    return CameraModel(K=K, dist=np.asarray(dist, dtype=np.float64), width=width, height=height)


def default_extrinsics(*, offset_m: float = CAMERA_OFFSET_M) -> Extrinsics:
    """Camera looking along the radar boresight, ``offset_m`` above the radar."""
    rotation = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])
    return Extrinsics(rotation=rotation, translation_m=np.array([0.0, 0.0, offset_m]))


def _distortion(camera: CameraModel) -> np.ndarray:
    dist = np.zeros(5)
    given = np.asarray(camera.dist, dtype=np.float64).reshape(-1)[:5]
    dist[: len(given)] = given
    return dist


def project_points(
    points_radar_m: np.ndarray, camera: CameraModel, extrinsics: Extrinsics
) -> tuple[np.ndarray, np.ndarray]:
    """Pixel coordinates of radar-frame points.

    Parameters
    ----------
    points_radar_m : ndarray, shape (N, 3)
    camera : CameraModel
    extrinsics : Extrinsics

    Returns
    -------
    uv_px : ndarray, shape (N, 2)
        ``(u, v)`` with (0, 0) the centre of the top-left pixel; NaN behind the camera.
    z_cam_m : ndarray, shape (N,)
        Depth along the camera's optical axis.

    Notes
    -----
    Same result as ``cv2.projectPoints`` with the five-coefficient model, vectorised:
    the radar-to-camera transform, then :func:`metamoran.calib.camera.project_points`
    (the one implementation of the OpenCV model in the project).
    """
    points_cam = extrinsics.radar_to_camera(np.atleast_2d(points_radar_m))
    z = points_cam[:, 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        uv = project_camera_points(points_cam, np.asarray(camera.K, dtype=np.float64),
                                   _distortion(camera))
    uv[z <= 0] = np.nan
    return uv, z


def _undistort_pixels(uv_px: np.ndarray, camera: CameraModel) -> np.ndarray:
    """Normalized undistorted (x, y) of pixel coordinates (N, 2), via cv2.undistortPoints."""
    src = np.ascontiguousarray(uv_px, dtype=np.float64).reshape(-1, 1, 2)
    xy = cv2.undistortPoints(
        src, np.asarray(camera.K, dtype=np.float64), _distortion(camera),
        criteria=_UNDISTORT_CRITERIA,
    )
    return xy.reshape(-1, 2)


@functools.lru_cache(maxsize=4)
def _pixel_grid_rays(
    k_bytes: bytes, dist_bytes: bytes, width: int, height: int, rotation_bytes: bytes
) -> tuple[np.ndarray, np.ndarray]:
    """Radar-frame unit rays and z gain of every pixel centre, row-major, read-only.

    The iterative undistortion and rotation of ~1.25 M pixels cost about a second of CPU
    and depend only on the camera model and the mounting rotation, so they are memoised
    per model (keyed by the bytes of K, dist and R); identical to :func:`_rays_from_uv`
    on the full pixel grid.
    """
    camera = CameraModel(
        K=np.frombuffer(k_bytes).reshape(3, 3), dist=np.frombuffer(dist_bytes),
        width=width, height=height,
    )
    u, v = np.meshgrid(np.arange(width), np.arange(height))
    uv_px = np.stack([u.ravel(), v.ravel()], axis=1).astype(np.float64)
    directions, z_per_unit_length = _rays_from_uv(
        uv_px, camera, np.frombuffer(rotation_bytes).reshape(3, 3)
    )
    directions.setflags(write=False)
    z_per_unit_length.setflags(write=False)
    return directions, z_per_unit_length


def _rays_from_uv(
    uv_px: np.ndarray, camera: CameraModel, rotation: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    xy = _undistort_pixels(uv_px, camera)
    rays_cam = np.concatenate([xy, np.ones((len(xy), 1))], axis=1)
    norm = np.linalg.norm(rays_cam, axis=1)
    rays_cam /= norm[:, None]
    return rays_cam @ rotation.T, 1.0 / norm


def pixel_rays(
    camera: CameraModel, extrinsics: Extrinsics, uv_px: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rays through pixels, in the radar frame.

    Parameters
    ----------
    camera, extrinsics
        The camera and its mounting.
    uv_px : ndarray, shape (N, 2), optional
        Pixel coordinates; default the centre of every pixel, row-major (H * W rays).

    Returns
    -------
    origin_m : ndarray, shape (3,)
        The camera centre in the radar frame.
    directions : ndarray, shape (N, 3)
        Unit ray directions in the radar frame.
    z_per_unit_length : ndarray, shape (N,)
        Camera-frame z gained per metre along each ray (to turn ray length into depth).
    """
    rotation = np.asarray(extrinsics.rotation, dtype=np.float64)
    if uv_px is None:
        directions, z_per_unit_length = _pixel_grid_rays(
            np.asarray(camera.K, dtype=np.float64).tobytes(), _distortion(camera).tobytes(),
            int(camera.width), int(camera.height), np.ascontiguousarray(rotation).tobytes(),
        )
    else:
        directions, z_per_unit_length = _rays_from_uv(uv_px, camera, rotation)
    return np.asarray(extrinsics.translation_m, dtype=np.float64), directions, z_per_unit_length


def unproject_pixels(
    uv_px: np.ndarray, z_cam_m: np.ndarray, camera: CameraModel, extrinsics: Extrinsics
) -> np.ndarray:
    """Radar-frame points (N, 3) seen at pixels ``uv_px`` (N, 2) at camera depth ``z_cam_m``.

    The inverse of :func:`project_points` (through the distortion model).
    """
    xy = _undistort_pixels(np.atleast_2d(uv_px), camera)
    z = np.asarray(z_cam_m, dtype=np.float64).reshape(-1)
    points_cam = np.concatenate([xy * z[:, None], z[:, None]], axis=1)
    return extrinsics.camera_to_radar(points_cam)


def render(
    scene: Scene,
    camera: CameraModel,
    extrinsics: Extrinsics,
    *,
    rng: np.random.Generator | None = None,
    sun_direction: tuple[float, float, float] = (-0.4, -0.3, 0.85),
    noise_std: float = 0.01,
    shadows: bool = True,
    max_range_m: float = 2000.0,
    shade: bool = True,
) -> CameraRender:
    """Ray-trace a scene into an RGB image, instance map and z-depth.

    Parameters
    ----------
    scene : Scene
        Objects (instance ids must be > 0) and the ground plane, radar frame.
    camera : CameraModel
    extrinsics : Extrinsics
    rng : numpy.random.Generator, optional
        Sensor-noise generator (default ``default_rng(0)``).
    sun_direction : 3 floats
        Direction towards the sun in the radar frame (normalised here).
    noise_std : float
        Standard deviation of additive sensor noise, as a fraction of full scale.
    shadows : bool
        Cast shadow rays towards the sun.
    max_range_m : float
        Surfaces farther than this are drawn as sky (NaN depth).
    shade : bool
        Compute the RGB image. With False only the instance map and z-depth are made
        (``rgb`` is None): the same arrays as with True, and ``rng`` is advanced by the
        same sensor-noise draws, so what is drawn from it afterwards (the vision error
        models) is unchanged too. For consumers that never look at the pixels; the
        shading (normals, texture, shadow rays, haze) is about 2/3 of the render.

    Returns
    -------
    CameraRender

    Notes
    -----
    One ray per pixel through the distortion model (pixel grid undistorted once with
    ``cv2.undistortPoints``), nearest hit by :func:`metamoran.sim.geometry.cast_rays`.
    Masks in ``instance_map`` therefore cover only the visible part of partly occluded
    objects (the partial-LOS cases of paper Sec. 7). Shading is Lambertian with the
    object's ``color_rgb`` under sun plus ambient sky light, a textured asphalt ground,
    a sky gradient, aerial haze and Gaussian sensor noise.
    """
    rng = np.random.default_rng(0) if rng is None else rng
    _check_ids(scene)
    origin_m, directions, z_per_m = pixel_rays(camera, extrinsics)
    surfaces = [obj.primitives for obj in scene.objects] + [(GroundPlane(scene.ground_z_m),)]
    t_m, hit_object = cast_rays(surfaces, origin_m, directions, max_range_m=max_range_m)
    n_pixels = len(directions)
    sky = hit_object < 0
    hit = np.flatnonzero(~sky)
    rgb = None
    if shade:
        rgb = _shaded_rgb(scene, surfaces, origin_m, directions, t_m, hit_object, sky, hit,
                          sun_direction=sun_direction, shadows=shadows)
        rgb += rng.normal(0.0, noise_std, size=rgb.shape)
    else:  # the same draws, so the stream continues where it would have
        rng.normal(0.0, noise_std, size=(n_pixels, 3))

    shape = (camera.height, camera.width)
    instance_ids = np.array([obj.instance_id for obj in scene.objects] + [0], dtype=np.int32)
    instance_map = np.zeros(n_pixels, dtype=np.int32)
    instance_map[hit] = instance_ids[hit_object[hit]]
    z_depth = np.full(n_pixels, np.nan, dtype=np.float32)
    z_depth[hit] = t_m[hit] * z_per_m[hit]
    if rgb is not None:
        rgb = np.clip(np.round(rgb * 255), 0, 255).astype(np.uint8).reshape(*shape, 3)
    return CameraRender(
        rgb=rgb,
        instance_map=instance_map.reshape(shape),
        z_depth_m=z_depth.reshape(shape),
        labels={obj.instance_id: obj.label for obj in scene.objects},
    )


def _shaded_rgb(
    scene: Scene, surfaces: list, origin_m: np.ndarray, directions: np.ndarray,
    t_m: np.ndarray, hit_object: np.ndarray, sky: np.ndarray, hit: np.ndarray, *,
    sun_direction: tuple[float, float, float], shadows: bool,
) -> np.ndarray:
    """Linear RGB (n_pixels, 3) before sensor noise: sky gradient, Lambertian shading
    under sun and ambient light with cast shadows, aerial haze."""
    ground_index = len(scene.objects)
    sun = np.asarray(sun_direction, dtype=np.float64)
    sun = sun / np.linalg.norm(sun)
    rgb = np.empty((len(directions), 3))
    rgb[sky] = _sky_colour(directions[sky])
    points_m = origin_m + t_m[hit, None] * directions[hit]
    normals = _hit_normals(scene, hit_object[hit], points_m, directions[hit], ground_index)
    albedo = _albedo(scene, hit_object[hit], points_m, ground_index)
    lit = np.clip(normals @ sun, 0.0, None)
    if shadows:
        lit *= _sunlit(surfaces, points_m + normals * 1e-3, sun)
    shaded = albedo * (_AMBIENT + _DIFFUSE * lit)[:, None]
    haze = np.exp(-t_m[hit] / _HAZE_DISTANCE_M)[:, None]
    rgb[hit] = shaded * haze + _SKY_HORIZON_RGB * (1 - haze)
    return rgb


def _check_ids(scene: Scene) -> None:
    ids = [obj.instance_id for obj in scene.objects]
    if any(i <= 0 for i in ids):
        raise ValueError(f"instance ids must be > 0 (0 is background), got {ids}")
    if len(set(ids)) != len(ids):
        raise ValueError(f"instance ids must be unique, got {ids}")


def _sky_colour(directions: np.ndarray) -> np.ndarray:
    elevation = np.clip(directions[:, 2], 0.0, 1.0) ** 0.6
    return _SKY_HORIZON_RGB + (_SKY_ZENITH_RGB - _SKY_HORIZON_RGB) * elevation[:, None]


def _hit_normals(
    scene: Scene, hit_object: np.ndarray, points_m: np.ndarray, directions: np.ndarray,
    ground_index: int,
) -> np.ndarray:
    """Normal of the primitive each ray hit, turned towards the camera (two-sided plates)."""
    normals = np.zeros_like(points_m)
    normals[hit_object == ground_index] = (0.0, 0.0, 1.0)
    for index, obj in enumerate(scene.objects):
        rows = np.flatnonzero(hit_object == index)
        if rows.size == 0:
            continue
        if len(obj.primitives) == 1:
            normals[rows] = obj.primitives[0].normal_at(points_m[rows])
            continue
        # Which primitive: the one whose surface the point lies on (smallest residual
        # distance of a ray started just before the point).
        start = points_m[rows] - directions[rows] * 1e-3
        t_each = np.stack([p.intersect(start, directions[rows]) for p in obj.primitives])
        owner = np.argmin(np.abs(t_each - 1e-3), axis=0)
        for k, primitive in enumerate(obj.primitives):
            sel = rows[owner == k]
            if sel.size:
                normals[sel] = primitive.normal_at(points_m[sel])
    facing_away = np.einsum("ij,ij->i", normals, directions) > 0
    normals[facing_away] *= -1
    return normals


def _ground_texture(points_m: np.ndarray) -> np.ndarray:
    """Asphalt brightness factor ~[0.8, 1.2]: two octaves of bilinear value noise in x, y
    (fine grain 5 cm, patches 1.5 m), fixed so that the ground looks the same in every
    frame of a scene."""
    table = np.random.default_rng(20_210_614).uniform(-1.0, 1.0, size=(2, 97, 89))
    factor = np.ones(len(points_m))
    for octave, (cell_m, weight) in enumerate(((0.05, 0.07), (1.5, 0.12))):
        gx, gy = points_m[:, 0] / cell_m, points_m[:, 1] / cell_m
        ix, iy = np.floor(gx), np.floor(gy)
        fx, fy = gx - ix, gy - iy
        ix, iy = ix.astype(np.int64), iy.astype(np.int64)
        noise = table[octave]
        x0, x1, y0, y1 = ix % 97, (ix + 1) % 97, iy % 89, (iy + 1) % 89
        value = (noise[x0, y0] * (1 - fx) + noise[x1, y0] * fx) * (1 - fy) + (
            noise[x0, y1] * (1 - fx) + noise[x1, y1] * fx
        ) * fy
        factor += weight * value
    return factor


def _albedo(
    scene: Scene, hit_object: np.ndarray, points_m: np.ndarray, ground_index: int
) -> np.ndarray:
    colours = np.array([obj.color_rgb for obj in scene.objects] + [_GROUND_RGB], dtype=float)
    albedo = colours[hit_object]
    ground = hit_object == ground_index
    albedo[ground] *= _ground_texture(points_m[ground])[:, None]
    return albedo


def _sunlit(surfaces: list, points_m: np.ndarray, sun: np.ndarray) -> np.ndarray:
    """1 where the sun is visible from a point, 0 in shadow (objects only, not ground)."""
    objects = surfaces[:-1]
    if not objects:
        return np.ones(len(points_m))
    _, blocker = cast_rays(objects, points_m, sun, max_range_m=500.0)
    return (blocker < 0).astype(np.float64)
