"""The ground bounce (:func:`with_ground_bounce`): any builder's object plus its three
ground-bounce (multipath) paths over the asphalt, by image theory (Blake 1980, ch. 6).
"""

from __future__ import annotations

import copy
import dataclasses
from collections.abc import Callable

import numpy as np

from ..scatterers import concat_scatterers, ground_bounce_scatterers
from ..scene import SceneObject


def with_ground_bounce(
    builder: Callable[..., SceneObject],
    instance_id: int,
    *points_m: object,
    ground_z_m: float,
    wavelength_m: float,
    rng: np.random.Generator,
    view_options: dict | None = None,
    **options,
) -> SceneObject:
    """An object from ``builder`` with its ground-bounce (multipath) scatterers added.

    Parameters
    ----------
    builder : callable
        One of the ``make_*`` builders of :mod:`metamoran.sim.objects`
        (``builder(instance_id, *points_m, wavelength_m=..., rng=..., **options)``).
    instance_id : int
        Scene id.
    *points_m : array_like, shape (3,)
        The builder's positional points (a ground point; a wall's or fence's two ends).
    ground_z_m : float
        Height of the ground plane in the radar frame (< 0: the radar above it).
    wavelength_m : float
        Radar wavelength.
    rng : numpy.random.Generator
        As for ``builder``; consumed exactly as one call of ``builder`` would.
    view_options : dict, optional
        Options that replace ``options`` in the two bounce views only, e.g. a coarser
        ``diffuse_spacing_m`` for extended clutter (the mean diffuse power does not depend
        on the grid; only the number of speckle samples per cell does, and the views'
        diffuse phases are then independent draws).
    **options
        Passed on to ``builder`` (yaw, velocity, ...).

    Returns
    -------
    SceneObject
        The direct object (surfaces, label, velocity) whose scatterers also hold the
        double ground bounce (image points) and the two mixed paths
        (:func:`metamoran.sim.scatterers.ground_bounce_scatterers`): two extra entries
        (image point, merged mixed point) per scattering centre of each view.

    Notes
    -----
    Every scatterer model evaluates its aspect-dependent RCS for a radar at the origin,
    so "the object seen from a radar at height z" is the object built ``-z`` higher,
    seen from the origin. The double bounce is exactly the object seen from the radar's
    image at ``2 ground_z_m`` (image theory); the bistatic mixed paths use the
    monostatic view from the bisector, a radar at ground level ``ground_z_m``. Each view
    is built again (its own specular points: a door's specular point for the mixed
    paths lies near its bottom edge, the door-ground dihedral), with a copy of ``rng``
    so the diffuse and compact scatterers keep their phases in every view. The
    reflection is the Fresnel coefficient of asphalt times the Ament roughness factor
    (:func:`metamoran.sim.scatterers.ground_reflection_coefficient`).

    References
    ----------
    L. V. Blake, *Radar Range-Performance Analysis* (1980), ch. 6 (flat-earth
    multipath); R. E. Kell, "On the derivation of bistatic RCS from monostatic
    measurements", Proc. IEEE 53(8), 1965. Paper Sec. 8 (radar on a tripod over the
    test sites' asphalt).
    """
    if ground_z_m >= 0:
        raise ValueError(f"ground_z_m must be below the radar (< 0), got {ground_z_m}")
    points = [np.asarray(p, float) for p in points_m]
    view_rngs = [copy.deepcopy(rng) for _ in range(2)]
    direct = builder(instance_id, *points, wavelength_m=wavelength_m, rng=rng, **options)
    views = []
    for radar_z_m, view_rng in zip((ground_z_m, 2.0 * ground_z_m), view_rngs, strict=True):
        shift_m = np.array([0.0, 0.0, -radar_z_m])
        seen = builder(instance_id, *(p + shift_m for p in points), wavelength_m=wavelength_m,
                       rng=view_rng, **{**options, **(view_options or {})}).scatterers
        views.append(dataclasses.replace(seen, positions_m=seen.positions_m - shift_m))
    bounces = ground_bounce_scatterers(views[0], views[1], ground_z_m=ground_z_m,
                                       wavelength_m=wavelength_m)
    return dataclasses.replace(
        direct, scatterers=concat_scatterers([direct.scatterers, bounces])
    )
