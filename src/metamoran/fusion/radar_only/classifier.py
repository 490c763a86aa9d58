"""Car vs person/sign from the cluster's box (:class:`RadarOnlyClassifier`): range-dependent
length and width thresholds, read from the versioned data file
``metamoran/data/radar_only_classifier.json`` (:func:`load_radar_only_classifier`), and
the range the classifier was fitted over (:func:`radar_only_range_m`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from importlib import resources
from os import PathLike

import numpy as np

from ...errors import InputError
from ...io.json_fields import read_json_object

CAR = "car"
PERSON_OR_SIGN = "person/sign"
CLASSIFIER_FORMAT = "metamoran.radar_only_classifier"
CLASSIFIER_VERSION = 1


@dataclass(frozen=True)
class RadarOnlyClassifier:
    """Range-dependent box-size thresholds: car if length or width reaches its threshold.

    ``range_edges_m`` (n + 1,) bound n range buckets; bucket ``i`` has thresholds
    ``length_threshold_m[i]`` and ``width_threshold_m[i]`` (``inf`` = feature unused).
    ``provenance`` records how the thresholds were learned.
    """

    range_edges_m: tuple[float, ...]
    length_threshold_m: tuple[float, ...]
    width_threshold_m: tuple[float, ...]
    version: int = CLASSIFIER_VERSION
    provenance: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        n = len(self.range_edges_m) - 1
        if n < 1 or len(self.length_threshold_m) != n or len(self.width_threshold_m) != n:
            raise ValueError("need n + 1 range edges and n thresholds of each kind")
        if any(b <= a for a, b in zip(self.range_edges_m, self.range_edges_m[1:], strict=False)):
            raise ValueError(f"range_edges_m must increase, got {self.range_edges_m}")

    def bucket(self, range_m: float) -> int:
        """Index of the range bucket of ``range_m`` (clamped to the first/last)."""
        index = int(np.searchsorted(self.range_edges_m, range_m, side="right")) - 1
        return min(max(index, 0), len(self.length_threshold_m) - 1)

    def margin(self, range_m: float, length_m: float, width_m: float) -> float:
        """``max(length / L_t, width / W_t)``: >= 1 means car."""
        i = self.bucket(range_m)
        return max(_ratio(length_m, self.length_threshold_m[i]),
                   _ratio(width_m, self.width_threshold_m[i]))

    def classify(self, range_m: float, length_m: float, width_m: float) -> str:
        """``"car"`` or ``"person/sign"``."""
        return CAR if self.margin(range_m, length_m, width_m) >= 1.0 else PERSON_OR_SIGN

    def to_dict(self) -> dict:
        return {
            "format": CLASSIFIER_FORMAT,
            "version": self.version,
            "rule": "car if box length_m >= length_threshold_m or box width_m >= "
                    "width_threshold_m of the range bucket (null = feature unused)",
            "buckets": [
                {
                    "range_min_m": self.range_edges_m[i],
                    "range_max_m": self.range_edges_m[i + 1],
                    "length_threshold_m": _finite_or_none(self.length_threshold_m[i]),
                    "width_threshold_m": _finite_or_none(self.width_threshold_m[i]),
                }
                for i in range(len(self.length_threshold_m))
            ],
            "provenance": self.provenance,
        }

    @classmethod
    def from_dict(cls, doc: dict, *, path: str | PathLike | None = None) -> RadarOnlyClassifier:
        if not isinstance(doc, dict) or doc.get("format") != CLASSIFIER_FORMAT:
            raise InputError(path, "format", expected=CLASSIFIER_FORMAT,
                             found=doc.get("format") if isinstance(doc, dict) else type(doc))
        if doc.get("version") != CLASSIFIER_VERSION:
            raise InputError(path, "version", expected=CLASSIFIER_VERSION, found=doc.get("version"))
        buckets = doc.get("buckets")
        if not isinstance(buckets, list) or not buckets:
            raise InputError(path, "buckets", expected="non-empty list", found=buckets)
        try:
            edges = [float(buckets[0]["range_min_m"])] + [float(b["range_max_m"]) for b in buckets]
            length = [_none_to_inf(b["length_threshold_m"]) for b in buckets]
            width = [_none_to_inf(b["width_threshold_m"]) for b in buckets]
        except (KeyError, TypeError, ValueError) as exc:
            raise InputError(path, "bucket entry", expected="range_min_m, range_max_m, "
                             "length_threshold_m, width_threshold_m", found=repr(exc)) from None
        try:
            return cls(tuple(edges), tuple(length), tuple(width),
                       version=CLASSIFIER_VERSION, provenance=dict(doc.get("provenance", {})))
        except ValueError as exc:
            raise InputError(
                path, "buckets", expected="consistent buckets", found=str(exc)
            ) from None


def _ratio(value: float, threshold: float) -> float:
    if not np.isfinite(threshold):
        return 0.0
    return value / threshold if threshold > 0 else math.inf


def _finite_or_none(value: float) -> float | None:
    return round(float(value), 4) if np.isfinite(value) else None


def _none_to_inf(value: object) -> float:
    return math.inf if value is None else float(value)


def load_radar_only_classifier(path: str | PathLike | None = None) -> RadarOnlyClassifier:
    """Read a classifier file; default the packaged ``data/radar_only_classifier.json``."""
    if path is None:
        path = resources.files("metamoran").joinpath("data/radar_only_classifier.json")
        if not path.is_file():
            raise InputError(path, "radar-only classifier", expected="a file",
                             found="missing (run python -m metamoran.fusion.radar_only_fit)")
    where = str(path)
    doc = read_json_object(where, "radar-only classifier")
    return RadarOnlyClassifier.from_dict(doc, path=where)


def radar_only_range_m(classifier: RadarOnlyClassifier) -> float:
    """The farthest range the classifier's thresholds were learned for, metres (its last
    bucket's edge; the paper's radar-only mode is for clutter-free scenes at 0-20 m,
    Sec. 7.2). Beyond it a box of clutter would be labelled by extrapolated thresholds:
    facades and poles at 90 m became "person/sign" objects on ``long-range-moving``
    scenes whose far target the segmentation missed."""
    return float(classifier.range_edges_m[-1])
