"""Class-consistency gate of P(d) candidates (metamoran.fusion.consistency, Sec. 5.3)."""

from __future__ import annotations

import numpy as np

from metamoran.fusion.consistency import class_consistent_power
from metamoran.fusion.geometry import AngularSpan
from metamoran.fusion.heatmap import Heatmap
from metamoran.fusion.occlusion import OcclusionAssessment, choose_peak
from metamoran.fusion.weak import ClassBound

BOUND = ClassBound(intercept_db=76.0, slope_db_per_decade=40.0)
RESOLUTION_M = 0.06


def _gaussian(depths_m: np.ndarray, centre_m: float, width_m: float = 0.1) -> np.ndarray:
    return np.exp(-0.5 * ((depths_m - centre_m) / width_m) ** 2)


def _scene(reflectors: list[tuple[float, float]]):
    """Heatmap and P(d) with reflectors ``(range_m, strength_db_relative_to_bound)`` in
    the span; P(d) is the given order of strength (first = strongest P)."""
    range_m = np.arange(0.0, 60.0, 0.05)
    sin_azimuth = np.linspace(-0.5, 0.5, 41)
    values = np.full((range_m.size, sin_azimuth.size), 1e-3, complex)
    span_column = np.argmin(np.abs(sin_azimuth))
    depths_m = np.arange(1.0, 58.0, 0.02)
    power = np.full(depths_m.shape, 1.0)
    for rank, (d, relative_db) in enumerate(reflectors):
        row = int(np.argmin(np.abs(range_m - d)))
        values[row, span_column] = BOUND.magnitude(d) * 10 ** (relative_db / 20)
        power += (100.0 - 20 * rank) * _gaussian(depths_m, d)
    heatmap = Heatmap(values, range_m, sin_azimuth)
    return depths_m, power, heatmap, AngularSpan(-0.05, 0.05)


def test_weak_near_clutter_is_set_aside_for_the_consistent_far_peak():
    # strongest P at 17 m but 27 dB under the person bound; a person at 51 m, 11 dB under
    depths, power, heatmap, span = _scene([(17.0, -27.0), (51.0, -11.0)])
    assert abs(depths[np.argmax(power)] - 17.0) < 0.05
    gated, consistency = class_consistent_power(depths, power, heatmap, span, BOUND,
                                                half_width_m=RESOLUTION_M)
    assert abs(depths[np.argmax(gated)] - 51.0) < 0.05
    by_depth = dict(zip(np.round(consistency.depths_m), consistency.consistent, strict=True))
    assert not by_depth[17.0] and by_depth[51.0]
    relative = dict(zip(np.round(consistency.depths_m), consistency.relative_db, strict=True))
    assert abs(relative[51.0] + 11.0) < 0.5 and abs(relative[17.0] + 27.0) < 0.5


def test_peak_above_the_bound_is_not_the_object_even_behind_an_occluder():
    # a building at 55 m 12 dB above the bound wins P(d); the person is at 24.7 m
    depths, power, heatmap, span = _scene([(55.0, +12.0), (24.7, -10.0)])
    gated, _ = class_consistent_power(depths, power, heatmap, span, BOUND, band_db=np.inf,
                                      half_width_m=RESOLUTION_M)
    cut = OcclusionAssessment(truncated=True, unknown_occluders=(7,))
    depth, _ = choose_peak(depths, gated, cut, occluder=(55.0, 55.3))
    assert abs(depth - 24.7) < 0.05
    ungated, _ = choose_peak(depths, power, cut, occluder=(55.0, 55.3))
    assert ungated > 55.0  # the old choice, on the building


def test_unlimited_band_keeps_weak_peaks_and_no_consistent_candidate_keeps_power():
    depths, power, heatmap, span = _scene([(17.0, -27.0), (51.0, -11.0)])
    gated, _ = class_consistent_power(depths, power, heatmap, span, BOUND, band_db=np.inf,
                                      half_width_m=RESOLUTION_M)
    assert abs(depths[np.argmax(gated)] - 17.0) < 0.05
    depths, power, heatmap, span = _scene([(20.0, +5.0), (40.0, -40.0)])
    gated, consistency = class_consistent_power(depths, power, heatmap, span, BOUND,
                                                half_width_m=RESOLUTION_M)
    assert not consistency.consistent.any()
    np.testing.assert_array_equal(gated, power)
