"""Depth bounds from class size and mask span (fusion.size_prior), their use in the depth
search window, and the closer-peak rule once hidden returns are gone (fusion.pipeline)."""

from __future__ import annotations

import numpy as np
import pytest

from metamoran.fusion.pipeline import PipelineOptions
from metamoran.fusion.pipeline.search import _search_grid
from metamoran.fusion.size_prior import MASK_EDGE_UNCERTAINTY_PX, span_depth_bounds_m
from metamoran.radar.config import PRESETS

PIXEL_RAD = 1.0 / 1060.0  # the simulated camera's fx (1224 px, 60 deg)


def _silhouette_span_and_depth(length_m, width_m, centre_m, azimuth_rad, yaw_rad):
    """Exact azimuth span of a box's outline and the range of its nearest point."""
    t = np.linspace(-0.5, 0.5, 81)
    u = np.array([np.cos(yaw_rad), np.sin(yaw_rad)])
    v = np.array([-np.sin(yaw_rad), np.cos(yaw_rad)])
    c = centre_m * np.array([np.sin(azimuth_rad), np.cos(azimuth_rad)])
    edges = [c + length_m * np.outer(t, u) + s * width_m / 2 * v for s in (-1, 1)]
    edges += [c + width_m * np.outer(t, v) + s * length_m / 2 * u for s in (-1, 1)]
    points = np.concatenate(edges)
    azimuth = np.arctan2(points[:, 0], points[:, 1])
    return float(azimuth.max() - azimuth.min()), float(np.hypot(*points.T).min())


@pytest.mark.parametrize(("length_m", "width_m"), [(4.5, 1.8), (4.0, 1.55), (5.0, 1.9)])
def test_car_depth_lies_inside_its_span_bounds_for_any_pose_and_edge_error(length_m, width_m):
    """Random poses (centre 3-95 m, azimuth +-30 deg, any yaw) and mask edges off by up
    to the allowed pixels each way: the near-surface depth is never outside the bounds."""
    rng = np.random.default_rng(7)
    for _ in range(400):
        span, depth = _silhouette_span_and_depth(
            length_m, width_m, rng.uniform(3.0, 95.0), rng.uniform(-0.52, 0.52),
            rng.uniform(0.0, 2 * np.pi))
        error_rad = rng.uniform(-1, 1, 2).sum() * MASK_EDGE_UNCERTAINTY_PX * PIXEL_RAD
        floor_m, ceiling_m = span_depth_bounds_m("car", span + error_rad, pixel_rad=PIXEL_RAD,
                                                 whole=True)
        assert floor_m <= depth <= ceiling_m


def test_bounds_are_tight_enough_to_exclude_near_clutter():
    # a car 1.8 m wide end-on at 17.3 m (depth-los seed 41 #6 had 3.3 m ground chosen)
    span = 2 * np.arctan(0.9 / 17.3)
    floor_m, ceiling_m = span_depth_bounds_m("car", span, pixel_rad=PIXEL_RAD, whole=True)
    assert 6.0 < floor_m < 17.3 < ceiling_m < 60.0
    # a cut mask spans less than the object: only the ceiling holds
    cut_floor, cut_ceiling = span_depth_bounds_m("car", span, pixel_rad=PIXEL_RAD, whole=False)
    assert cut_floor == 0.0 and cut_ceiling == ceiling_m
    # a far, eroded walker mask of 5 px (55.9 m, seed-0 depth-los #31): floor well short
    floor_m, ceiling_m = span_depth_bounds_m("person", 5 * PIXEL_RAD, pixel_rad=PIXEL_RAD,
                                             whole=True)
    assert floor_m < 30.0 and ceiling_m == float("inf")  # narrower than the margin


def test_bounds_reject_bad_input_and_unknown_classes():
    assert span_depth_bounds_m("cart", 0.1, pixel_rad=PIXEL_RAD, whole=True) == (0.0, np.inf)
    assert span_depth_bounds_m("car", 0.0, pixel_rad=PIXEL_RAD, whole=True) == (0.0, np.inf)
    assert span_depth_bounds_m("car", np.nan, pixel_rad=PIXEL_RAD, whole=True) == (0.0, np.inf)
    with pytest.raises(ValueError, match="pixel_rad"):
        span_depth_bounds_m("car", 0.1, pixel_rad=0.0, whole=True)


class _Contour:
    def __init__(self, reference_range_m):
        self.reference_range_m = reference_range_m
        self.monocular_known = True


def test_search_grid_takes_the_floor_and_extends_to_a_finite_ceiling():
    config = PRESETS["range-120m"]
    options = PipelineOptions()
    contour = _Contour(32.0)  # monocular 32 m: window 12.8-80 m
    mono = _search_grid(config, contour, options)
    assert mono[0] == pytest.approx(12.8, abs=0.2) and mono[-1] == pytest.approx(80.0, abs=0.2)
    # a car at 85 m spanning ~1.5 deg: floor 25 m, ceiling 119 m
    grid = _search_grid(config, contour, options, span_bounds=(25.0, 110.0))
    assert grid[0] == pytest.approx(25.0, abs=0.2) and grid[-1] == pytest.approx(110.0, abs=0.2)
    # a ceiling inside the monocular window does not narrow it; an infinite one is ignored
    grid = _search_grid(config, contour, options, span_bounds=(0.0, 50.0))
    assert grid[0] == mono[0] and grid[-1] == mono[-1]
    grid = _search_grid(config, contour, options, span_bounds=(0.0, np.inf))
    assert grid[-1] == mono[-1]


