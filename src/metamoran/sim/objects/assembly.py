"""What every builder of :mod:`metamoran.sim.objects` shares: the object's axes and
velocity, the PO patch size valid at its range, diffuse scatterers on its surfaces,
facets tiling a rectangle and the one assembly step (``_assemble``: surfaces plus the
concatenated scatterer parts, moving with the object).
"""

from __future__ import annotations

import itertools

import numpy as np

from .. import geometry
from ..scatterers import ScattererSet, concat_scatterers, diffuse_scatterers
from ..scene import SceneObject

_UP = np.array([0.0, 0.0, 1.0])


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
