"""The ray-castable surface primitives: :class:`Box`, :class:`Cylinder`,
:class:`Sphere`, :class:`Plate`, :class:`Disc` and :class:`GroundPlane`.

Each implements :class:`metamoran.sim.scene.Primitive` (``intersect``, ``normal_at``) plus
``bounds()``, ``contains()`` (closed solids) and ``sample_surface()``
(:class:`SurfaceSamples`), with the vector, grid and hit helpers they share.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

_HIT_EPSILON_M = 1e-6
"""Smallest accepted hit distance: rays leaving a surface do not re-hit it."""

_UP = np.array([0.0, 0.0, 1.0])


class SurfaceSamples(NamedTuple):
    """Points sampled on surfaces: ``points_m`` (M, 3), unit ``normals`` (M, 3) and the
    surface ``area_m2`` (M,) each point stands for."""

    points_m: np.ndarray
    normals: np.ndarray
    area_m2: np.ndarray


def heading_vector(yaw_rad: float) -> np.ndarray:
    """Unit horizontal vector of heading ``yaw_rad`` (azimuth convention), shape (3,)."""
    return np.array([np.sin(yaw_rad), np.cos(yaw_rad), 0.0])


def _as_rays(origins_m: np.ndarray, directions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Both as (N, 3) (read-only broadcast views where one was a single vector)."""
    directions = np.atleast_2d(np.asarray(directions, dtype=np.float64))
    origins_m = np.atleast_2d(np.asarray(origins_m, dtype=np.float64))
    shape = np.broadcast_shapes(origins_m.shape, directions.shape)
    return np.broadcast_to(origins_m, shape), np.broadcast_to(directions, shape)


def _vec3(value: object, name: str) -> np.ndarray:
    array = np.asarray(value, dtype=np.float64).reshape(-1)
    if array.shape != (3,) or not np.all(np.isfinite(array)):
        raise ValueError(f"{name} must be 3 finite numbers, got {value!r}")
    return array


def _positive(value: float, name: str) -> float:
    value = float(value)
    if not value > 0:
        raise ValueError(f"{name} must be > 0, got {value}")
    return value


def _unit(value: object, name: str) -> np.ndarray:
    vector = _vec3(value, name)
    norm = np.linalg.norm(vector)
    if norm == 0:
        raise ValueError(f"{name} must be non-zero")
    return vector / norm


def _grid_1d(length_m: float, spacing_m: float) -> np.ndarray:
    """Cell centres covering [-length/2, length/2] with a pitch of at most spacing_m."""
    count = max(1, int(np.ceil(length_m / spacing_m - 1e-9)))
    return (np.arange(count) + 0.5) * (length_m / count) - length_m / 2


def _rect_samples(
    center: np.ndarray, axis_a: np.ndarray, axis_b: np.ndarray, size_a: float, size_b: float,
    normal: np.ndarray, spacing_m: float,
) -> SurfaceSamples:
    a = _grid_1d(size_a, spacing_m)
    b = _grid_1d(size_b, spacing_m)
    aa, bb = np.meshgrid(a, b, indexing="ij")
    points = center + aa.reshape(-1, 1) * axis_a + bb.reshape(-1, 1) * axis_b
    area = np.full(len(points), size_a * size_b / len(points))
    return SurfaceSamples(points, np.broadcast_to(normal, points.shape).copy(), area)


