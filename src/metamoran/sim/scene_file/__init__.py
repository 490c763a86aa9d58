"""Scenes placed by hand: read a scene file and build its :class:`~metamoran.sim.scene.Scene`.

The named scenarios (:mod:`metamoran.sim.scenarios`) mirror the paper's experiments; a
scene file says instead exactly what stands where: cars, persons and stop signs (each
of interest or not), carts, lamp posts, trees, buildings, fences, walls and rail cars,
optionally among a site's seeded clutter. ``metamoran simulate --scene FILE`` writes its
capture bundles, which ``metamoran run`` and ``metamoran eval --captures`` read like any
other. The format is documented in ``docs/scene-file.md`` and checked against
``metamoran/schemas/scene.json``.

Everything physical is the scenarios' own: the same object builders with their ground
bounce, the radar 1 m above the ground, the sim-camera rig, the paper's range
configurations (:func:`~metamoran.sim.scenarios.preset_for_range`) and the two sites'
clutter (kept out of every object of interest's line of sight, as a scenario keeps it
out of its target's).

Map of the package:

- :mod:`~.spec` - :class:`SceneSpec` and :class:`PlacedObject`, the kinds of object.
- :mod:`~.read` - :func:`read_scene_file`: ``schemas/scene.json``, then the rules that
  join keys, each a one-line :class:`~metamoran.errors.InputError`.
- :mod:`~.checks` - :func:`footprint_m`, the overlap check, :func:`scene_file_warnings`.
- :mod:`~.build` - :func:`scene_from_spec`.
"""

from .build import scene_from_spec
from .checks import footprint_m, scene_file_warnings
from .read import read_scene_file
from .spec import SCENE_FORMAT_VERSION, SCENE_KINDS, PlacedObject, SceneSpec

__all__ = ["SCENE_FORMAT_VERSION", "SCENE_KINDS", "PlacedObject", "SceneSpec",
           "read_scene_file", "scene_from_spec", "scene_file_warnings", "footprint_m"]
