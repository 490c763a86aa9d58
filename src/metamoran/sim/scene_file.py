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
"""

from __future__ import annotations

from dataclasses import dataclass
from os import PathLike
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..io.capture import read_json_document
from ..radar.config import PRESETS
from . import objects as obj_builders
from .scenarios import (
    _USABLE_FRACTION_OF_MAX_RANGE,
    _build,
    _finish,
    _ground_point,
    _parking_lot,
    _rng_for,
    _roadside,
    _SceneBuilder,
    _target_extent_m,
    preset_for_range,
    scene_camera,
)
from .scene import Scene

__all__ = ["SCENE_FORMAT_VERSION", "SCENE_KINDS", "PlacedObject", "SceneSpec",
           "read_scene_file", "scene_from_spec", "scene_file_warnings", "footprint_m"]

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
_SITE_BUILDERS = {"parking-lot": _parking_lot, "roadside": _roadside}


@dataclass(frozen=True)
class PlacedObject:
    """One object of a scene file, in the radar frame (x right, y forward, metres).

    Parameters
    ----------
    kind : str
        One of :data:`SCENE_KINDS`.
    position_m : tuple of float
        (x, y) on the ground of the footprint centre (car, building, train), the base
        (person, sign, cart, post, tree) or the start (fence, wall).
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
        return bool(np.hypot(*self.velocity_mps) > 0)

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


def read_scene_file(path: str | PathLike) -> SceneSpec:
    """Read and check a scene file (``docs/scene-file.md``).

    Parameters
    ----------
    path : path-like
        A JSON file valid against ``metamoran/schemas/scene.json``.

    Returns
    -------
    SceneSpec

    Raises
    ------
    InputError
        One line naming the file and the key (``objects[2].end_m``), expected vs found:
        a schema violation, an object placed both ways or neither (``position_m`` or
        ``range_m`` with ``azimuth_deg``), not in front of the radar, an ``end_m`` on a
        kind other than fence or wall (or missing on one), a velocity or size key the
        kind does not take, or two objects whose footprints overlap (:func:`footprint_m`).
    """
    path = Path(path)
    doc = read_json_document(path, "scene")
    placed = tuple(_placed_object(path, f"objects[{k}]", item)
                   for k, item in enumerate(doc["objects"]))
    _check_no_overlap(path, placed)
    preset = doc.get("preset") or _preset_covering(placed)
    return SceneSpec(name=doc.get("name") or _folder_safe(path.stem), objects=placed,
                     preset=preset, site=doc.get("site", "open"),
                     camera=bool(doc.get("camera", True)), path=path)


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


# --- reading ------------------------------------------------------------------------------


def _placed_object(path: Path, where: str, item: dict) -> PlacedObject:
    """One checked ``objects[k]`` entry (the schema has checked every key's type)."""
    kind = item["kind"]
    position = _position(path, where, item)
    if position[1] <= 0.0:
        raise InputError(path, f"{where}.position_m", expected="an object in front of the "
                         "radar (y > 0 m)", found=f"y = {position[1]:g} m")
    end = item.get("end_m")
    if (end is None) == (kind in _SEGMENT_KINDS):
        raise InputError(path, f"{where}.end_m",
                         expected=f"present for a {kind}" if end is None else
                         "only on a fence or wall", found="missing" if end is None else kind)
    if end is not None and float(end[1]) <= 0.0:
        raise InputError(path, f"{where}.end_m", expected="a point in front of the radar "
                         "(y > 0 m)", found=f"y = {float(end[1]):g} m")
    velocity = tuple(float(v) for v in item.get("velocity_mps", (0.0, 0.0)))
    if kind not in _MOVABLE_KINDS and "velocity_mps" in item:
        raise InputError(path, f"{where}.velocity_mps",
                         expected="only on a car, person or stop sign", found=kind)
    if "yaw_deg" in item and kind not in _YAWED_KINDS:
        raise InputError(path, f"{where}.yaw_deg", expected="no yaw on a " + kind,
                         found=item["yaw_deg"])
    if "of_interest" in item and kind not in _MOVABLE_KINDS:
        raise InputError(path, f"{where}.of_interest",
                         expected="only on a car, person or stop sign", found=kind)
    size = []
    for key in ("length_m", "width_m", "height_m", "depth_m"):
        if key in item:
            if key not in _SIZE_KEYS.get(kind, ()):
                allowed = ", ".join(_SIZE_KEYS.get(kind, ())) or "none"
                raise InputError(path, f"{where}.{key}",
                                 expected=f"a size key of a {kind} ({allowed})", found=key)
            size.append((key, float(item[key])))
    return PlacedObject(
        kind=kind, position_m=position,
        end_m=None if end is None else (float(end[0]), float(end[1])),
        yaw_rad=_yaw_rad(item, velocity), velocity_mps=velocity,
        of_interest=bool(item.get("of_interest", kind in _MOVABLE_KINDS)),
        size=tuple(size))