def _in_plane_axes(normal: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(u, v): u horizontal (width), v 'up' within the plane (height), both ⟂ normal."""
    u = np.cross(_UP, normal)
    if np.linalg.norm(u) < 1e-9:  # horizontal surface: width along x
        u = np.array([1.0, 0.0, 0.0])
    u = u / np.linalg.norm(u)
    v = np.cross(normal, u)
    return u, v / np.linalg.norm(v)


def _slab_hits(
    local_origins: np.ndarray, local_dirs: np.ndarray, half: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Entry/exit distances of rays through an axis-aligned box centred at 0."""
    with np.errstate(divide="ignore", invalid="ignore"):
        inverse = 1.0 / local_dirs
        t1 = (-half - local_origins) * inverse
        t2 = (half - local_origins) * inverse
    # A ray parallel to a slab and outside it gives nan/inf: make it miss.
    t_low = np.where(np.isnan(t1), -np.inf, np.minimum(t1, t2))
    t_high = np.where(np.isnan(t2), np.inf, np.maximum(t1, t2))
    outside_parallel = (local_dirs == 0) & (np.abs(local_origins) > half)
    t_near = t_low.max(axis=1)
    t_far = t_high.min(axis=1)
    t_far[outside_parallel.any(axis=1)] = -np.inf
    return t_near, t_far


def _first_positive(t_near: np.ndarray, t_far: np.ndarray) -> np.ndarray:
    hit = (t_near <= t_far) & (t_far > _HIT_EPSILON_M)
    t = np.where(t_near > _HIT_EPSILON_M, t_near, t_far)
    return np.where(hit, t, np.inf)


@dataclass(frozen=True)
class Box:
    """Oriented box standing upright, rotated by ``yaw_rad`` about the vertical.

    Parameters
    ----------
    center_m : array_like, shape (3,)
        Centre of the box volume.
    size_m : array_like, shape (3,)
        ``(length, width, height)``: length along the heading ``yaw_rad``.
    yaw_rad : float
        Heading (azimuth convention, see module docstring).
    """

    center_m: np.ndarray
    size_m: np.ndarray
    yaw_rad: float = 0.0
    _axes: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "center_m", _vec3(self.center_m, "center_m"))
        size = _vec3(self.size_m, "size_m")
        if np.any(size <= 0):
            raise ValueError(f"size_m must be positive, got {size}")
        object.__setattr__(self, "size_m", size)
        heading = heading_vector(self.yaw_rad)
        lateral = np.cross(heading, _UP)  # right of the heading
        # Rows: local axes (length, width, height) expressed in the radar frame.
        object.__setattr__(self, "_axes", np.stack([heading, lateral, _UP]))

    def _to_local(self, points_m: np.ndarray) -> np.ndarray:
        return (points_m - self.center_m) @ self._axes.T

    def intersect(self, origins_m: np.ndarray, directions: np.ndarray) -> np.ndarray:
        origins_m, directions = _as_rays(origins_m, directions)
        t_near, t_far = _slab_hits(
            self._to_local(origins_m), directions @ self._axes.T, self.size_m / 2
        )
        return _first_positive(t_near, t_far)

    def normal_at(self, points_m: np.ndarray) -> np.ndarray:
        local = self._to_local(np.atleast_2d(points_m)) / (self.size_m / 2)
        face = np.argmax(np.abs(local), axis=1)
        sign = np.sign(local[np.arange(len(local)), face])
        sign[sign == 0] = 1.0
        return sign[:, None] * self._axes[face]

    def contains(self, points_m: np.ndarray) -> np.ndarray:
        """True for points strictly inside the box (by more than 1 mm)."""
        local = np.abs(self._to_local(np.atleast_2d(points_m)))
        return np.all(local < self.size_m / 2 - 1e-3, axis=1)

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        corners = np.array(np.meshgrid([-1, 1], [-1, 1], [-1, 1])).reshape(3, -1).T
        world = self.center_m + (corners * self.size_m / 2) @ self._axes
        return world.min(axis=0), world.max(axis=0)

    def sample_surface(self, spacing_m: float) -> SurfaceSamples:
        parts = []
        for axis in range(3):
            others = [k for k in range(3) if k != axis]
            for sign in (-1.0, 1.0):
                normal = sign * self._axes[axis]
                center = self.center_m + normal * self.size_m[axis] / 2
                parts.append(_rect_samples(
                    center, self._axes[others[0]], self._axes[others[1]],
                    self.size_m[others[0]], self.size_m[others[1]], normal, spacing_m,
                ))
        return _concat_samples(parts)


