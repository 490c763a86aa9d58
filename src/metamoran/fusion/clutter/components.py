"""What a cancellation returns (:class:`CleanComponent`, :class:`CleanResult`), the point
a (range, sin azimuth) component stands for (:func:`point_on_plane`) and the grids the
cycles share (heatmap angles, range-spectrum padding).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

_HEATMAP_ANGLES = 256
"""sin(azimuth) cells of the heatmap each CLEAN cycle picks its peaks from."""

_SPECTRUM_PAD = 32
"""Zero-padding of the range spectrum the peak refinement reads (1/32 bin)."""


@dataclass(frozen=True)
class CleanComponent:
    """One cancelled point: range, sin(azimuth) (x / range), complex amplitude removed."""

    range_m: float
    sin_azimuth: float
    amplitude: complex


@dataclass
class CleanResult:
    """Residual samples after cancellation and what was removed."""

    residual: np.ndarray
    components: list[CleanComponent] = field(default_factory=list)
    n_cycles: int = 0
    stop_reason: str = ""


def point_on_plane(range_m: np.ndarray, sin_azimuth: np.ndarray) -> np.ndarray:
    """Radar-frame point at ``range_m`` with ``x = range * sin_azimuth``, z = 0.

    On the elevation-0 channels (all antennas at z = 0) a reflector's path lengths
    depend only on its range and x, so this point reproduces any elevation exactly.
    """
    range_m, sin_azimuth = np.broadcast_arrays(np.asarray(range_m, float), sin_azimuth)
    # the two products written straight into the (..., 3) result (no stacked copies);
    # the CLEAN refinement calls this on every round
    points = np.zeros(range_m.shape + (3,), np.result_type(range_m, sin_azimuth))
    np.multiply(range_m, sin_azimuth, out=points[..., 0])
    cos_az = np.sqrt(np.clip(1 - sin_azimuth**2, 0, None))
    np.multiply(range_m, cos_az, out=points[..., 1])
    return points