def _position(path: Path, where: str, item: dict) -> tuple[float, float]:
    """(x, y) from ``position_m``, or from ``range_m`` and ``azimuth_deg`` (clockwise from
    y, towards +x)."""
    cartesian = "position_m" in item
    polar = [key for key in ("range_m", "azimuth_deg") if key in item]
    if cartesian == bool(polar) or (polar and len(polar) != 2):
        found = ("both" if cartesian and polar else
                 f"only {polar[0]}" if len(polar) == 1 else "neither")
        raise InputError(path, f"{where} position",
                         expected="position_m, or range_m with azimuth_deg", found=found)
    if cartesian:
        x, y = item["position_m"]
        return float(x), float(y)
    azimuth = np.radians(float(item["azimuth_deg"]))
    distance = float(item["range_m"])
    return float(distance * np.sin(azimuth)), float(distance * np.cos(azimuth))


def _yaw_rad(item: dict, velocity_mps: tuple[float, float]) -> float:
    """The file's ``yaw_deg``; else a moving object heads where it moves; else 0."""
    if "yaw_deg" in item:
        return float(np.radians(float(item["yaw_deg"])))
    if np.hypot(*velocity_mps) > 0:
        return float(np.arctan2(velocity_mps[0], velocity_mps[1]))
    return 0.0


def _preset_covering(placed: tuple[PlacedObject, ...]) -> str:
    """The paper's configuration whose usable range covers the farthest object of interest
    (every object when none is), as the scenarios choose it: the far side of its
    footprint, 1 m more for a moving one (it moves during the frames)."""
    chosen = [o for o in placed if o.of_interest] or list(placed)
    far_m = max(o.distance_m + (_target_extent_m(o.kind) if o.kind in _MOVABLE_KINDS else 0.0)
                + (1.0 if o.moving else 0.0) for o in chosen)
    return preset_for_range(far_m)


def _folder_safe(stem: str) -> str:
    """A file stem as a bundle-name prefix: characters other than letters, digits, '.',
    '_' and '-' become '-'."""
    safe = "".join(c if c.isalnum() or c in "._-" else "-" for c in stem).strip("-.")
    return safe or "scene"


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
        far_m = placed.distance_m + (_target_extent_m(placed.kind)
                                     if placed.kind in _MOVABLE_KINDS else 0.0)
        if placed.of_interest and far_m > usable_m:
            warnings.append(f"{where}: {far_m:.1f} m away, beyond {spec.preset}'s usable "
                            f"{usable_m:.1f} m; the IF filter attenuates its return")
    return tuple(warnings)


def _in_camera_view(corners_m: np.ndarray, camera, extrinsics) -> bool:
    """True if any footprint corner, or the footprint's centre, projects between the
    image's left and right edges (a level pinhole: the column depends on x and y only)."""
    points = np.vstack([corners_m, corners_m.mean(axis=0)])
    radar = np.column_stack([points, np.zeros(len(points))])
    cam = extrinsics.radar_to_camera(radar)
    ahead = cam[:, 2] > 0
    fx, cx = camera.K[0, 0], camera.K[0, 2]
    column = fx * cam[ahead, 0] / cam[ahead, 2] + cx
    return bool(np.any((column >= 0) & (column <= camera.width - 1)))


def _check_no_overlap(path: Path, placed: tuple[PlacedObject, ...]) -> None:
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


# --- building -----------------------------------------------------------------------------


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
