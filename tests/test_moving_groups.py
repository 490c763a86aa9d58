"""Grouping moving detections into movers (``fusion/moving/groups.py``)."""

from __future__ import annotations

import math

import pytest

from metamoran.fusion.moving import MovingDetection, mover_groups, moving_objects
from metamoran.radar.array import mmwcas_array
from metamoran.radar.config import PRESETS

ARRAY = mmwcas_array()
CONFIG = PRESETS["range-320m"]  # 0.6 m range bins; the 86-element ULA's beam ~1.3 deg


def _det(range_m, azimuth_deg, velocity_mps, snr_db=20.0):
    return MovingDetection(range_m=range_m, azimuth_rad=math.radians(azimuth_deg),
                           elevation_rad=0.0, velocity_mps=velocity_mps, snr_db=snr_db)


def test_detections_of_one_walker_are_one_mover_and_others_are_not():
    detections = [
        _det(100.0, 3.0, 1.4, 30.0),   # torso
        _det(100.3, 3.5, 2.5),         # a leg: same cell, inside the gait spread
        _det(100.1, 2.8, 0.3),         # the other leg
        _det(104.0, 3.0, 1.9),         # 4 m farther: another walker
        _det(100.0, 9.0, 1.4),         # 6 deg aside
        _det(100.0, 3.0, -12.0),       # a car crossing the same cell
        _det(103.0, 3.0, -12.0),       # and its rear, 3 m behind at its velocity
        _det(100.8, 3.2, 5.0),         # 3.6 m/s from the torso, chained through the leg
    ]
    assert mover_groups(detections, CONFIG, ARRAY) == [0, 0, 0, 1, 2, 3, 3, 0]
    assert mover_groups([], CONFIG, ARRAY) == []


def test_a_rigid_bodys_centres_at_one_velocity_are_one_mover_over_its_length():
    v_bin = CONFIG.velocity_resolution_mps
    car = [_det(93.2, -4.5, 7.92, 30.0), _det(96.6, -5.0, 7.92 + 1.5 * v_bin)]  # 3.4 m apart
    assert mover_groups(car, CONFIG, ARRAY) == [0, 0]
    two_cars = [_det(93.2, -4.5, 7.92), _det(96.6, -5.0, 7.92 + 3 * v_bin)]
    assert mover_groups(two_cars, CONFIG, ARRAY) == [0, 1]
    too_long = [_det(93.2, -4.5, 7.92), _det(98.4, -4.5, 7.92)]  # 5.2 m > 5 m
    assert mover_groups(too_long, CONFIG, ARRAY) == [0, 1]


def test_tolerances_are_those_named():
    # velocities 0.5 m/s apart: inside a walker's spread, outside a rigid body's
    near = [_det(50.0, 0.0, 1.0), _det(50.0 + 1.9 * CONFIG.range_resolution_m, 0.0, 1.5)]
    far = [_det(50.0, 0.0, 1.0), _det(50.0 + 2.1 * CONFIG.range_resolution_m, 0.0, 1.5)]
    assert mover_groups(near, CONFIG, ARRAY) == [0, 0]
    assert mover_groups(far, CONFIG, ARRAY) == [0, 1]
    assert mover_groups(far, CONFIG, ARRAY, range_bins=3.0) == [0, 0]
    fast = [_det(50.0, 0.0, 1.0), _det(50.0, 0.0, 4.1)]
    assert mover_groups(fast, CONFIG, ARRAY) == [0, 1]
    width = CONFIG.wavelength_m / (ARRAY.azimuth_ula()[0].size * ARRAY.element_spacing_m)
    aside = [_det(50.0, 0.0, 1.0), _det(50.0, math.degrees(math.asin(2.1 * width)), 1.0)]
    assert mover_groups(aside, CONFIG, ARRAY) == [0, 1]


@pytest.mark.slow
def test_a_near_walkers_detections_share_one_mover_in_the_result():
    """Development seed 1, scene 1 of ``long-range-moving``: a walker at 60 m whose limbs
    give several detections (notes/long-range.md, session 12); in the ``moving`` list
    they are one mover."""
    from metamoran.eval.scene import simulated_scene_capture

    capture = simulated_scene_capture({"scenario": "long-range-moving", "seed": 1,
                                       "index": 1})
    (truth,) = capture.truth
    entries = moving_objects(capture)
    walker = [e for e in entries if abs(e["range_m"] - truth.depth_m) < 1.0]
    assert len(walker) >= 3
    assert {e["mover"] for e in walker} == {walker[0]["mover"]}
    assert all(e["mover"] >= 0 for e in entries)
