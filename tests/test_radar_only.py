"""Radar-only mode (metamoran.fusion.radar_only, .radar_only_fit) on point-target clusters."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from fixtures.point_targets import PointTarget, point_target_cube
from metamoran.errors import InputError
from metamoran.fusion.radar_only import (
    CAR,
    PERSON_OR_SIGN,
    RadarOnlyClassifier,
    box_size_m,
    camera_failure_reason,
    load_radar_only_classifier,
    radar_only_objects_from_cube,
    run_radar_only,
)
from metamoran.fusion.radar_only_fit import (
    BoxSample,
    evaluate_radar_only_classifier,
    fit_radar_only_classifier,
)
from metamoran.radar.array import mmwcas_array
from metamoran.radar.config import PRESETS
from metamoran.types import Capture, Instance, Segmentation

ARRAY = mmwcas_array()
CONFIG_20M = PRESETS["range-20m"].with_(n_loops=2)  # 4.2 cm bins; a static scene


def _rotate(points_xy: np.ndarray, yaw_rad: float) -> np.ndarray:
    c, s = math.cos(yaw_rad), math.sin(yaw_rad)
    return points_xy @ np.array([[c, s], [-s, c]])


def _car_points(centre_xy, yaw_rad, rng) -> np.ndarray:
    """Scatterers on the two faces of a 4.5 x 1.8 m car that face the radar."""
    half_l, half_w = 2.25, 0.9
    long_side = np.column_stack([np.linspace(-half_l, half_l, 7), np.full(7, -half_w)])
    short_side = np.column_stack([np.full(3, -half_l), np.linspace(-half_w, half_w, 3)])
    local = np.vstack([long_side, short_side]) + rng.normal(0, 0.05, (10, 2))
    return _rotate(local, yaw_rad) + np.asarray(centre_xy)


def _person_points(centre_xy, rng) -> np.ndarray:
    """Torso and limbs within a 0.5 m footprint."""
    return np.asarray(centre_xy) + rng.uniform(-0.2, 0.2, (3, 2))


def _scene(kind: str, seed: int):
    rng = np.random.default_rng(seed)
    range_m = rng.uniform(4.0, 18.0)
    azimuth = rng.uniform(-0.3, 0.3)
    centre = range_m * np.array([math.sin(azimuth), math.cos(azimuth)])
    if kind == CAR:
        xy = _car_points(centre, rng.uniform(0, math.pi), rng)
        amplitude = 1.0
    else:
        xy = _person_points(centre, rng)
        amplitude = 0.3
    heights = rng.uniform(-0.3, 0.3, len(xy))
    targets = [PointTarget((x, y, z), 0.0, amplitude) for (x, y), z in zip(xy, heights,
                                                                          strict=True)]
    cube = point_target_cube(CONFIG_20M, ARRAY, targets, noise_std=0.3,
                             rng=np.random.default_rng(seed + 1000))
    nearest_m = min(np.linalg.norm(t.position_m) for t in targets)
    return cube, nearest_m


def _samples(seeds):
    samples = []
    for seed in seeds:
        kind = CAR if seed % 2 == 0 else PERSON_OR_SIGN
        cube, nearest_m = _scene(kind, seed)
        objects = radar_only_objects_from_cube(cube, CONFIG_20M, ARRAY)
        assert len(objects) >= 1
        obj = objects[0]
        samples.append(BoxSample(obj.range_m, obj.length_m, obj.width_m, kind,
                                 depth_error_m=obj.depth_m - nearest_m, seed=seed))
    return samples


@pytest.fixture(scope="module")
def train_test():
    return _samples(range(0, 16)), _samples(range(100, 116))


def test_depth_is_nearest_point_within_10cm(train_test):
    _, test = train_test
    errors = np.abs([s.depth_error_m for s in test])
    assert np.median(errors) <= 0.10
    assert np.all(errors < 0.3)


def test_car_boxes_larger_than_person_boxes(train_test):
    train, _ = train_test
    car = [max(s.length_m, s.width_m) for s in train if s.label == CAR]
    person = [max(s.length_m, s.width_m) for s in train if s.label == PERSON_OR_SIGN]
    assert min(car) > 1.5
    assert max(person) < 1.0


def test_learned_thresholds_classify_held_out_seeds(train_test):
    train, test = train_test
    classifier = fit_radar_only_classifier(train, provenance={"seeds": "0-15"})
    report = evaluate_radar_only_classifier(classifier, test)
    assert report["accuracy"] >= 0.9
    assert report["confusion"][CAR][CAR] + report["confusion"][CAR][PERSON_OR_SIGN] == 8
    # round trip through the versioned file format
    again = RadarOnlyClassifier.from_dict(json.loads(json.dumps(classifier.to_dict())))
    assert again.length_threshold_m == pytest.approx(classifier.length_threshold_m)
    assert again.provenance == {"seeds": "0-15"}


def test_fit_is_exact_on_separable_boxes():
    samples = [BoxSample(5.0, 0.1 * k, 0.1, PERSON_OR_SIGN) for k in range(4)]
    samples += [BoxSample(5.0, 1.0 + k, 0.2, CAR) for k in range(4)]
    classifier = fit_radar_only_classifier(samples, range_edges_m=(0.0, 10.0))
    assert 0.3 < classifier.length_threshold_m[0] <= 1.0
    assert evaluate_radar_only_classifier(classifier, samples)["accuracy"] == 1.0


def test_two_objects_are_two_clusters():
    rng = np.random.default_rng(5)
    car = _car_points((-3.0, 10.0), 0.2, rng)
    person = _person_points((4.0, 12.0), rng)
    targets = [PointTarget((x, y, 0.0), 0.0, 1.0) for x, y in car]
    targets += [PointTarget((x, y, 0.0), 0.0, 0.5) for x, y in person]
    cube = point_target_cube(CONFIG_20M, ARRAY, targets, noise_std=0.3, rng=rng)
    objects = radar_only_objects_from_cube(cube, CONFIG_20M, ARRAY)
    assert len(objects) == 2
    centres_x = sorted(float(np.mean(o.points_m[:, 0])) for o in objects)
    assert centres_x[0] < -1.0 < 2.0 < centres_x[1]


def test_box_size_in_bearing_frame():
    # a 2 m radial segment and a 1 m cross-range segment at 45 deg
    bearing = np.array([math.sin(math.pi / 4), math.cos(math.pi / 4), 0.0])
    across = np.array([math.cos(math.pi / 4), -math.sin(math.pi / 4), 0.0])
    points = np.stack(
        [10 * bearing, 12 * bearing, 11 * bearing + 0.5 * across, 11 * bearing - 0.5 * across]
    )
    length, width = box_size_m(points)
    assert length == pytest.approx(2.0, abs=1e-9)
    assert width == pytest.approx(1.0, abs=1e-9)


def _grey(mean: float, std: float, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    values = np.clip(rng.normal(mean, std, (48, 64, 3)), 0, 1)
    return (values * 255).astype(np.uint8)


def test_camera_failure_reasons():
    car_mask = np.zeros((48, 64), bool)
    car_mask[10:20, 10:30] = True
    seg = Segmentation((Instance(1, "car", 0.9, car_mask),))
    assert camera_failure_reason(None, seg) == "no image"
    assert camera_failure_reason(_grey(0.03, 0.02), seg).startswith("dark frame")
    assert camera_failure_reason(_grey(0.97, 0.02), seg).startswith("washed-out")
    assert camera_failure_reason(_grey(0.5, 0.005), seg).startswith("no contrast")
    assert camera_failure_reason(_grey(0.4, 0.2), seg) is None
    assert camera_failure_reason(_grey(0.4, 0.2), Segmentation(())) == (
        "segmentation found no object of interest"
    )
    tree = Segmentation((Instance(2, "tree", 0.9, car_mask),))
    assert camera_failure_reason(_grey(0.4, 0.2), tree) is not None
    assert camera_failure_reason(_grey(0.4, 0.2), None, check_segmentation=False) is None


def test_classifier_file_errors(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"format": "something", "version": 1}))
    with pytest.raises(InputError, match="format"):
        load_radar_only_classifier(bad)
    with pytest.raises(InputError, match="missing"):
        load_radar_only_classifier(tmp_path / "absent.json")


class _Frames:
    def __init__(self, cube):
        self.cube = cube

    @property
    def n_frames(self) -> int:
        return 1

    def frame(self, index: int) -> np.ndarray:
        return self.cube


def test_run_radar_only_hook_returns_labelled_results(tmp_path):
    cube, nearest_m = _scene(CAR, 2)
    capture = Capture(root=tmp_path, config=CONFIG_20M, array=ARRAY, frames=_Frames(cube),
                      frame_index=0)
    classifier = RadarOnlyClassifier((0.0, 25.0), (1.0,), (1.0,))
    (result,) = run_radar_only(capture, classifier=classifier)
    assert result.id == 1 and result.status == "ok" and result.label == CAR
    assert abs(result.depth_m - nearest_m) < 0.1
    assert result.points_m.shape[1] == 3 and len(result.points_m) >= 3


@pytest.mark.slow
def test_radar_only_objects_stay_within_the_classifier_range():
    """A long-range scene whose far target the segmentation missed falls back to
    radar-only mode; its facades and poles at ~90 m are not labelled person/sign."""
    from metamoran.fusion.pipeline import run_pipeline
    from metamoran.fusion.radar_only import load_radar_only_classifier, radar_only_range_m
    from metamoran.sim.bundle import simulated_capture

    capture = simulated_capture("long-range-moving", seed=41, index=3, image=False)
    result = run_pipeline(capture)
    reach_m = radar_only_range_m(load_radar_only_classifier())
    assert result.mode == "radar_only" and reach_m == pytest.approx(21.5)
    assert result.diagnostics["radar_only_range_m"] == reach_m
    assert all(obj.depth_m <= reach_m for obj in result.objects)
    truth_m = capture.truth[0].depth_m
    assert any(abs(m["range_m"] - truth_m) < 2.0 for m in result.moving)  # still found