@dataclass(frozen=True)
class Cylinder:
    """Vertical closed cylinder from ``base_center_m`` up by ``height_m``."""

    base_center_m: np.ndarray
    radius_m: float
    height_m: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "base_center_m", _vec3(self.base_center_m, "base_center_m"))
        object.__setattr__(self, "radius_m", _positive(self.radius_m, "radius_m"))
        object.__setattr__(self, "height_m", _positive(self.height_m, "height_m"))

    def intersect(self, origins_m: np.ndarray, directions: np.ndarray) -> np.ndarray:
        origins_m, directions = _as_rays(origins_m, directions)
        rel = origins_m - self.base_center_m
        ox, oy, oz = rel[:, 0], rel[:, 1], rel[:, 2]
        dx, dy, dz = directions[:, 0], directions[:, 1], directions[:, 2]
        # Side: |o_xy + t d_xy|^2 = r^2; the slab 0 <= z <= h bounds the caps.
        a = dx * dx + dy * dy
        b = ox * dx + oy * dy
        c = ox * ox + oy * oy - self.radius_m**2
        disc = b * b - a * c
        with np.errstate(divide="ignore", invalid="ignore"):
            root = np.sqrt(np.maximum(disc, 0.0))
            t_side_near = np.where(a > 0, (-b - root) / a, np.where(c <= 0, -np.inf, np.inf))
            t_side_far = np.where(a > 0, (-b + root) / a, np.where(c <= 0, np.inf, -np.inf))
            t_z1 = (0.0 - oz) / dz
            t_z2 = (self.height_m - oz) / dz
        side_miss = (a > 0) & (disc < 0)
        inside_z = (oz >= 0) & (oz <= self.height_m)
        t_z_near = np.where(dz == 0, np.where(inside_z, -np.inf, np.inf), np.minimum(t_z1, t_z2))
        t_z_far = np.where(dz == 0, np.where(inside_z, np.inf, -np.inf), np.maximum(t_z1, t_z2))
        t_near = np.maximum(t_side_near, t_z_near)
        t_far = np.minimum(t_side_far, t_z_far)
        t_far[side_miss] = -np.inf
        return _first_positive(t_near, t_far)

    def normal_at(self, points_m: np.ndarray) -> np.ndarray:
        rel = np.atleast_2d(points_m) - self.base_center_m
        radial = np.hypot(rel[:, 0], rel[:, 1])
        distance_to_side = np.abs(radial - self.radius_m)
        distance_to_bottom = np.abs(rel[:, 2])
        distance_to_top = np.abs(rel[:, 2] - self.height_m)
        normals = np.zeros_like(rel)
        with np.errstate(divide="ignore", invalid="ignore"):
            normals[:, 0] = rel[:, 0] / radial
            normals[:, 1] = rel[:, 1] / radial
        normals = np.nan_to_num(normals)
        on_top = (distance_to_top < distance_to_side) & (distance_to_top <= distance_to_bottom)
        on_bottom = (distance_to_bottom < distance_to_side) & ~on_top
        normals[on_top] = _UP
        normals[on_bottom] = -_UP
        return normals

    def contains(self, points_m: np.ndarray) -> np.ndarray:
        """True for points strictly inside (by more than 1 mm)."""
        rel = np.atleast_2d(points_m) - self.base_center_m
        radial = np.hypot(rel[:, 0], rel[:, 1])
        return (radial < self.radius_m - 1e-3) & (rel[:, 2] > 1e-3) & (
            rel[:, 2] < self.height_m - 1e-3
        )

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        r = self.radius_m
        low = self.base_center_m - np.array([r, r, 0.0])
        return low, self.base_center_m + np.array([r, r, self.height_m])

    def sample_surface(self, spacing_m: float) -> SurfaceSamples:
        circumference_m = 2 * np.pi * self.radius_m
        n_around = max(3, int(np.ceil(circumference_m / spacing_m)))
        angles = (np.arange(n_around) + 0.5) * 2 * np.pi / n_around
        heights = _grid_1d(self.height_m, spacing_m) + self.height_m / 2
        aa, hh = np.meshgrid(angles, heights, indexing="ij")
        radial = np.stack([np.cos(aa), np.sin(aa), np.zeros_like(aa)], axis=-1).reshape(-1, 3)
        side_points = self.base_center_m + radial * self.radius_m + hh.reshape(-1, 1) * _UP
        side = SurfaceSamples(
            side_points, radial, np.full(len(radial), circumference_m * self.height_m / len(radial))
        )
        caps = [
            _disc_samples(self.base_center_m + z * _UP, sign * _UP, self.radius_m, None, spacing_m)
            for z, sign in ((0.0, -1.0), (self.height_m, 1.0))
        ]
        return _concat_samples([side, *caps])


