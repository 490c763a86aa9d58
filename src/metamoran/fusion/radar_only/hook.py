"""The pipeline's hook (:func:`run_radar_only`): the radar-only objects of a capture as
``ObjectResult`` entries of ``result.json``.
"""

from __future__ import annotations

import math

import numpy as np

from ...types import Capture
from .classifier import RadarOnlyClassifier
from .detect import radar_only_objects


def run_radar_only(
    capture: Capture,
    *,
    cube: np.ndarray | None = None,
    classifier: RadarOnlyClassifier | None | str = "default",
    first_id: int = 1,
    **options: object,
) -> list:
    """Pipeline hook: radar-only objects as ``ObjectResult`` records, ids from ``first_id``.

    Each object has status ``ok``, ``label`` ``car`` or ``person/sign``, ``depth_m`` =
    d*, its azimuth span in degrees, the cluster as depth image and a note with the
    box size. Ids number the objects strongest first (the pipeline may renumber).
    """
    from ..result import ObjectResult

    objects = radar_only_objects(capture, cube=cube, classifier=classifier, **options)
    results = []
    for k, obj in enumerate(objects):
        results.append(
            ObjectResult(
                id=first_id + k,
                label=obj.label,
                status="ok",
                depth_m=obj.depth_m,
                azimuth_deg=tuple(math.degrees(a) for a in obj.azimuth_span_rad),
                confidence=obj.confidence,
                points_m=obj.points_m,
                notes=[f"radar-only: box {obj.length_m:.2f} m (range) x {obj.width_m:.2f} m "
                       f"(cross-range), {len(obj.points_m)} peaks"],
            )
        )
    return results
