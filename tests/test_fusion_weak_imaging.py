"""Weak-reflection bounds (fit, file round trip), imaging outliers, Hausdorff, occlusion."""

from __future__ import annotations

import numpy as np

from metamoran.fusion.imaging import modified_hausdorff_m, reject_outliers
from metamoran.fusion.occlusion import OcclusionAssessment, assess_occlusion, choose_peak
from metamoran.fusion.weak import fit_bounds, load_bounds, write_bounds
from metamoran.types import Instance


def test_fit_bounds_is_an_upper_bound_with_the_right_slope(tmp_path):
    rng = np.random.default_rng(0)
    ranges = rng.uniform(3, 60, 200)
    level_db = 40 - 40 * np.log10(ranges) + rng.normal(0, 2, ranges.size)  # 1/R^2 amplitude
    samples = [("car", r, 10 ** (v / 20)) for r, v in zip(ranges, level_db, strict=True)]
    bounds = fit_bounds(samples, quantile=0.99, margin_db=3.0, source="test",
                        slope_db_per_decade=None)
    car = bounds.for_label("car")
    assert abs(car.slope_db_per_decade - 40) < 2
    assert np.mean(10 ** (level_db / 20) <= car.magnitude(ranges)) > 0.99
    fixed = fit_bounds(samples, source="test").for_label("car")
    assert fixed.slope_db_per_decade == 40.0
    assert np.all(10 ** (level_db / 20) <= fixed.magnitude(ranges))
    path = write_bounds(tmp_path / "bounds.json", bounds)
    again = load_bounds(path)
    assert again.classes["car"] == car and again.source == "test"


def test_shipped_bounds_load():
    bounds = load_bounds()
    assert set(bounds.classes) >= {"car", "person", "stop sign"}
    assert all(b.n_samples >= 3 for b in bounds.classes.values())


def test_modified_hausdorff_known_value():
    a = np.array([[0.0, 10, 0], [1, 10, 0], [2, 10, 0]])
    b = a + [0, 0.5, 0]
    b = np.vstack([b, [[50.0, 50, 0]]])  # one far outlier: the median ignores it
    assert abs(modified_hausdorff_m(a, b) - 0.5) < 1e-9


def test_reject_outliers_drops_sparse_edge_bins_and_off_contour_points():
    rng = np.random.default_rng(0)
    azimuth = rng.uniform(-0.05, 0.05, 4000)
    ranges = 20 + 0.05 * rng.standard_normal(azimuth.size)
    ranges[:100] = 27.0  # smeared background points inside the object
    points = np.column_stack([ranges * np.sin(azimuth), ranges * np.cos(azimuth),
                              np.zeros_like(azimuth)])
    edge = np.array([[20 * np.sin(0.09), 20 * np.cos(0.09), 0.0]])  # a lone edge bin
    kept = reject_outliers(np.vstack([points, edge]), depth_m=19.95, extent_m=5.0)
    kept_ranges = np.linalg.norm(kept, axis=1)
    assert kept_ranges.max() < 21 and len(kept) > 3500
    assert not np.any(np.isclose(kept, edge).all(axis=1))


def _person_beside(label: str, rows: slice, cols: slice, depth_m: float,
                   person_depth_m: float):
    """assess_occlusion of a person mask next to one ``label`` instance, with the
    monocular depths given."""
    mask = np.zeros((100, 100), bool)
    mask[20:60, 40:60] = True
    other = np.zeros_like(mask)
    other[rows, cols] = True
    depth = np.where(other, depth_m, person_depth_m)
    target = Instance(1, "person", 0.9, mask)
    return assess_occlusion(target, (target, Instance(2, label, 0.9, other)), depth)


def test_occlusion_rule_takes_the_peak_behind_an_unknown_occluder():
    assessment = _person_beside("cart", slice(60, 80), slice(30, 70), 10.0, 14.0)
    assert assessment.truncated and assessment.unknown_occluders == (2,)
    d = np.linspace(5, 20, 301)
    power = np.exp(-((d - 10.0) / 0.2) ** 2) + 0.3 * np.exp(-((d - 14.0) / 0.2) ** 2)
    depth_m, _ = choose_peak(d, power, assessment, occluder=(10.0, 10.2))
    assert abs(depth_m - 14.0) < 0.06
    depth_m, _ = choose_peak(d, power, OcclusionAssessment(False))
    assert abs(depth_m - 10.0) < 0.06