@dataclass(frozen=True)
class Sphere:
    """Sphere (tree crowns, heads)."""

    center_m: np.ndarray
    radius_m: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "center_m", _vec3(self.center_m, "center_m"))
        object.__setattr__(self, "radius_m", _positive(self.radius_m, "radius_m"))

    def intersect(self, origins_m: np.ndarray, directions: np.ndarray) -> np.ndarray:
        origins_m, directions = _as_rays(origins_m, directions)
        rel = origins_m - self.center_m
        b = np.einsum("ij,ij->i", rel, directions)
        c = np.einsum("ij,ij->i", rel, rel) - self.radius_m**2
        disc = b * b - c
        root = np.sqrt(np.maximum(disc, 0.0))
        t_near, t_far = -b - root, -b + root
        t_far = np.where(disc < 0, -np.inf, t_far)
        return _first_positive(t_near, t_far)

    def normal_at(self, points_m: np.ndarray) -> np.ndarray:
        rel = np.atleast_2d(points_m) - self.center_m
        return rel / np.linalg.norm(rel, axis=1, keepdims=True)

    def contains(self, points_m: np.ndarray) -> np.ndarray:
        rel = np.atleast_2d(points_m) - self.center_m
        return np.linalg.norm(rel, axis=1) < self.radius_m - 1e-3

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        return self.center_m - self.radius_m, self.center_m + self.radius_m

    def sample_surface(self, spacing_m: float) -> SurfaceSamples:
        # Fibonacci lattice: near-uniform points, each standing for an equal area.
        area_m2 = 4 * np.pi * self.radius_m**2
        count = max(8, int(np.ceil(area_m2 / spacing_m**2)))
        k = np.arange(count) + 0.5
        z = 1 - 2 * k / count
        azimuth = np.pi * (1 + 5**0.5) * k
        rho = np.sqrt(1 - z * z)
        normals = np.stack([rho * np.cos(azimuth), rho * np.sin(azimuth), z], axis=1)
        return SurfaceSamples(
            self.center_m + normals * self.radius_m, normals, np.full(count, area_m2 / count)
        )


