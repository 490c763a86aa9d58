"""The ground-contact cue that orders adjacent ground-standing masks (Sec. 7.1's
occlusion reasoning; notes/fusion-accuracy.md, session 20)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from metamoran.fusion.occlusion import assess_occlusion, ground_contact_order
from metamoran.sim.bundle import simulated_capture
from metamoran.sim.scene_file import read_scene_file
from metamoran.types import Instance


def _instance(instance_id: int, label: str, rows: slice, cols: slice,
              shape=(100, 100)) -> Instance:
    mask = np.zeros(shape, bool)
    mask[rows, cols] = True
    return Instance(instance_id, label, 0.9, mask)


def test_the_mask_that_meets_the_ground_lower_is_in_front():
    person = _instance(1, "person", slice(20, 60), slice(40, 60))
    cart_below = _instance(2, "cart", slice(45, 70), slice(30, 55))
    cart_above = _instance(3, "cart", slice(40, 55), slice(50, 80))
    assert ground_contact_order(person, cart_below) == -1
    assert ground_contact_order(person, cart_above) == 1
    assert ground_contact_order(cart_below, person) == 1


@pytest.mark.parametrize("label, rows, why", [
    ("stop sign", slice(45, 70), "a sign's mask is its plate, above the ground"),
    ("wall", slice(45, 70), "not a ground-standing class"),
    ("cart", slice(45, 100), "cut by the image's lower border"),
    ("cart", slice(40, 61), "one row apart: within the margin"),
])
def test_the_cue_does_not_decide(label, rows, why):
    person = _instance(1, "person", slice(20, 60), slice(40, 60))
    assert ground_contact_order(person, _instance(2, label, rows, slice(30, 55))) == 0, why


def test_the_cue_overrides_monocular_depth_and_falls_back_to_it():
    """A cart in front whose monocular depth reads 40 % behind the person (the order
    the medians got wrong for 28 % of carts) is still the occluder in front; a wall is
    ordered by the medians as before."""
    person = _instance(1, "person", slice(20, 60), slice(40, 60))
    cart = _instance(2, "cart", slice(45, 70), slice(30, 55))
    depth = np.where(cart.mask, 14.0, 10.0)
    assessment = assess_occlusion(person, (person, cart), depth)
    assert assessment.truncated and assessment.unknown_occluders == (2,)
    assert "meets the ground lower" in assessment.notes[0]
    wall = _instance(2, "wall", slice(45, 70), slice(30, 55))
    assessment = assess_occlusion(person, (person, wall), depth)
    assert not assessment.truncated and assessment.in_front_of == (2,)


@pytest.mark.parametrize("cart_range_m, expected", [(17.0, -1), (23.0, 1)])
def test_simulated_cart_and_walker_are_ordered_by_their_ground_contact(
        tmp_path, cart_range_m, expected):
    """Rendered and segmented by the simulator: a cart 3 m in front of or behind a
    person at 20 m, offset so that it hides part of the person or is hidden."""
    scene = {"scene_format_version": 1, "name": "cart-and-walker", "site": "open",
             "objects": [{"kind": "person", "position_m": [0.0, 20.0]},
                         {"kind": "cart", "position_m": [0.5, cart_range_m], "yaw_deg": 90}]}
    path = tmp_path / "scene.json"
    path.write_text(json.dumps(scene))
    capture = simulated_capture(read_scene_file(path), seed=0, image=False, lidar=False)
    by_label = {i.label: i for i in capture.segmentation.instances}
    assert set(by_label) == {"person", "cart"}
    assert ground_contact_order(by_label["person"], by_label["cart"]) == expected


def test_an_occluder_within_the_mask_width_leaves_the_span_whole():
    """A cart before the middle of a car hides part of its height, not its width; one
    at its side may hide part of its width (the size floor of _span_bounds then goes)."""
    car = _instance(1, "car", slice(30, 60), slice(20, 80))
    middle = _instance(2, "cart", slice(45, 70), slice(40, 60))
    side = _instance(3, "cart", slice(45, 70), slice(10, 35))
    depth = np.full(car.mask.shape, 20.0)
    assert assess_occlusion(car, (car, middle), depth).occluders_within_width
    assessment = assess_occlusion(car, (car, middle, side), depth)
    assert assessment.truncated and not assessment.occluders_within_width
    assert not assess_occlusion(car, (car,), depth).occluders_within_width
