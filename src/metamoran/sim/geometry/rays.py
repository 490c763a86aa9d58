""":func:`cast_rays`: the first surface each ray hits, over a set of primitives,
with bounding-box culling per angular band of rays (``_RayBands``).
"""

from __future__ import annotations

import numpy as np

from .primitives import _in_plane_axes


def _primitive_bounds(primitives: tuple) -> tuple[np.ndarray, np.ndarray]:
    lows, highs = zip(*(primitive.bounds() for primitive in primitives), strict=True)
    return np.min(lows, axis=0), np.max(highs, axis=0)



def cast_rays(
    primitives_by_object: list | tuple,
    origins_m: np.ndarray,
    directions: np.ndarray,
    *,
    max_range_m: float = np.inf,
) -> tuple[np.ndarray, np.ndarray]:
    """Nearest hit of each ray over all objects.

    Parameters
    ----------
    primitives_by_object : sequence of sequences of primitives
        Entry ``k`` holds the surfaces of object ``k``.
    origins_m : ndarray, shape (3,) or (N, 3)
        Ray origins in the radar frame.
    directions : ndarray, shape (N, 3) or (3,)
        Unit ray directions; a single (3,) vector means parallel rays (e.g. towards the
        sun from many points).
    max_range_m : float, optional
        Hits beyond this distance are ignored.

    Returns
    -------
    t_m : ndarray, shape (N,)
        Distance to the nearest hit, ``inf`` where the ray hits nothing.
    object_index : ndarray of int, shape (N,)
        Index ``k`` of the object hit, -1 where none.

    Notes
    -----
    Equivalent to intersecting every ray with every primitive and keeping the minimum
    (the tests check this against brute force). Bounding-volume culling makes it fast:
    an object's primitives are only tested on the rays that pass through the sphere
    bounding its axis-aligned box no farther than the nearest hit so far, and each
    primitive only on the rays through its own bounding sphere. When the rays share an
    origin (a camera, a lidar) they are binned once by azimuth and elevation, and an
    object is only tested on the bins its box can subtend (its screen-space bounding
    rectangle); parallel rays are binned by their offsets across the common direction
    the same way. A 1224 x 1024 render of ~50
    primitives then casts its rays in well under a second.
    """
    directions = np.asarray(directions, dtype=np.float64)
    origins_m = np.asarray(origins_m, dtype=np.float64)
    if directions.ndim == 1 and origins_m.ndim == 1:
        directions = directions[None, :]
    if directions.ndim == 2 and origins_m.ndim == 2 and origins_m.shape != directions.shape:
        raise ValueError(
            f"origins_m {origins_m.shape} and directions {directions.shape} differ"
        )
    n_rays = len(directions) if directions.ndim == 2 else len(origins_m)
    bands = _RayBands(origins_m, directions)
    best_t = np.full(n_rays, float(max_range_m))
    best_object = np.full(n_rays, -1, dtype=np.int64)
    for object_index, primitives in enumerate(primitives_by_object):
        if len(primitives) == 0:
            continue
        candidates = bands.rays_through(_primitive_bounds(tuple(primitives)), best_t)
        if candidates.size == 0:
            continue
        sub_origins = bands.origins_of(candidates)
        sub_dirs = bands.directions_of(candidates)
        object_t = np.full(len(candidates), np.inf)
        for primitive in primitives:
            inner = _rays_through_bounds(primitive.bounds(), sub_origins, sub_dirs, object_t)
            if inner.size == len(candidates):
                np.minimum(object_t, primitive.intersect(sub_origins, sub_dirs), out=object_t)
            elif inner.size:
                inner_origins = sub_origins if sub_origins.ndim == 1 else sub_origins[inner]
                inner_dirs = sub_dirs if sub_dirs.ndim == 1 else sub_dirs[inner]
                t = primitive.intersect(inner_origins, inner_dirs)
                object_t[inner] = np.minimum(object_t[inner], t)
        closer = object_t < best_t[candidates]
        best_t[candidates[closer]] = object_t[closer]
        best_object[candidates[closer]] = object_index
    best_t[best_object < 0] = np.inf
    return best_t, best_object