def _planar_hits(
    origins_m: np.ndarray, directions: np.ndarray, center: np.ndarray, normal: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Distance to the plane through ``center`` and the hit points (inf when parallel)."""
    denominator = directions @ normal
    with np.errstate(divide="ignore", invalid="ignore"):
        t = ((center - origins_m) @ normal) / denominator
    t = np.where((denominator != 0) & (t > _HIT_EPSILON_M), t, np.inf)
    finite = np.where(np.isfinite(t), t, 0.0)
    return t, origins_m + finite[:, None] * directions


@dataclass(frozen=True)
class Plate:
    """Two-sided flat rectangle (sign faces, facades, fence panels).

    ``width_m`` runs horizontally (``cross(up, normal)``), ``height_m`` in the plane
    perpendicular to it; a horizontal plate has its width along x. ``normal_at`` returns
    the given ``normal``; renderers use ``|cos|`` since both faces are real.
    """

    center_m: np.ndarray
    normal: np.ndarray
    width_m: float
    height_m: float
    _axes: tuple = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "center_m", _vec3(self.center_m, "center_m"))
        object.__setattr__(self, "normal", _unit(self.normal, "normal"))
        object.__setattr__(self, "width_m", _positive(self.width_m, "width_m"))
        object.__setattr__(self, "height_m", _positive(self.height_m, "height_m"))
        object.__setattr__(self, "_axes", _in_plane_axes(self.normal))

    def intersect(self, origins_m: np.ndarray, directions: np.ndarray) -> np.ndarray:
        origins_m, directions = _as_rays(origins_m, directions)
        t, points = _planar_hits(origins_m, directions, self.center_m, self.normal)
        rel = points - self.center_m
        u, v = self._axes
        inside = (np.abs(rel @ u) <= self.width_m / 2) & (np.abs(rel @ v) <= self.height_m / 2)
        return np.where(inside, t, np.inf)

    def normal_at(self, points_m: np.ndarray) -> np.ndarray:
        return np.broadcast_to(self.normal, np.atleast_2d(points_m).shape).copy()

    def contains(self, points_m: np.ndarray) -> np.ndarray:
        return np.zeros(len(np.atleast_2d(points_m)), dtype=bool)

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        u, v = self._axes
        corners = np.array([
            self.center_m + su * u * self.width_m / 2 + sv * v * self.height_m / 2
            for su in (-1, 1) for sv in (-1, 1)
        ])
        return corners.min(axis=0), corners.max(axis=0)

    def sample_surface(self, spacing_m: float) -> SurfaceSamples:
        u, v = self._axes
        return _rect_samples(
            self.center_m, u, v, self.width_m, self.height_m, self.normal, spacing_m
        )


@dataclass(frozen=True)
class Disc:
    """Two-sided flat disc, or a regular polygon when ``n_sides`` is given.

    For a polygon ``radius_m`` is the apothem (centre to the middle of a side), so a US
    stop sign (0.762 m across flats, MUTCD R1-1) is ``Disc(..., radius_m=0.381,
    n_sides=8)``; one flat side is at the bottom.
    """

    center_m: np.ndarray
    normal: np.ndarray
    radius_m: float
    n_sides: int | None = None
    _axes: tuple = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "center_m", _vec3(self.center_m, "center_m"))
        object.__setattr__(self, "normal", _unit(self.normal, "normal"))
        object.__setattr__(self, "radius_m", _positive(self.radius_m, "radius_m"))
        if self.n_sides is not None and int(self.n_sides) < 3:
            raise ValueError(f"n_sides must be >= 3, got {self.n_sides}")
        object.__setattr__(self, "_axes", _in_plane_axes(self.normal))

    def _inside(self, rel: np.ndarray) -> np.ndarray:
        u, v = self._axes
        a, b = rel @ u, rel @ v
        if self.n_sides is None:
            return a * a + b * b <= self.radius_m**2
        # Side normals at angles -pi/2 + 2 pi k / n: a flat side at the bottom.
        angles = -np.pi / 2 + 2 * np.pi * np.arange(int(self.n_sides)) / int(self.n_sides)
        support = np.outer(a, np.cos(angles)) + np.outer(b, np.sin(angles))
        return support.max(axis=1) <= self.radius_m

    def intersect(self, origins_m: np.ndarray, directions: np.ndarray) -> np.ndarray:
        origins_m, directions = _as_rays(origins_m, directions)
        t, points = _planar_hits(origins_m, directions, self.center_m, self.normal)
        return np.where(self._inside(points - self.center_m), t, np.inf)

    def normal_at(self, points_m: np.ndarray) -> np.ndarray:
        return np.broadcast_to(self.normal, np.atleast_2d(points_m).shape).copy()

    def contains(self, points_m: np.ndarray) -> np.ndarray:
        return np.zeros(len(np.atleast_2d(points_m)), dtype=bool)

    def _circumradius_m(self) -> float:
        if self.n_sides is None:
            return self.radius_m
        return self.radius_m / np.cos(np.pi / int(self.n_sides))

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        u, v = self._axes
        extent = self._circumradius_m() * np.sqrt(u**2 + v**2)
        return self.center_m - extent, self.center_m + extent

    def sample_surface(self, spacing_m: float) -> SurfaceSamples:
        return _disc_samples(self.center_m, self.normal, self.radius_m, self, spacing_m)


def _disc_samples(
    center: np.ndarray, normal: np.ndarray, radius_m: float, shape: Disc | None,
    spacing_m: float,
) -> SurfaceSamples:
    """Grid points inside a disc (or ``shape``'s polygon); areas sum to the exact area."""
    shape = shape if shape is not None else Disc(center, normal, radius_m)
    outer_m = shape._circumradius_m()
    u, v = shape._axes
    square = _rect_samples(center, u, v, 2 * outer_m, 2 * outer_m, normal, spacing_m)
    keep = shape._inside(square.points_m - center)
    if not keep.any():  # smaller than one cell: the centre stands for it all
        keep = np.zeros(len(keep), dtype=bool)
        keep[np.argmin(np.linalg.norm(square.points_m - center, axis=1))] = True
    if shape.n_sides is None:
        area_m2 = np.pi * radius_m**2
    else:
        n = int(shape.n_sides)
        area_m2 = n * radius_m**2 * np.tan(np.pi / n)
    count = int(keep.sum())
    return SurfaceSamples(
        square.points_m[keep], square.normals[keep], np.full(count, area_m2 / count)
    )


@dataclass(frozen=True)
class GroundPlane:
    """The infinite horizontal plane ``z = z_m`` (normal +z)."""

    z_m: float

    def intersect(self, origins_m: np.ndarray, directions: np.ndarray) -> np.ndarray:
        origins_m, directions = _as_rays(origins_m, directions)
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (self.z_m - origins_m[:, 2]) / directions[:, 2]
        return np.where((directions[:, 2] != 0) & (t > _HIT_EPSILON_M), t, np.inf)

    def normal_at(self, points_m: np.ndarray) -> np.ndarray:
        return np.broadcast_to(_UP, np.atleast_2d(points_m).shape).copy()

    def contains(self, points_m: np.ndarray) -> np.ndarray:
        return np.zeros(len(np.atleast_2d(points_m)), dtype=bool)

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        return (np.array([-np.inf, -np.inf, self.z_m]), np.array([np.inf, np.inf, self.z_m]))

    def sample_surface(self, spacing_m: float) -> SurfaceSamples:
        raise ValueError("an infinite ground plane cannot be sampled; use a Plate")


def _concat_samples(parts: list[SurfaceSamples]) -> SurfaceSamples:
    return SurfaceSamples(*(np.concatenate([getattr(p, name) for p in parts])
                            for name in SurfaceSamples._fields))

