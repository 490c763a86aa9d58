"""End to end on the independent box scenes (tests/fixtures/fusion_scenes.py)."""

from __future__ import annotations

import numpy as np
import pytest

from fixtures.fusion_scenes import (
    Box,
    SceneSpec,
    car_box,
    clutter_boxes,
    fixture_config,
    make_scene,
    person_box,
)
from metamoran.fusion.imaging import modified_hausdorff_m
from metamoran.fusion.pipeline import PipelineOptions, run_pipeline
from metamoran.fusion.suite import object_lidar_points

CONFIG = fixture_config(n_samples=256)  # 23 cm bins to 59.5 m: fast
OPTIONS = PipelineOptions(use_weak_bounds=False)


@pytest.fixture(scope="module")
def car_scene():
    car = car_box(1, 24.0, -6.0)
    spec = SceneSpec("car", (car,) + clutter_boxes(5, avoid=(car,)), mono_scale=1.25, seed=11)
    return make_scene(spec, config=CONFIG)


@pytest.mark.slow
def test_car_in_clutter_ranged_and_imaged(car_scene):
    result = run_pipeline(car_scene, options=OPTIONS)
    (obj,) = [o for o in result.objects if o.id == 1]
    truth = car_scene.truth[0].depth_m
    assert obj.status == "ok"
    assert abs(obj.depth_m - truth) < 0.3
    assert abs(obj.monocular_depth_m - truth) > 3.0  # the 25 % monocular scale error
    lidar = object_lidar_points(car_scene, 1)
    assert modified_hausdorff_m(obj.points_m, lidar) < 0.8
    assert set(result.timing_s) >= {"radar", "clutter", "objects", "total"}
    assert 0.0 <= obj.confidence <= 1.0


@pytest.mark.slow
def test_person_behind_cart_takes_the_farther_peak():
    person = person_box(1, 14.0, 4.0)
    lo, hi = np.array(person.low_m), np.array(person.high_m)
    cart = Box(50, "cart", (lo[0] - 0.4, lo[1] - 1.6, -1.0), (hi[0] + 0.4, lo[1] - 0.8, -0.1),
               3.0, False, 30)
    spec = SceneSpec("plos", (person, cart), mono_scale=0.8, seed=4, extras={"los": False})
    capture = make_scene(spec, config=CONFIG)
    (obj,) = run_pipeline(capture, options=OPTIONS).objects
    assert obj.status == "ok"
    assert abs(obj.depth_m - capture.truth[0].depth_m) < 0.3
    assert any("occluder" in note or "truncated" in note for note in obj.notes)


def test_out_of_fov_and_not_found():
    faint = Box(1, "person", (-0.25, 30.0, -1.0), (0.25, 30.3, 0.75), -90.0, True, 5)
    capture = make_scene(SceneSpec("faint", (faint,), seed=2), config=CONFIG)
    (obj,) = run_pipeline(capture, options=OPTIONS).objects
    assert obj.status == "not_found" and obj.depth_m is None
    side = person_box(1, 20.0, 15.0)
    capture = make_scene(SceneSpec("side", (side,), seed=3), config=CONFIG)
    narrow = PipelineOptions(use_weak_bounds=False, fov_deg=5.0)
    (obj,) = run_pipeline(capture, options=narrow).objects
    assert obj.status == "out_of_fov" and obj.depth_m is None