class _RayBands:
    """Rays binned on a 2-D grid of one angle pair so a box selects a few bins.

    Shared origin: the keys are each ray's azimuth ``atan2(x, y)`` and elevation
    ``asin(z)``; an axis-aligned box seen from the origin spans a conservative
    azimuth/elevation rectangle (:func:`_angular_range`), so only rays in the bins
    overlapping it can hit the box. Parallel rays: the keys are the origins' offsets
    along two axes perpendicular to the common direction, and a box spans the range of
    its projected corners. Otherwise no binning: every ray is a candidate.
    """

    _MIN_RAYS_FOR_BINS = 4096
    _N_BINS = 128

    def __init__(self, origins_m: np.ndarray, directions: np.ndarray) -> None:
        self.origins_m = origins_m
        self.directions = directions
        self.n_rays = len(directions) if directions.ndim == 2 else len(origins_m)
        self.mode = "all"
        if self.n_rays < self._MIN_RAYS_FOR_BINS:
            return
        if origins_m.ndim == 1:
            self.mode = "origin"
            keys = (
                np.arctan2(directions[:, 0], directions[:, 1]),
                np.arcsin(np.clip(directions[:, 2], -1.0, 1.0)),
            )
        elif directions.ndim == 1:
            self.mode = "direction"
            self.axes = _in_plane_axes(directions / np.linalg.norm(directions))
            keys = (origins_m @ self.axes[0], origins_m @ self.axes[1])
        else:
            return
        n = self._N_BINS
        self.low = np.array([k.min() for k in keys])
        span = np.array([k.max() for k in keys]) - self.low
        self.width = np.where(span > 0, span / n, 1.0)
        index = [
            np.clip(((k - lo) / w).astype(np.int64), 0, n - 1)
            for k, lo, w in zip(keys, self.low, self.width, strict=True)
        ]
        bins = (index[1] * n + index[0]).astype(np.uint16)  # row = second key
        self.order = np.argsort(bins, kind="stable")  # radix sort for 16-bit keys
        self.bin_start = np.searchsorted(bins[self.order], np.arange(n * n + 1))

    def origins_of(self, rays: np.ndarray) -> np.ndarray:
        return self.origins_m if self.origins_m.ndim == 1 else self.origins_m[rays]

    def directions_of(self, rays: np.ndarray) -> np.ndarray:
        return self.directions if self.directions.ndim == 1 else self.directions[rays]

    def _candidates(self, bounds: tuple[np.ndarray, np.ndarray]) -> np.ndarray | None:
        """Rays in the bins a box can reach, None for all rays."""
        if self.mode == "origin":
            ranges = _angular_range(bounds, self.origins_m)
            if ranges is None:
                return None
        elif self.mode == "direction":
            low, high = bounds
            corners = np.array(np.meshgrid(*zip(low, high, strict=True))).reshape(3, -1).T
            projected = corners @ np.stack(self.axes).T
            ranges = (projected.min(axis=0), projected.max(axis=0))
        else:
            return None
        n = self._N_BINS
        first = np.floor((ranges[0] - self.low) / self.width).astype(np.int64)
        last = np.floor((ranges[1] - self.low) / self.width).astype(np.int64)
        if np.any(last < 0) or np.any(first > n - 1):
            return np.zeros(0, dtype=np.int64)
        first, last = np.clip(first, 0, n - 1), np.clip(last, 0, n - 1)
        rows = np.arange(first[1], last[1] + 1)
        starts = self.bin_start[rows * n + first[0]]
        stops = self.bin_start[rows * n + last[0] + 1]
        return np.concatenate([self.order[a:b] for a, b in zip(starts, stops, strict=True)])

    def rays_through(self, bounds: tuple[np.ndarray, np.ndarray], limit_t: np.ndarray):
        low, high = bounds
        if not np.all(np.isfinite(low)) or not np.all(np.isfinite(high)):
            return np.arange(self.n_rays)
        band = self._candidates(bounds)
        if band is None:
            band = np.arange(self.n_rays)
        if band.size == 0:
            return band
        hit = _rays_through_bounds(
            bounds, self.origins_of(band), self.directions_of(band), limit_t[band]
        )
        return band[hit]


