"""Build the :class:`~metamoran.sim.scene.Scene` of a scene file with the scenarios'
own object builders and sites."""

from __future__ import annotations

import numpy as np

from ...radar.config import PRESETS
from .. import objects as obj_builders
from ..scenarios import (
    _build,
    _finish,
    _ground_point,
    _parking_lot,
    _rng_for,
    _roadside,
    _SceneBuilder,
)
from ..scene import Scene
from .checks import footprint_m
from .spec import _MOVABLE_KINDS, _SEGMENT_KINDS, _YAWED_KINDS, PlacedObject, SceneSpec

__all__ = ["scene_from_spec"]

_SITE_BUILDERS = {"parking-lot": _parking_lot, "roadside": _roadside}
"""The scenarios' sites a scene file may add (``site``; ``open`` adds none)."""


def scene_from_spec(spec: SceneSpec, *, seed: int, index: int = 0) -> Scene:
    """The :class:`Scene` of a scene file.

    Parameters
    ----------
    spec : SceneSpec
        From :func:`read_scene_file`.
    seed, index : int
        Seed every random choice: the scatterers' phases, a walker's gait phase and the
        site's clutter (same seed and index, same scene).

    Returns
    -------
    Scene
        Objects in file order (ids 1..N), then the site's clutter, then the ground.
        ``meta``: ``scenario`` (the spec's name), ``seed``, ``index``, ``preset``,
        ``site``, ``target_id`` (the first object of interest, 0 if none) and
        ``scene_file``.

    Notes
    -----
    Each object is built exactly as the scenarios build theirs (same builders, ground
    bounce, wavelength of the preset), so a scene file that places what a scenario
    draws gives the same physics; the random streams differ.
    """
    rng = _rng_for(f"scene-file:{spec.name}", seed, index)
    lam = PRESETS[spec.preset].wavelength_m
    targets_xy = np.array([o.position_m for o in spec.objects if o.of_interest], float)
    builder = _SceneBuilder(lam, rng, targets_xy.reshape(-1, 2) if len(targets_xy) else None,
                            footprints_m=tuple(footprint_m(o) for o in spec.objects))
    for placed in spec.objects:
        builder.add(_build_placed(placed, builder.take_id(), lam=lam, rng=rng))
    if spec.site in _SITE_BUILDERS:
        _SITE_BUILDERS[spec.site](builder, max_range_m=PRESETS[spec.preset].max_range_m)
    target_id = next((k + 1 for k, o in enumerate(spec.objects) if o.of_interest), 0)
    meta = {"scenario": spec.name, "seed": int(seed), "index": int(index),
            "scene_file": None if spec.path is None else str(spec.path)}
    return _finish(builder.objects, rng, preset=spec.preset, meta=meta, target_id=target_id,
                   site=spec.site)


def _build_placed(placed: PlacedObject, instance_id: int, *, lam: float,
                  rng: np.random.Generator):
    """The :class:`~metamoran.sim.scene.SceneObject` of one placed object."""
    base = _ground_point(*placed.position_m)
    size = dict(placed.size)
    if placed.kind in _MOVABLE_KINDS:
        velocity = np.array([*placed.velocity_mps, 0.0]) if placed.moving else None
        return _build(_TARGET_BUILDERS[placed.kind], instance_id, base, lam=lam, rng=rng,
                      yaw_rad=placed.yaw_rad, velocity_mps=velocity,
                      of_interest=placed.of_interest, **size)
    builder = _CLUTTER_BUILDERS[placed.kind]
    if placed.kind in _SEGMENT_KINDS:
        return _build(builder, instance_id, base, _ground_point(*placed.end_m), lam=lam,
                      rng=rng, **size)
    if placed.kind in _YAWED_KINDS:
        size["yaw_rad"] = placed.yaw_rad
    return _build(builder, instance_id, base, lam=lam, rng=rng, **size)


_TARGET_BUILDERS = {"car": obj_builders.make_car, "person": obj_builders.make_person,
                    "stop sign": obj_builders.make_stop_sign}
_CLUTTER_BUILDERS = {"cart": obj_builders.make_cart, "lamp post": obj_builders.make_lamp_post,
                     "tree": obj_builders.make_tree, "building": obj_builders.make_facade,
                     "fence": obj_builders.make_fence, "wall": obj_builders.make_wall,
                     "train": obj_builders.make_train}
