"""What the report measures against and groups by: the paper's headline numbers
(:data:`PAPER`, REFERENCE.md §2), the methods compared, the range buckets of the depth
breakdown and the thresholds of "mostly hidden" and "detected".
"""

from __future__ import annotations

METHODS = ("metamoran", "naive_fusion", "monocular")
"""Methods compared (paper Sec. 8, "Baselines")."""

METHOD_TITLES = {"metamoran": "Metamoran", "naive_fusion": "naive radar+camera",
                 "monocular": "monocular"}

RANGE_BUCKETS_M = (("0-20 m", 0.0, 20.0), ("20-60 m", 20.0, 60.0), ("60-95 m", 60.0, 95.0))
"""Range buckets of the depth breakdown: the paper's 4.2 cm (0-20 m) and 11.6 cm
(20-60 m) configurations (Sec. 10.1), plus the long-range static cars (Sec. 10.2)."""

MOSTLY_HIDDEN_FRACTION = 0.3
"""Objects of which less than this fraction of the radar-visible surface is seen (the
rest hidden by objects in front: truth ``visible_fraction``) are "mostly hidden"."""

STATIC_DETECTION_TOLERANCE_CELLS = 3
"""A static long-range car counts as detected when Metamoran's depth is within this
many range resolution cells of the truth (as for moving objects, scene.py)."""

PAPER = {
    "depth_error_m": {"metamoran": (0.28, 1.42), "naive_fusion": (3.75, 7.89),
                      "monocular": (6.5, 8.48)},
    "imaging_error_m": {"metamoran": (0.8, 1.82), "naive_fusion": (5.04, 8.27),
                        "monocular": (3.4, 6.59)},
    "improvement_x": {"naive_fusion": 13.0, "monocular": 23.0},
    "static_car_range_m": 90.0,
    "moving_range_m": {"car": 305.0, "stop sign": 298.0, "person": 229.0},
    "reflectivity_ratio_10_50": {"car": 16.7, "person": 63.0, "stop sign": 4.4},
    "orientation_ratio": {"car": 21.0, "stop sign": 1.68},
}
"""The paper's headline numbers (REFERENCE.md §2): (median, mean) errors in metres,
improvement ratios of the median depth error, detection ranges in metres, peak ratios."""