def _angular_range(
    bounds: tuple[np.ndarray, np.ndarray], origin_m: np.ndarray
) -> tuple[np.ndarray, np.ndarray] | None:
    """Conservative (azimuth, elevation) ranges of a box seen from ``origin_m``.

    Azimuth: the extreme corners of the footprint, unless the footprint holds the origin
    or straddles the -y axis (where azimuth wraps): then the full circle. Elevation: with
    the footprint between horizontal distances ``d_min`` and ``d_max``, the top edge is
    seen at most at ``atan2(z_top, d_min)`` (or ``d_max`` below the origin), the bottom
    at least at ``atan2(z_bottom, d_min)`` (or ``d_max`` above). None if the origin is
    inside the box.
    """
    low = bounds[0] - origin_m
    high = bounds[1] - origin_m
    (x0, y0, z0), (x1, y1, z1) = low, high
    inside_footprint = x0 <= 0 <= x1 and y0 <= 0 <= y1
    if inside_footprint and z0 <= 0 <= z1:
        return None
    xs, ys = np.array([x0, x1, x0, x1]), np.array([y0, y0, y1, y1])
    d_max = float(np.hypot(xs, ys).max())
    d_min = float(np.hypot(max(x0, 0.0, -x1), max(y0, 0.0, -y1)))
    if inside_footprint or (x0 <= 0 <= x1 and y1 < 0):
        azimuth = (-np.pi, np.pi)
    else:
        corner_azimuth = np.arctan2(xs, ys)
        azimuth = (corner_azimuth.min(), corner_azimuth.max())
    elevation_high = np.arctan2(z1, d_min if z1 >= 0 else d_max)
    elevation_low = np.arctan2(z0, d_min if z0 <= 0 else d_max)
    return (np.array([azimuth[0], elevation_low]), np.array([azimuth[1], elevation_high]))


def _rays_through_bounds(
    bounds: tuple[np.ndarray, np.ndarray], origins_m: np.ndarray, directions: np.ndarray,
    limit_t: np.ndarray,
) -> np.ndarray:
    """Indices of rays that pass through the sphere around the box ``bounds`` nearer
    than ``limit_t`` (a conservative test: it never drops a ray that hits the box).

    ``origins_m`` or ``directions`` may be a single (3,) vector shared by all rays.
    """
    low, high = bounds
    n_rays = len(limit_t)
    if not np.all(np.isfinite(low)) or not np.all(np.isfinite(high)):
        return np.arange(n_rays)
    center = (low + high) / 2
    radius_m = np.linalg.norm(high - low) / 2 + 1e-6
    to_center = center - origins_m
    if to_center.ndim == 1:
        along_m = directions @ to_center
        distance2 = to_center @ to_center
    elif directions.ndim == 1:
        along_m = to_center @ directions
        distance2 = np.einsum("ij,ij->i", to_center, to_center)
    else:
        along_m = np.einsum("ij,ij->i", directions, to_center)
        distance2 = np.einsum("ij,ij->i", to_center, to_center)
    miss2 = distance2 - along_m * along_m  # squared distance of the ray to the centre
    hit = (miss2 <= radius_m * radius_m) & (along_m + radius_m > 0)
    hit &= along_m - radius_m < limit_t
    if hit.ndim == 0:
        hit = np.full(n_rays, bool(hit))
    return np.flatnonzero(hit)

