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
tuples of primitives with the dimensions of the paper's objects (Sec. 8: car, person,
0.762 m stop sign, carts as occluders; buildings, fences and lamp posts as clutter).

Modules
-------
One file per step; this package re-exports the public names, the private helpers stay in
their modules.

==============  =======================================================================
``primitives``  :class:`Box`, :class:`Cylinder`, :class:`Sphere`, :class:`Plate`,
                :class:`Disc`, :class:`GroundPlane`, :class:`SurfaceSamples`,
                :func:`heading_vector`
``sampling``    :func:`surface_points`, :func:`surface_points_by_primitive`
``rays``        :func:`cast_rays`
``composites``  :func:`car_surfaces`, :func:`person_surfaces`, ... (the scene's objects)
==============  =======================================================================
"""

from .composites import (
    car_surfaces,
    cart_surfaces,
    facade_surfaces,
    fence_surfaces,
    lamp_post_surfaces,
    person_surfaces,
    stop_sign_surfaces,
    tree_surfaces,
)
from .primitives import (
    Box,
    Cylinder,
    Disc,
    GroundPlane,
    Plate,
    Sphere,
    SurfaceSamples,
    heading_vector,
)
from .rays import cast_rays
from .sampling import surface_points, surface_points_by_primitive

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