def test_object_in_front_keeps_the_strongest_peak_when_it_matches_the_object():
    """The closer-peak rule (the object hides an instance behind it) picks between the
    object's return and the hidden instance's. A strongest peak whose depth matches the
    object's monocular depth (in ratio) is the object: a near-range return in front of it
    is not chosen. A strongest peak at the hidden instance's monocular depth still gives
    way to the closer candidate, and without monocular depths the rule is as before."""
    d = np.linspace(3, 30, 1351)

    def peak(at_m, height):
        return height * np.exp(-((d - at_m) / 0.15) ** 2)

    near_clutter_and_person = peak(4.4, 0.36) + peak(10.5, 1.0)
    hides_building = OcclusionAssessment(False, in_front_of=(5,), mono_depth_m=10.3,
                                         in_front_of_mono_depth_m=(24.2, 26.0))
    depth_m, why = choose_peak(d, near_clutter_and_person, hides_building)
    assert abs(depth_m - 10.5) < 0.06 and why.startswith("strongest peak")
    # the same P(d) with the object's monocular depth unknown: closest candidate, as before
    assert abs(choose_peak(d, near_clutter_and_person,
                           OcclusionAssessment(False, in_front_of=(5,)))[0] - 4.4) < 0.06
    # the strongest return is the building's (monocular 24 m): the closer one is the object
    building_and_person = peak(10.5, 0.5) + peak(24.5, 1.0)
    depth_m, why = choose_peak(d, building_and_person, hides_building)
    assert abs(depth_m - 10.5) < 0.06 and why == "closer peak (object in front)"


def test_assess_occlusion_records_the_monocular_depths_it_ordered_by():
    assessment = _person_beside("wall", slice(10, 90), slice(60, 90), 25.0, 10.0)
    assert assessment.in_front_of == (2,) and not assessment.truncated
    assert assessment.mono_depth_m == 10.0 and assessment.in_front_of_mono_depth_m == (25.0,)


def test_returns_of_segmented_carts_are_not_the_object():
    """Two carts: one unflagged in front (its front and body ~0.8 m deep), one flagged
    and ranged behind the strongest peak; the object's weaker return is still chosen."""
    from metamoran.fusion.pipeline.reflectors import (
        _UNKNOWN_OCCLUDER_EXTENT_M,
        _RangedInstance,
        _without_explained,
    )

    d = np.linspace(2, 15, 521)

    def peak(at_m, height):
        return height * np.exp(-((d - at_m) / 0.15) ** 2)

    power = peak(3.5, 1.0) + peak(4.2, 0.6) + peak(5.5, 0.8) + peak(9.4, 0.2)
    explained = [_RangedInstance(7, 3.5, 3.5 + _UNKNOWN_OCCLUDER_EXTENT_M, True),
                 _RangedInstance(8, 5.5, 5.5 + _UNKNOWN_OCCLUDER_EXTENT_M, True)]
    cleared = _without_explained(d, power, explained, near_m=0.06)
    assert np.all(cleared[(d >= 3.44) & (d <= 4.5)] == 0)  # the cart's body too
    flagged = OcclusionAssessment(True, unknown_occluders=(8,))
    depth_m, _ = choose_peak(d, cleared, flagged, occluder=(5.5, 6.5))
    assert abs(depth_m - 9.4) < 0.06
    depth_m, _ = choose_peak(d, cleared, OcclusionAssessment(False))
    assert abs(depth_m - 9.4) < 0.06
    # the uncleared P(d): the strongest peak (the unflagged cart) would have been taken
    assert abs(choose_peak(d, power, OcclusionAssessment(False))[0] - 3.5) < 0.06
    # nothing left: P(d) is returned unchanged rather than all zero
    assert np.array_equal(_without_explained(d, power, [_RangedInstance(9, 2.0, 15.0, True)],
                                             near_m=0.06), power)
