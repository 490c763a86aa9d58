"""Radar-only mode: depth, sparse image and car vs person/sign when the camera fails.

Paper Sec. 7.2 ("Vision Impediments"): without camera priors Metamoran only works in
clutter-free scenes at short range (0-20 m). Every CFAR peak of the range-azimuth
heatmap is then an object's; the peaks close to the strongest reflector form a
cluster, the tightest range x cross-range box around it gives the object's size, and
range-dependent thresholds on the box's length and width separate car-like objects
from person/stop-sign-like ones (a size feature cannot tell a person from a sign). The
object's depth is the nearest point of its cluster (the paper's d*) and the cluster's
points are its sparse depth image.

:func:`camera_failure_reason` decides when the mode applies (no image; a dark,
washed-out or contrast-free frame; a segmentation with no object of interest).
:func:`radar_only_objects` is the detector-classifier; :func:`run_radar_only` is the
pipeline's hook. The thresholds live in the versioned data file
``metamoran/data/radar_only_classifier.json`` written by
:mod:`metamoran.fusion.radar_only_fit` from labelled simulated captures.

Modules
-------
- ``camera``: :func:`camera_failure_reason`.
- ``classifier``: :class:`RadarOnlyClassifier`, its data file, :func:`radar_only_range_m`.
- ``record``: :class:`RadarOnlyObject`.
- ``detect``: :func:`radar_only_objects`, :func:`radar_only_objects_from_cube`, built on
  ``heatmap`` (range-azimuth power), ``peaks`` (CFAR, sidelobes, clutter floor) and
  ``clusters`` (DBSCAN, :func:`box_size_m`).
- ``hook``: :func:`run_radar_only`.

References
----------
Paper Sec. 7.2 and Sec. 10.4 ("Vision Impediments": clutter-free, 0-20 m, 4.2 cm
resolution, car vs person/sign by bounding-box size).
"""

from __future__ import annotations

from .camera import camera_failure_reason
from .classifier import (
    CAR,
    PERSON_OR_SIGN,
    RadarOnlyClassifier,
    load_radar_only_classifier,
    radar_only_range_m,
)
from .clusters import box_size_m
from .detect import radar_only_objects, radar_only_objects_from_cube
from .hook import run_radar_only
from .record import RadarOnlyObject

__all__ = [
    "CAR",
    "PERSON_OR_SIGN",
    "RadarOnlyClassifier",
    "RadarOnlyObject",
    "box_size_m",
    "camera_failure_reason",
    "load_radar_only_classifier",
    "radar_only_objects",
    "radar_only_objects_from_cube",
    "radar_only_range_m",
    "run_radar_only",
]
