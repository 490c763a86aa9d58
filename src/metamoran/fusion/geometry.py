"""Camera pixels to radar-frame rays, points, azimuth spans and the elevation-0 row.

Every mapping goes pixel (u, v) -> undistorted normalised camera coordinates
(``cv2.undistortPoints``) -> camera-frame point at the monocular depth -> radar frame
through the extrinsics (``p_radar = R p_cam + t``, CAPTURE_FORMAT.md). Because the camera
sits ~15 cm from the radar (paper Sec. 8, "Calibration"), a pixel's radar azimuth and
elevation depend on its depth (parallax); every function here therefore uses the
monocular depth of the pixel, never the bare ray.

References
----------
Paper Sec. 5.1 ("Detailed Algorithm"): the contour row "translates to elevation angle and
if radar and camera are co-located, we simply choose the centermost row"; with an offset
the row of radar elevation 0 is solved per column here.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from ..types import CameraModel, Extrinsics

__all__ = [
    "pixel_rays_camera",
    "pixels_to_radar_points",
    "azimuth_elevation",
    "AngularSpan",
    "angular_span",
    "mask_cut_by_frame",
    "elevation_zero_rows",
]


def pixel_rays_camera(pixels_uv: np.ndarray, camera: CameraModel) -> np.ndarray:
    """Undistorted camera-frame directions ``(x', y', 1)`` of pixels.

    Parameters
    ----------
    pixels_uv : ndarray, shape (N, 2)
        Pixel coordinates (u = column, v = row), (0, 0) the centre of the top-left pixel.
    camera : CameraModel
        Intrinsics ``K`` and OpenCV distortion ``dist``.

    Returns
    -------
    ndarray, shape (N, 3)
        Rays with unit z (multiply by a z-depth to get camera-frame points).
    """
    pixels_uv = np.asarray(pixels_uv, dtype=np.float64).reshape(-1, 1, 2)
    if pixels_uv.shape[0] == 0:
        return np.zeros((0, 3))
    normalised = cv2.undistortPoints(
        pixels_uv, np.asarray(camera.K, dtype=np.float64), np.asarray(camera.dist, np.float64)
    ).reshape(-1, 2)
    return np.column_stack([normalised, np.ones(len(normalised))])


def pixels_to_radar_points(
    pixels_uv: np.ndarray,
    depth_m: np.ndarray,
    camera: CameraModel,
    extrinsics: Extrinsics,
) -> np.ndarray:
    """Radar-frame 3-D points of pixels at their monocular depth.

    Parameters
    ----------
    pixels_uv : ndarray, shape (N, 2)
        Pixel coordinates (u, v).
    depth_m : ndarray, shape (N,)
        Monocular depth of each pixel: the camera z coordinate (planar depth, as
        monocular networks trained on KITTI report it), metres.
    camera, extrinsics : CameraModel, Extrinsics

    Returns
    -------
    ndarray, shape (N, 3)
        Points in the radar frame (x right, y forward, z up), metres.
    """
    rays = pixel_rays_camera(pixels_uv, camera)
    points_cam = rays * np.asarray(depth_m, dtype=np.float64).reshape(-1, 1)
    return extrinsics.camera_to_radar(points_cam)


def azimuth_elevation(points_m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Azimuth atan2(x, y) and elevation atan2(z, hypot(x, y)) of radar-frame points (rad)."""
    points_m = np.asarray(points_m, dtype=np.float64)
    x, y, z = points_m[..., 0], points_m[..., 1], points_m[..., 2]
    return np.arctan2(x, y), np.arctan2(z, np.hypot(x, y))


@dataclass(frozen=True)
class AngularSpan:
    """Radar azimuth interval ``[azimuth_min_rad, azimuth_max_rad]`` of one instance."""

    azimuth_min_rad: float
    azimuth_max_rad: float

    @property
    def centre_rad(self) -> float:
        return 0.5 * (self.azimuth_min_rad + self.azimuth_max_rad)

    @property
    def width_rad(self) -> float:
        return self.azimuth_max_rad - self.azimuth_min_rad

    def widened(self, guard_rad: float) -> AngularSpan:
        """The span grown by ``guard_rad`` on both sides."""
        return AngularSpan(self.azimuth_min_rad - guard_rad, self.azimuth_max_rad + guard_rad)

    def overlaps(self, other: AngularSpan) -> bool:
        """True if the two open intervals share some azimuth."""
        return bool(self.azimuth_min_rad < other.azimuth_max_rad
                    and self.azimuth_max_rad > other.azimuth_min_rad)

    def contains(self, azimuth_rad: np.ndarray) -> np.ndarray:
        azimuth_rad = np.asarray(azimuth_rad)
        return (azimuth_rad >= self.azimuth_min_rad) & (azimuth_rad <= self.azimuth_max_rad)

    def to_deg(self) -> list[float]:
        return [float(np.degrees(self.azimuth_min_rad)), float(np.degrees(self.azimuth_max_rad))]