def test_hidden_instances_whose_returns_are_gone_no_longer_trigger_the_closer_peak_rule():
    from metamoran.fusion.occlusion import OcclusionAssessment, choose_peak
    from metamoran.fusion.pipeline.reflectors import _hidden_with_returns_left

    hides = OcclusionAssessment(False, in_front_of=(5, 7), mono_depth_m=8.5,
                                in_front_of_mono_depth_m=(24.0, 30.0))
    assert _hidden_with_returns_left(hides, removed=set()) is hides
    assert _hidden_with_returns_left(hides, removed={9}) is hides
    partly = _hidden_with_returns_left(hides, removed={5})
    assert partly.in_front_of == (7,) and partly.in_front_of_mono_depth_m == (30.0,)
    assert partly.mono_depth_m == 8.5 and not partly.truncated
    # near clutter at 6 m and the car at 19.2 m (held-out depth-los 51/15, whose fence
    # had been ranged and cancelled): with every hidden return gone, the strongest stays
    d = np.linspace(5.0, 25.0, 2001)
    power = (0.13 * np.exp(-((d - 6.1) / 0.15) ** 2) + np.exp(-((d - 19.2) / 0.15) ** 2))
    assert abs(choose_peak(d, power, hides)[0] - 6.1) < 0.05
    depth_m, why = choose_peak(d, power, _hidden_with_returns_left(hides, removed={5, 7}))
    assert abs(depth_m - 19.2) < 0.05 and why == "strongest peak"


def test_a_far_car_whose_monocular_depth_is_far_too_short_is_still_ranged():
    """End to end on a simulated long-range-static capture (car at 67.6 m). Scaling the
    monocular depth map by 0.3 (REFERENCE.md: networks put cars at 80-100 m at a few
    metres) moves the 0.4-2.5x window's far end to ~27 m: without the size prior the
    pipeline ranges clutter 62 m short; with it the span's ceiling reopens the search."""
    import dataclasses

    from metamoran.fusion.pipeline import run_pipeline
    from metamoran.sim.bundle import simulated_capture

    capture = simulated_capture("long-range-static", seed=5, index=4, image=False)
    (truth,) = capture.truth
    short = dataclasses.replace(capture, mono_depth_m=capture.mono_depth_m * np.float32(0.3))

    def error_m(cap, size_prior):
        options = PipelineOptions(object_ids=(truth.id,), size_prior=size_prior)
        (obj,) = run_pipeline(cap, options=options).objects
        assert obj.status == "ok"
        return obj.depth_m - truth.depth_m

    assert abs(error_m(capture, True)) < 0.9  # 3 range cells at 30 cm
    assert abs(error_m(short, True)) < 0.9
    assert error_m(short, False) < -30.0  # the monocular window alone loses the car


def test_p_of_d_beyond_the_size_ceiling_is_set_aside_but_never_all_of_it():
    from metamoran.fusion.pipeline.search import _within_ceiling

    d = np.linspace(5.0, 60.0, 1101)
    # a stop sign at 22.5 m and the facade behind it at 38.5 m, stronger (dev plos 44/20)
    power = 0.4 * np.exp(-((d - 22.5) / 0.2) ** 2) + np.exp(-((d - 38.5) / 0.3) ** 2)
    cut, changed = _within_ceiling(d, power, 28.6)
    assert changed and np.all(cut[d > 28.6] == 0) and np.array_equal(cut[d <= 28.6],
                                                                      power[d <= 28.6])
    assert abs(d[np.argmax(cut)] - 22.5) < 0.06
    assert _within_ceiling(d, power, np.inf) == (power, False)
    assert _within_ceiling(d, power, 70.0)[1] is False  # nothing beyond
    assert _within_ceiling(d, power, 4.0)[1] is False  # nothing would be left


def test_an_object_whose_size_floor_is_beyond_the_search_reach_is_not_found():
    """A whole car whose mask span puts it beyond the farthest depth searched cannot be
    in any window: ``not_found`` with a note, not the depth of a nearer reflector (the
    whole-range fallback used to take one). Just inside the reach it is searched."""
    from metamoran.fusion.pipeline import run_pipeline
    from metamoran.sim.bundle import simulated_capture

    capture = simulated_capture("long-range-static", seed=5, index=4, image=False)
    (truth,) = capture.truth

    def ranged(max_depth_m):
        options = PipelineOptions(object_ids=(truth.id,), max_depth_m=max_depth_m)
        (obj,) = run_pipeline(capture, options=options).objects
        return obj

    floor_m = ranged(None).diagnostics["span_bounds_m"][0]
    assert 0.0 < floor_m < truth.depth_m
    beyond = ranged(0.9 * floor_m)
    assert beyond.status == "not_found" and beyond.depth_m is None
    assert any("not searched" in note for note in beyond.notes)
    inside = ranged(floor_m + 2.0)
    assert not any("not searched" in note for note in inside.notes)
    assert inside.diagnostics["search_window_m"][0] >= floor_m - 0.01
