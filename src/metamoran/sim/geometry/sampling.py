"""Surface points of a set of primitives: :func:`surface_points` (one
regular grid over all of them, with normals and areas) and
:func:`surface_points_by_primitive`.
"""

from __future__ import annotations

import numpy as np

from .primitives import SurfaceSamples, _concat_samples, _positive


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
    The radar simulator places scattering centres on these points (paper Sec. 5.1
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