def mask_cut_by_frame(mask: np.ndarray) -> bool:
    """Whether an instance mask reaches the left or right image edge: the object may
    continue outside the image, so the mask's azimuth span is a lower bound of its own."""
    return bool(mask[:, 0].any() or mask[:, -1].any())


def angular_span(
    mask: np.ndarray,
    depth_m: np.ndarray,
    camera: CameraModel,
    extrinsics: Extrinsics,
    *,
    fallback_depth_m: float = 20.0,
    max_pixels: int = 20000,
) -> AngularSpan:
    """Radar azimuth span of a mask, each pixel placed at its monocular depth.

    Parameters
    ----------
    mask : ndarray of bool, shape (H, W)
        Instance mask.
    depth_m : ndarray, shape (H, W)
        Monocular depth (camera z, metres; NaN where unknown).
    camera, extrinsics : CameraModel, Extrinsics
    fallback_depth_m : float, optional
        Depth used for pixels without a finite positive monocular depth.
    max_pixels : int, optional
        Evenly thinned to at most this many pixels (the span only needs the extremes;
        the outermost columns are always kept).

    Returns
    -------
    AngularSpan

    Notes
    -----
    The extremes of a mask are its leftmost and rightmost columns; keeping every pixel of
    those columns makes the thinning exact for the span up to parallax between rows.
    """
    rows, cols = np.nonzero(mask)
    if rows.size == 0:
        raise ValueError("empty mask has no angular span")
    if rows.size > max_pixels:
        step = int(np.ceil(rows.size / max_pixels))
        keep = np.zeros(rows.size, dtype=bool)
        keep[::step] = True
        keep |= (cols == cols.min()) | (cols == cols.max())
        rows, cols = rows[keep], cols[keep]
    depth = _finite_depth(depth_m[rows, cols], fallback_depth_m)
    points = pixels_to_radar_points(np.column_stack([cols, rows]), depth, camera, extrinsics)
    azimuth, _ = azimuth_elevation(points)
    return AngularSpan(float(azimuth.min()), float(azimuth.max()))


def elevation_zero_rows(
    mask: np.ndarray,
    depth_m: np.ndarray,
    camera: CameraModel,
    extrinsics: Extrinsics,
    *,
    fallback_depth_m: float = 20.0,
) -> dict[int, tuple[np.ndarray, np.ndarray]]:
    """Per mask column, the mask rows ordered by closeness to radar elevation 0.

    Parameters
    ----------
    mask : ndarray of bool, shape (H, W)
    depth_m : ndarray, shape (H, W)
        Monocular depth (camera z, metres).
    camera, extrinsics : CameraModel, Extrinsics
    fallback_depth_m : float, optional
        Depth for pixels without a finite positive monocular depth.

    Returns
    -------
    dict
        ``{column: (rows, elevation_rad)}``: the mask rows of that column sorted by
        ``|elevation|`` of their radar-frame point (at their own monocular depth), and
        those elevations.

    Notes
    -----
    With a camera offset from the radar the row that maps to radar elevation 0 is not
    the image centre row and varies with depth, hence per column (paper Sec. 5.1).
    """
    rows, cols = np.nonzero(mask)
    if rows.size == 0:
        return {}
    depth = _finite_depth(depth_m[rows, cols], fallback_depth_m)
    points = pixels_to_radar_points(np.column_stack([cols, rows]), depth, camera, extrinsics)
    _, elevation = azimuth_elevation(points)
    order = np.lexsort((np.abs(elevation), cols))
    rows, cols, elevation = rows[order], cols[order], elevation[order]
    starts = np.flatnonzero(np.r_[True, np.diff(cols) != 0])
    ends = np.r_[starts[1:], cols.size]
    return {int(cols[s]): (rows[s:e], elevation[s:e]) for s, e in zip(starts, ends, strict=True)}


def _finite_depth(depth_m: np.ndarray, fallback_depth_m: float) -> np.ndarray:
    depth = np.asarray(depth_m, dtype=np.float64).copy()
    bad = ~np.isfinite(depth) | (depth <= 0)
    if np.all(bad):
        depth[:] = fallback_depth_m
    elif np.any(bad):
        depth[bad] = np.median(depth[~bad])
    return depth
