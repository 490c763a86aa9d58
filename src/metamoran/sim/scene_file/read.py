"""Read a scene file: the JSON Schema, then the rules that join keys."""

from __future__ import annotations

from os import PathLike
from pathlib import Path

import numpy as np

from ...errors import InputError
from ...io.capture import read_json_document
from ..scenarios import preset_for_range
from .checks import check_no_overlap
from .spec import _MOVABLE_KINDS, _SEGMENT_KINDS, _SIZE_KEYS, _YAWED_KINDS, PlacedObject, SceneSpec

__all__ = ["read_scene_file"]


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
    check_no_overlap(path, placed)
    preset = doc.get("preset") or _preset_covering(placed)
    return SceneSpec(name=doc.get("name") or _folder_safe(path.stem), objects=placed,
                     preset=preset, site=doc.get("site", "open"),
                     camera=bool(doc.get("camera", True)), path=path)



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
    far_m = max(o.far_side_m + (1.0 if o.moving else 0.0) for o in chosen)
    return preset_for_range(far_m)


def _folder_safe(stem: str) -> str:
    """A file stem as a bundle-name prefix: characters other than letters, digits, '.',
    '_' and '-' become '-'."""
    safe = "".join(c if c.isalnum() or c in "._-" else "-" for c in stem).strip("-.")
    return safe or "scene"

