"""Result records of a pipeline run and the ``result.json`` writer (CAPTURE_FORMAT.md).

``result.json`` is exactly the contract's "Result file": ``format``, ``version``,
``mode``, ``objects`` (``id``, ``label``, ``status``, ``depth_m``, ``azimuth_deg``,
``confidence``, ``depth_image.points_m``, ``baselines``), ``moving``, ``timing_s``.
Per object an optional ``notes`` list (a compatible extension) says why a status or a
peak was chosen.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from importlib import resources
from os import PathLike
from pathlib import Path

import numpy as np

__all__ = ["ObjectResult", "PipelineResult", "STATUSES", "result_to_json", "write_result"]

STATUSES = ("ok", "not_found", "out_of_fov", "occluded")
FORMAT = "metamoran.result"
VERSION = 1


@dataclass
class ObjectResult:
    """Outcome for one object of interest (``depth_m`` is None unless status is ok)."""

    id: int
    label: str
    status: str
    depth_m: float | None = None
    azimuth_deg: tuple[float, float] | None = None
    confidence: float = 0.0
    points_m: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    naive_fusion_depth_m: float | None = None
    monocular_depth_m: float | None = None
    notes: list[str] = field(default_factory=list)
    diagnostics: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.status not in STATUSES:
            raise ValueError(f"status must be one of {STATUSES}, got {self.status!r}")


@dataclass
class PipelineResult:
    """Everything a run produced: objects, moving detections, timing, diagnostics."""

    mode: str
    objects: list[ObjectResult]
    moving: list[dict] = field(default_factory=list)
    timing_s: dict[str, float] = field(default_factory=dict)
    diagnostics: dict = field(default_factory=dict)


def _num(value: float | None, digits: int = 4) -> float | None:
    if value is None or not np.isfinite(value):
        return None
    return round(float(value), digits)


def result_to_json(result: PipelineResult, *, max_points: int = 2000) -> dict:
    """The ``result.json`` document of a run (depth images thinned to ``max_points``)."""
    objects = []
    for obj in result.objects:
        points = np.reshape(obj.points_m, (-1, 3))
        if len(points) > max_points:
            points = points[np.round(np.linspace(0, len(points) - 1, max_points)).astype(int)]
        ok = obj.status == "ok"
        entry = {
            "id": int(obj.id),
            "label": obj.label,
            "status": obj.status,
            "depth_m": _num(obj.depth_m) if ok else None,
            "azimuth_deg": None if obj.azimuth_deg is None
            else [_num(a, 3) for a in obj.azimuth_deg],
            "confidence": _num(obj.confidence, 3) or 0.0,
            "depth_image": {"points_m": np.round(points, 4).tolist() if ok else []},
            "baselines": {
                "naive_fusion_depth_m": _num(obj.naive_fusion_depth_m),
                "monocular_depth_m": _num(obj.monocular_depth_m),
            },
        }
        if obj.notes:
            entry["notes"] = list(obj.notes)
        objects.append(entry)
    return {
        "format": FORMAT,
        "version": VERSION,
        "mode": result.mode,
        "objects": objects,
        "moving": [dict(m) for m in result.moving],
        "timing_s": {k: round(float(v), 4) for k, v in result.timing_s.items()},
    }


def validate_result_json(doc: dict, *, where: str = "result.json") -> None:
    """Validate against the project's schema ``metamoran/schemas/result.json`` if shipped."""
    try:
        text = resources.files("metamoran").joinpath("schemas/result.json").read_text()
    except (FileNotFoundError, ModuleNotFoundError, OSError):
        return
    import jsonschema

    try:
        jsonschema.validate(doc, json.loads(text))
    except jsonschema.ValidationError as exc:
        raise ValueError(f"{where}: does not match schema: {exc.message}") from None


def write_result(path: str | PathLike, result: PipelineResult) -> Path:
    """Validate and write ``result.json`` atomically."""
    from ..io.atomic import atomic_write_json

    doc = result_to_json(result)
    validate_result_json(doc, where=str(path))
    return atomic_write_json(path, doc)
