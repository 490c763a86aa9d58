"""The paper's two baselines, computed in the same run (Sec. 8, "Baselines").

References
----------
Paper Sec. 8: (1) naive camera-radar fusion: "perform standard radar beamforming ...
bound the output to the azimuth span and then pick the strongest reflector"; (2)
monocular depth estimation, read at the same point as the other methods.
"""

from __future__ import annotations

import numpy as np

from .contour import Contour
from .geometry import AngularSpan
from .heatmap import Heatmap

__all__ = ["naive_fusion_depth", "monocular_depth"]


def naive_fusion_depth(
    heatmap: Heatmap, span: AngularSpan, *, min_range_m: float = 0.5
) -> float | None:
    """Range of the strongest beamformed cell inside ``span`` (None if the span is empty).

    ``heatmap`` should be plain (unwindowed, not decluttered) beamforming of the raw
    samples, as the baseline is defined.
    """
    columns = span.contains(heatmap.azimuth_rad)
    if not np.any(columns):
        nearest = int(np.argmin(np.abs(heatmap.azimuth_rad - span.centre_rad)))
        columns = np.zeros_like(columns)
        columns[nearest] = True
    rows = heatmap.range_m >= min_range_m
    block = heatmap.magnitude[np.ix_(rows, columns)]
    if block.size == 0:
        return None
    r_idx, _ = np.unravel_index(int(np.argmax(block)), block.shape)
    return float(heatmap.range_m[rows][r_idx])


def monocular_depth(contour: Contour) -> float:
    """Monocular range at the contour's reference point (the same robust "closest
    depth" that d* estimates), metres."""
    return float(contour.reference_range_m)
