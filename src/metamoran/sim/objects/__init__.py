"""Builders of scene objects: surfaces (sim-camera's geometry) plus radar scatterers.

Each builder returns one :class:`metamoran.sim.scene.SceneObject` whose ``primitives``
come from :mod:`metamoran.sim.geometry` (camera, lidar and radar occlusion) and whose
``scatterers`` are the radar scattering centres
(:mod:`metamoran.sim.scatterers`), evaluated for a radar at the origin. Positions are
ground points (``z = ground_z_m``), yaw follows the azimuth convention (0 = heading
away from the radar along +y), velocities are in the radar frame.

Objects of interest: :func:`make_car` (~4.5 x 1.8 x 1.5 m), :func:`make_person`,
:func:`make_stop_sign` (0.762 m octagon on a pole). Clutter: :func:`make_facade`,
:func:`make_lamp_post`, :func:`make_fence`, :func:`make_tree`, :func:`make_wall`
(long wall), :func:`make_train` (long metal body), :func:`make_cart` (partial occluder),
:func:`make_ground`; parked cars and bystanders are :func:`make_car` /
:func:`make_person` with ``of_interest=False``. :func:`with_ground_bounce` adds an
object's three ground-bounce (multipath) paths over the asphalt to any builder's output.
Every builder ends in one assembly step (``_assemble``: surfaces + concatenated scatterer
parts moving with the object).

Modules
-------
- ``materials``: reflectivities and diffuse sigma0 of the objects' surfaces.
- ``assembly``: axes, PO patch size, diffuse scatterers, facets, ``_assemble``.
- ``car``, ``person``, ``sign``: the objects of interest.
- ``multipath``: :func:`with_ground_bounce`.
- ``clutter``: facades, lamp posts, fences, walls, trains, trees, carts, ground.

RCS figures the models produce (REFERENCE.md §1, checked in ``tests/test_sim_radar*``):
car 10-20 dBsm broadside, 5-10 dBsm end-on, person about -4 dBsm, lamp posts 10-20
dBsm, facades 20-40 dBsm per resolution cell (corner-rich window recesses), stop sign
strong only near normal incidence of its face.

References
----------
Buhren & Yang, "Simulation of automotive radar target lists using a novel approach of
object representation", IEEE IV 2006 (cars as a few aspect-dependent scattering
centres: wheel housings, corners, panels); Schuler et al., "Extraction of virtual
scattering centers of vehicles by ray-tracing simulations", IEEE TAP 2008;
Chen, *The Micro-Doppler Effect in Radar* (2011), ch. 4 (walking-human kinematics);
Nathanson, *Radar Design Principles*, constant-gamma clutter sigma0 = gamma sin(psi).
Paper Sec. 8 (objects, clutter sources of the test sites).
"""

from __future__ import annotations

from .car import make_car
from .clutter import (
    make_cart,
    make_facade,
    make_fence,
    make_ground,
    make_lamp_post,
    make_train,
    make_tree,
    make_wall,
)
from .materials import (
    CONCRETE_REFLECTIVITY,
    GLASS_REFLECTIVITY,
    METAL_REFLECTIVITY,
    SKIN_REFLECTIVITY,
    WOOD_REFLECTIVITY,
)
from .multipath import with_ground_bounce
from .person import gait_rate_rad_per_s, make_person
from .sign import make_stop_sign

__all__ = [
    "make_car",
    "make_person",
    "gait_rate_rad_per_s",
    "make_stop_sign",
    "make_facade",
    "make_lamp_post",
    "make_fence",
    "make_tree",
    "make_wall",
    "make_train",
    "make_cart",
    "make_ground",
    "with_ground_bounce",
    "METAL_REFLECTIVITY",
    "GLASS_REFLECTIVITY",
    "SKIN_REFLECTIVITY",
    "CONCRETE_REFLECTIVITY",
    "WOOD_REFLECTIVITY",
]
