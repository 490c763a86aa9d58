"""What a placed scene may not ask (objects standing on each other) and what its
capture cannot show (an object out of the camera's view, or beyond the radar's usable
range): ground footprints, the overlap check and the warnings."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ...errors import InputError
from ...radar.config import PRESETS
from ..scenarios import _USABLE_FRACTION_OF_MAX_RANGE, scene_camera
from ..scene import Scene
from .spec import _SEGMENT_KINDS, PlacedObject, SceneSpec

__all__ = ["footprint_m", "check_no_overlap", "scene_file_warnings"]


def footprint_m(placed: PlacedObject) -> np.ndarray:
    """The ground footprint of a placed object: (4, 2) corners of a rectangle, in order.

    The rectangle is the object's base as the builders make it: a car's body (its
    ``length_m`` x ``width_m``), a building's walls (``depth_m`` behind the front face at
    ``position_m``), a rail car's 3 m-wide body, a cart's 0.9 x 0.55 m basket, a fence's
    or wall's line (0.1 / 0.3 m thick), and for a person (0.3 x 0.5 m), a stop sign's or
    lamp post's pole and a tree's trunk, the part standing on the ground (a sign's plate
    and a tree's crown overhang it).
    """
    size = dict(placed.size)
    position = np.asarray(placed.position_m, float)
    if placed.kind in _SEGMENT_KINDS:
        end = np.asarray(placed.end_m, float)
        span = end - position
        yaw = float(np.arctan2(span[0], span[1]))
        along, across = float(np.hypot(*span)), {"fence": 0.1, "wall": 0.3}[placed.kind]
        centre = (position + end) / 2
    else:
        yaw = placed.yaw_rad
        along, across = {
            "car": (size.get("length_m", 4.5), size.get("width_m", 1.8)),
            "person": (0.3, 0.5), "stop sign": (0.06, 0.06), "cart": (0.9, 0.55),
            "lamp post": (0.2, 0.2), "tree": (0.3, 0.3),
            "building": (size.get("depth_m", 8.0), size.get("width_m", 20.0)),
            "train": (size.get("length_m", 25.0), 3.0),
        }[placed.kind]
        centre = position
        if placed.kind == "building":  # position_m is the front face's centre
            centre = position + along / 2 * np.array([np.sin(yaw), np.cos(yaw)])
    heading = np.array([np.sin(yaw), np.cos(yaw)])
    lateral = np.array([heading[1], -heading[0]])
    return np.array([centre + sa * along / 2 * heading + sb * across / 2 * lateral
                     for sa, sb in ((1, 1), (1, -1), (-1, -1), (-1, 1))])


def scene_file_warnings(spec: SceneSpec) -> tuple[str, ...]:
    """What a scene file asks that its capture cannot show, one line each.

    - With the camera on, an object wholly outside its horizontal field of view (the
      sim-camera rig, :func:`~metamoran.sim.scenarios.scene_camera`): the radar sees
      it, but no image, mask or monocular depth will.
    - An object of interest whose far side lies beyond the preset's usable range (88 %
      of its maximum, :func:`~metamoran.sim.scenarios.preset_for_range`): the IF
      filter attenuates its return, as on the real radar.

    Returns
    -------
    tuple of str
        ``objects[k] (kind): ...`` lines, in file order; empty when nothing is amiss.
    """
    camera, extrinsics = scene_camera(Scene(objects=()))
    usable_m = _USABLE_FRACTION_OF_MAX_RANGE * PRESETS[spec.preset].max_range_m
    warnings = []
    for k, placed in enumerate(spec.objects):
        where = f"objects[{k}] ({placed.kind})"
        if spec.camera and not _in_camera_view(footprint_m(placed), camera, extrinsics):
            warnings.append(f"{where}: outside the camera's field of view; the radar sees "
                            "it, the camera does not")
        if placed.of_interest and placed.far_side_m > usable_m:
            warnings.append(f"{where}: {placed.far_side_m:.1f} m away, beyond "
                            f"{spec.preset}'s usable {usable_m:.1f} m; the IF filter "
                            "attenuates its return")
    return tuple(warnings)


def _in_camera_view(corners_m: np.ndarray, camera, extrinsics) -> bool:
    """True if any footprint corner, or the footprint's centre, at the radar's height,
    projects between the image's left and right edges
    (:func:`metamoran.sim.camera.project_points`, the rig's model with its distortion)."""
    from ..camera import project_points

    points = np.vstack([corners_m, corners_m.mean(axis=0)])
    uv_px, _ = project_points(np.column_stack([points, np.zeros(len(points))]), camera,
                              extrinsics)
    column = uv_px[:, 0]  # NaN behind the camera: never in view
    return bool(np.any((column >= 0) & (column <= camera.width - 1)))


def check_no_overlap(path: Path, placed: tuple[PlacedObject, ...]) -> None:
    """Two placed objects may not stand on each other (their footprints overlap)."""
    footprints = [footprint_m(o) for o in placed]
    for j in range(len(placed)):
        for i in range(j):
            if _rectangles_overlap(footprints[i], footprints[j]):
                raise InputError(path, f"objects[{j}] ({placed[j].kind})",
                                 expected="a footprint clear of the other objects'",
                                 found=f"it overlaps objects[{i}] ({placed[i].kind})")


def _rectangles_overlap(a: np.ndarray, b: np.ndarray) -> bool:
    """True if two convex quadrilaterals share interior (touching edges do not count):
    no edge normal of either separates them (separating axis theorem)."""
    for polygon in (a, b):
        edges = np.roll(polygon, -1, axis=0) - polygon
        for axis in np.column_stack([-edges[:, 1], edges[:, 0]]):
            pa, pb = a @ axis, b @ axis
            if pa.max() <= pb.min() + 1e-9 or pb.max() <= pa.min() + 1e-9:
                return False
    return True

