"""Scene description shared by the radar, camera and lidar models of the simulator.

A :class:`Scene` is a list of :class:`SceneObject`, each with 3-D surfaces
(``primitives``: anything with the :class:`Primitive` interface, see
:mod:`metamoran.sim.geometry`) for the camera and lidar, and radar scattering centres
(``scatterers``, see :mod:`metamoran.sim.scatterers`) for the radar. All coordinates
are in the radar frame (x right, y forward, z up, metres).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

__all__ = ["Primitive", "SceneObject", "Scene"]


class Primitive(Protocol):
    """A closed or planar surface that rays can hit."""

    def intersect(self, origins_m: np.ndarray, directions: np.ndarray) -> np.ndarray:
        """Distance along each ray (N,) to the first hit, ``inf`` where none.

        ``origins_m`` is (N, 3) or (3,); ``directions`` (N, 3) unit vectors.
        """
        ...

    def normal_at(self, points_m: np.ndarray) -> np.ndarray:
        """Outward unit normals (N, 3) at surface points (N, 3)."""
        ...


@dataclass(frozen=True)
class SceneObject:
    """One thing in the scene.

    Parameters
    ----------
    instance_id : int
        Id used in instance masks, ``segmentation.json`` and ``truth.json``.
    label : str
        Class in the project's vocabulary (``car``, ``person``, ``stop sign``,
        ``building``, ``fence``, ``pole``, ``wall``, ``tree``, ``cart``, ...).
    primitives : tuple
        Surfaces for camera rendering, lidar and radar occlusion.
    scatterers : object
        The radar scattering centres (a ``metamoran.sim.scatterers.ScattererSet``).
    of_interest : bool
        True for the objects the pipeline must range (they get ``truth.json`` entries).
    velocity_mps : ndarray, shape (3,)
        Constant velocity in the radar frame during the frame.
    color_rgb : tuple of float
        Base albedo in [0, 1] for the camera render.
    """

    instance_id: int
    label: str
    primitives: tuple = ()
    scatterers: object = None
    of_interest: bool = False
    velocity_mps: np.ndarray = field(default_factory=lambda: np.zeros(3))
    color_rgb: tuple[float, float, float] = (0.5, 0.5, 0.5)


@dataclass(frozen=True)
class Scene:
    """Objects plus the ground plane, in the radar frame.

    ``ground_z_m`` is the height of the ground plane (negative: the radar is mounted
    above the ground).
    """

    objects: tuple[SceneObject, ...]
    ground_z_m: float = -1.0
    name: str = ""
    meta: dict = field(default_factory=dict)
