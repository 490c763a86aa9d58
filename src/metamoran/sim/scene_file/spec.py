"""The checked form of a scene file: :class:`SceneSpec` of :class:`PlacedObject`, and
the kinds a file may place."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..scenarios import _target_extent_m

__all__ = ["SCENE_FORMAT_VERSION", "SCENE_KINDS", "PlacedObject", "SceneSpec"]

SCENE_FORMAT_VERSION = 1
"""``scene_format_version`` this reader accepts (``schemas/scene.json``)."""

SCENE_KINDS = ("car", "person", "stop sign", "cart", "lamp post", "tree", "building",
               "fence", "wall", "train")
"""Kinds of object a scene file may place. ``car``, ``person`` and ``stop sign`` are of
interest unless ``"of_interest": false`` (a parked car, a bystander); the rest are
clutter. A lamp post is segmented as ``pole``, a building as ``building``."""

_MOVABLE_KINDS = ("car", "person", "stop sign")
_SEGMENT_KINDS = ("fence", "wall")
_SIZE_KEYS = {
    "car": ("length_m", "width_m", "height_m"),
    "person": ("height_m",),
    "lamp post": ("height_m",),
    "building": ("width_m", "height_m", "depth_m"),
    "fence": ("height_m",),
    "wall": ("height_m",),
    "train": ("length_m",),
}
"""Size keys each kind takes (its builder's defaults when absent)."""

_YAWED_KINDS = ("car", "person", "stop sign", "cart", "lamp post", "building", "train")
"""Kinds that take a ``yaw_deg``."""


@dataclass(frozen=True)
class PlacedObject:
    """One object of a scene file, in the radar frame (x right, y forward, metres).

    Parameters
    ----------
    kind : str
        One of :data:`SCENE_KINDS`.
    position_m : tuple of float
        (x, y) on the ground of the footprint centre (car, train), the front face's
        centre (building), the base (person, sign, cart, post, tree) or the start
        (fence, wall).
    end_m : tuple of float or None
        (x, y) of a fence's or wall's far end; None for the other kinds.
    yaw_rad : float
        Heading, clockwise from the radar's forward axis seen from above (towards +x):
        0 is a car driving away, a person facing away, a stop sign facing the radar.
    velocity_mps : tuple of float
        Constant ground velocity (vx, vy); zero for clutter.
    of_interest : bool
        True for the objects ``truth.json`` lists.
    size : tuple of (str, float)
        The kind's size keys given in the file and their values in metres
        (``_SIZE_KEYS``; the builder's defaults for the others).
    """

    kind: str
    position_m: tuple[float, float]
    end_m: tuple[float, float] | None = None
    yaw_rad: float = 0.0
    velocity_mps: tuple[float, float] = (0.0, 0.0)
    of_interest: bool = False
    size: tuple[tuple[str, float], ...] = ()

    @property
    def moving(self) -> bool:
        """True for a non-zero velocity."""
        return bool(np.hypot(*self.velocity_mps) > 0)

    @property
    def far_side_m(self) -> float:
        """How far from the radar the object reaches, metres: :attr:`distance_m`, plus,
        for a car, person or stop sign, how far its far side lies beyond its centre
        (:func:`~metamoran.sim.scenarios._target_extent_m`, as the scenarios reckon it)."""
        extent_m = _target_extent_m(self.kind) if self.kind in _MOVABLE_KINDS else 0.0
        return self.distance_m + extent_m

    @property
    def distance_m(self) -> float:
        """Ground distance from the radar to the farthest given point, metres."""
        points = [self.position_m] + ([self.end_m] if self.end_m is not None else [])
        return float(max(np.hypot(*p) for p in points))


@dataclass(frozen=True)
class SceneSpec:
    """A scene file, read and checked (:func:`read_scene_file`).

    Parameters
    ----------
    name : str
        The bundles' folder prefix (the file's ``name``, else its stem).
    objects : tuple of PlacedObject
        In file order; object ``k`` gets instance id ``k + 1``.
    preset : str
        Radar configuration (:data:`metamoran.radar.config.PRESETS`): the file's, else
        the paper's configuration covering the farthest object of interest
        (:func:`~metamoran.sim.scenarios.preset_for_range`).
    site : str
        ``open`` (ground only), ``parking-lot`` or ``roadside`` (the scenarios' seeded
        clutter added around the objects).
    camera : bool
        Render the camera products (False: a radar-only capture, no image).
    path : Path or None
        The file it was read from.
    """

    name: str
    objects: tuple[PlacedObject, ...]
    preset: str
    site: str = "open"
    camera: bool = True
    path: Path | None = None