def test_known_reflector_behind_is_not_ranged_on_the_target():
    """A weak building facade 15 m behind a person, inside the person's span: ranged with
    its own contour (all of it in the span) over its own monocular window, it answers at
    the person's depth and the cancellation then removes the person (-24 dB before the
    fix). Ranged only behind the person's monocular depth, the person's return stays."""
    from metamoran.fusion.heatmap import range_azimuth_heatmap
    from metamoran.fusion.pipeline.reflectors import (
        _cancel_known_reflectors,
        _known_reflectors_in_span,
    )
    from metamoran.fusion.pipeline.run import _calibrated, _instance_spans, _targets
    from metamoran.fusion.template import elevation_zero_channels, static_channel_data

    person = person_box(1, 10.0, -5.0)
    x_m = 25.0 * np.sin(np.radians(-5.0))
    facade = Box(60, "building", (x_m - 0.4, 25.0, -1.0), (x_m + 0.4, 26.0, 6.0), 0.0, False,
                 60)
    capture = make_scene(SceneSpec("behind", (person, facade), seed=7), config=CONFIG)
    (target,) = [t for t in _targets(capture, OPTIONS) if t.instance.id == 1]
    spans = _instance_spans(capture)
    known = [(i, spans[i.id]) for i in _known_reflectors_in_span(capture, target, spans)]
    assert [i.id for i, _ in known] == [60]
    channels = elevation_zero_channels(capture.array)
    samples = static_channel_data(_calibrated(capture, capture.radar_cube()), channels)
    cleaned, cancelled = _cancel_known_reflectors(capture, samples, channels, known,
                                                     target, OPTIONS)
    # the facade was ranged behind the person (its front at 25 m) and cancelled there
    ((facade_id, near_m, far_m),) = cancelled
    assert facade_id == 60 and near_m < 25.0 < far_m and near_m > 20.0

    def person_peak(data):
        heatmap = range_azimuth_heatmap(data, capture.config, channels,
                                        element_spacing_m=capture.array.element_spacing_m)
        rows = np.abs(heatmap.range_m - capture.truth[0].depth_m) < 0.5
        return heatmap.magnitude[np.ix_(rows, target.span.contains(heatmap.azimuth_rad))].max()

    assert 20 * np.log10(person_peak(cleaned) / person_peak(samples)) > -1.0



def test_a_note_says_when_monocular_depth_is_beyond_the_configuration(car_scene):
    def beyond_notes(capture):
        (obj,) = [o for o in run_pipeline(capture, options=OPTIONS).objects if o.id == 1]
        return [n for n in obj.notes if "beyond the" in n and "IF pass band" in n]

    assert beyond_notes(car_scene) == []  # monocular 30 m, pass band 53.5 m
    car = car_box(1, 24.0, -6.0)
    far = make_scene(SceneSpec("car", (car,) + clutter_boxes(5, avoid=(car,)),
                               mono_scale=2.4, seed=11), config=CONFIG)
    (note,) = beyond_notes(far)
    assert f"{CONFIG.if_passband_range_m:.1f} m" in note


def test_a_mask_without_monocular_depth_is_searched_over_the_whole_range(car_scene):
    import dataclasses

    (inst,) = [i for i in car_scene.segmentation.instances if i.id == 1]
    depth = car_scene.mono_depth_m.copy()
    depth[inst.mask] = np.nan  # "NaN where unknown" on the whole object
    capture = dataclasses.replace(car_scene, mono_depth_m=depth)
    options = PipelineOptions(use_weak_bounds=False, object_ids=(1,))
    (obj,) = run_pipeline(capture, options=options).objects
    assert obj.monocular_depth_m is None  # not the contour's made-up fallback depth
    assert any(n.startswith("no monocular depth on the mask") for n in obj.notes)
    (known,) = run_pipeline(car_scene, options=options).objects
    assert known.monocular_depth_m is not None and not any(
        n.startswith("no monocular depth") for n in known.notes)


def test_a_wanted_instance_with_an_empty_mask_is_reported_not_found(car_scene):
    import dataclasses

    from metamoran.types import Instance

    empty = Instance(77, "person", 0.9, np.zeros_like(car_scene.segmentation.instances[0].mask))
    segmentation = dataclasses.replace(
        car_scene.segmentation, instances=car_scene.segmentation.instances + (empty,))
    capture = dataclasses.replace(car_scene, segmentation=segmentation)
    objects = run_pipeline(capture, options=PipelineOptions(
        use_weak_bounds=False, object_ids=(1, 77))).objects
    assert [o.id for o in objects] == [1, 77]
    assert objects[1].status == "not_found" and objects[1].depth_m is None
    assert objects[1].notes == ["empty mask: the segmentation gives it no pixel"]
