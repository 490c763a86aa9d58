"""Ray-castable surface primitives and the composite objects of the simulator.

Every primitive implements :class:`metamoran.sim.scene.Primitive` (``intersect``,
``normal_at``) plus ``bounds()`` (axis-aligned bounding box, for culling),
``contains()`` (closed solids only) and ``sample_surface()`` (a regular grid of surface
points with normals and the area each stands for). All coordinates are in the radar
frame: x right, y forward, z up, metres (CAPTURE_FORMAT.md, "Coordinate frames").

Yaw follows the azimuth convention of the radar frame (``azimuth = atan2(x, y)``): a
heading ``yaw_rad`` points along ``(sin yaw, cos yaw, 0)``; ``yaw_rad = 0`` points
straight away from the radar (+y), positive yaw turns towards +x.

The composite builders (:func:`car_surfaces`, :func:`person_surfaces`, ...) return
tuples of primitives with the dimensions of the paper's objects (Sec. 7: car, person,
0.762 m stop sign, carts as occluders; buildings, fences and lamp posts as clutter).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

__all__ = [
    "Box",
    "Cylinder",
    "Sphere",
    "Plate",
    "Disc",
    "GroundPlane",
    "SurfaceSamples",
    "cast_rays",
    "surface_points",
    "surface_points_by_primitive",
    "heading_vector",
    "car_surfaces",
    "person_surfaces",
    "stop_sign_surfaces",
    "facade_surfaces",
    "fence_surfaces",
    "lamp_post_surfaces",
    "tree_surfaces",
    "cart_surfaces",
]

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


def _primitive_bounds(primitives: tuple) -> tuple[np.ndarray, np.ndarray]:
    lows, highs = zip(*(primitive.bounds() for primitive in primitives), strict=True)
    return np.min(lows, axis=0), np.max(highs, axis=0)


def surface_points(primitives: tuple | list, spacing_m: float) -> SurfaceSamples:
    """Sample the outer surface of an object on a regular grid.

    Parameters
    ----------
    primitives : sequence of primitives
        The surfaces of one object (e.g. :func:`car_surfaces`).
    spacing_m : float
        Largest distance between neighbouring samples on a face.

    Returns
    -------
    SurfaceSamples
        ``points_m`` (M, 3), outward unit ``normals`` (M, 3) and ``area_m2`` (M,), the
        area each point stands for. Points that lie inside another closed primitive of
        the same object (e.g. the floor of a car's cabin inside its body) are dropped,
        so only the visible outer skin remains.

    Notes
    -----
    The radar simulator places scattering centres on these points (paper Sec. 4.1
    models an object as a set of reflectors on its visible surface). The points of
    :func:`surface_points_by_primitive`, concatenated in primitive order.
    """
    parts = surface_points_by_primitive(primitives, spacing_m)
    if not parts:
        empty = np.zeros((0, 3))
        return SurfaceSamples(empty, empty.copy(), np.zeros(0))
    return _concat_samples(parts)


def surface_points_by_primitive(primitives: tuple | list, spacing_m: float
                                ) -> list[SurfaceSamples]:
    """The samples of :func:`surface_points`, one :class:`SurfaceSamples` per primitive
    (in order; points buried in another primitive dropped), e.g. to move each limb's
    points with that limb."""
    spacing_m = _positive(spacing_m, "spacing_m")
    parts = []
    for index, primitive in enumerate(primitives):
        samples = primitive.sample_surface(spacing_m)
        buried = np.zeros(len(samples.points_m), dtype=bool)
        for other_index, other in enumerate(primitives):
            if other_index != index:
                buried |= other.contains(samples.points_m)
        parts.append(SurfaceSamples(*(array[~buried] for array in samples)))
    return parts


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


# --- Composite objects -------------------------------------------------------------------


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
    7) whose bottom edge is ``mounting_height_m`` (2.1 m, MUTCD 2A.18 urban minimum)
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
    """A shopping cart (the paper's partial occluder, Sec. 6): basket box on four legs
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
