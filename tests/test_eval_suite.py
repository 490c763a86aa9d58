import json
from collections import Counter

import numpy as np
import pytest

from metamoran.errors import InputError
from metamoran.eval.scene import _match_moving, object_lidar_points
from metamoran.eval.suite import (
    capture_suite,
    interleave_strata,
    paper_suite,
    strata_of,
    stratified_subset,
)
from metamoran.sim.scenarios import make_scene
from metamoran.types import ObjectTruth


def test_paper_suite_mirrors_the_paper_counts():
    specs = paper_suite()
    scenarios = Counter(s["scenario"] for s in specs)
    assert scenarios["depth-los"] + scenarios["depth-plos"] == 146
    assert scenarios["reflectivity"] == 81
    assert scenarios["orientation"] == 7 + 8
    assert 380 <= len(specs) <= 420
    assert len({json.dumps(s, sort_keys=True) for s in specs}) == len(specs)
    labels = Counter(s["stratum"] for s in specs if s["scenario"] == "orientation")
    assert labels == {"orientation/stop sign": 7, "orientation/car": 8}


@pytest.mark.parametrize("scenario,index", [("depth-los", 4), ("depth-plos", 2),
                                            ("long-range-moving", 7), ("reflectivity", 6),
                                            ("orientation", 3), ("orientation", 11)])
def test_stratum_label_is_the_label_the_simulator_builds(scenario, index):
    spec = next(s for s in paper_suite() if s["scenario"] == scenario and s["index"] == index)
    scene = make_scene(scenario, seed=spec["seed"], index=index)
    target = next(o for o in scene.objects if o.instance_id == scene.meta["target_id"])
    assert spec["stratum"].split("/")[:2] == [scenario, target.label]


def test_stratified_subset_represents_every_stratum_in_proportion():
    specs = paper_suite()
    strata = strata_of(specs)
    subset = stratified_subset(specs, 60)
    assert len(subset) == 60
    counts = Counter(s["stratum"] for s in subset)
    assert set(counts) == set(strata)
    # a big stratum (depth-los: 24-25 of 398 per class) gets more than a small one
    assert counts["depth-los/car"] > counts["orientation/stop sign"]
    # every reflectivity class has its 10 m and 50 m scenes (the paper's 10 -> 50 m ratio)
    for label in ("car", "person", "stop sign"):
        assert counts[f"reflectivity/{label}/10m"] and counts[f"reflectivity/{label}/50m"]
    assert subset == stratified_subset(specs, 60)  # deterministic
    spread = [s["index"] for s in subset if s["stratum"] == "depth-los/car"]
    assert max(spread) - min(spread) > 30  # spread over the stratum, not its first scenes


def test_small_subset_covers_distinct_scenarios_and_whole_suite_is_identity():
    specs = paper_suite()
    subset = stratified_subset(specs, 4)
    assert len({s["scenario"] for s in subset}) == 4
    # each stratum's middle scene, not its first (its nearest distance, first angle)
    strata = strata_of(specs)
    for s in subset:
        members = [specs[i]["index"] for i in strata[s["stratum"]]]
        assert s["index"] == members[len(members) // 2]
    assert stratified_subset(specs, 10_000) == specs
    with pytest.raises(ValueError):
        stratified_subset(specs, 0)


def test_interleave_strata_is_a_permutation_with_every_stratum_early():
    specs = paper_suite()
    mixed = interleave_strata(specs)
    assert sorted(map(json.dumps, mixed)) == sorted(map(json.dumps, specs))
    n_strata = len(strata_of(specs))
    assert len({s["stratum"] for s in mixed[:n_strata]}) == n_strata


def test_capture_suite_finds_bundles_and_rejects_bad_folders(tmp_path):
    with pytest.raises(InputError):
        capture_suite(tmp_path / "absent")
    with pytest.raises(InputError):
        capture_suite(tmp_path)
    bundle = tmp_path / "site" / "b1"
    bundle.mkdir(parents=True)
    (bundle / "capture.json").write_text(json.dumps({"truth": "truth.json"}))
    (bundle / "truth.json").write_text(json.dumps({"objects": [{"label": "person"}]}))
    other = tmp_path / "b0"
    other.mkdir()
    (other / "capture.json").write_text("{}")
    specs = capture_suite(tmp_path)
    assert [s["stratum"] for s in specs] == ["captures/unlabelled", "captures/person"]
    assert specs[1]["capture"] == str(bundle.resolve())


def _truth(label="car", depth=20.0, span=(-2.0, 2.0)):
    return ObjectTruth(id=1, label=label, depth_m=depth, los=True, moving=True,
                       velocity_mps=5.0, azimuth_deg=span)


def test_object_lidar_points_keeps_span_depth_window_and_drops_ground():
    def at(range_m, azimuth_deg, z_m):
        a = np.radians(azimuth_deg)
        return [range_m * np.sin(a), range_m * np.cos(a), z_m]

    points = np.array([
        at(20.5, 0.0, 0.0),    # on the car
        at(24.0, 1.0, 0.5),    # rear of the car (within 5 m)
        at(20.5, 0.0, -1.0),   # ground in front of the car
        at(20.5, 8.0, 0.0),    # outside the span
        at(12.0, 0.0, 0.0),    # an occluder in front
        at(30.0, 0.0, 0.0),    # a wall behind
    ])
    kept = object_lidar_points(points, _truth(), ground_z_m=-1.0)
    assert len(kept) == 2
    np.testing.assert_allclose(kept, points[:2])


def test_moving_match_needs_span_and_range_within_cells():
    truth = _truth(depth=200.0)
    detections = [{"range_m": 200.5, "azimuth_deg": 15.0, "snr_db": 20},  # wrong angle
                  {"range_m": 212.0, "azimuth_deg": 0.0, "snr_db": 20},   # too far
                  {"range_m": 201.0, "azimuth_deg": 0.5, "snr_db": 12}]
    assert _match_moving(detections, truth, 0.6)["snr_db"] == 12
    assert _match_moving(detections[:2], truth, 0.6) is None


def test_lidar_truth_is_the_nearest_lidar_point_above_ground_in_the_span():
    from types import SimpleNamespace

    from metamoran.eval.scene import _lidar_truth

    lidar = np.array([[0.0, 12.0, 0.2], [0.3, 11.0, -0.99], [5.0, 9.0, 0.3], [0.1, 12.5, 0.4]])
    obj = SimpleNamespace(id=4, label="person", azimuth_deg=(-2.0, 2.0))
    truth = _lidar_truth(SimpleNamespace(lidar_m=lidar), obj, ground_z_m=-1.0)
    assert truth.id == 4 and truth.depth_m == pytest.approx(np.hypot(12.0, 0.2))
    assert _lidar_truth(SimpleNamespace(lidar_m=lidar[1:3]), obj, ground_z_m=-1.0) is None


def test_projection_weights_measured_scenarios_by_the_suite_counts():
    from metamoran.eval.report import project_full_suite

    records = [{"scenario": "depth-los", "timing_s": {"simulate": 10.0, "objects": 4.0,
                                                      "total": 6.0}},
               {"scenario": "depth-los", "timing_s": {"simulate": 20.0, "objects": 2.0,
                                                      "total": 4.0}}]
    proj = project_full_suite(records, workers=2)
    assert proj["serial_s"] == pytest.approx(73 * 20.0)
    assert proj["parallel_s"] == pytest.approx(73 * 10.0)
    assert proj["dominant_stage"] == "simulate"
    assert proj["stage_s"]["objects"] == pytest.approx(73 * 3.0)
    assert "depth-plos" in proj["unmeasured"] and proj["meets_target"] is None


def test_projection_uses_whole_scene_time_and_cpu_seconds_when_recorded():
    from metamoran.eval.report import project_full_suite

    records = [{"scenario": "radar-only",
                "timing_s": {"simulate": 1.0, "total": 2.0, "scene": 4.0},
                "cpu_s": {"simulate": 0.5, "score": 1.5, "scene": 2.0}},
               {"scenario": "radar-only",
                "timing_s": {"simulate": 1.0, "total": 2.0, "scene": 3.0},
                "cpu_s": {"simulate": 0.5, "score": 0.5, "scene": 1.0}}]
    proj = project_full_suite(records, workers=2)
    assert proj["serial_s"] == pytest.approx(36 * 3.5)  # 36 radar-only scenes
    assert proj["stage_s"]["other"] == pytest.approx(36 * 0.5)
    assert "scene" not in proj["stage_s"]
    assert proj["cpu_serial_s"] == pytest.approx(36 * 1.5)
    assert proj["cpu_stage_s"] == {"simulate": pytest.approx(18.0), "score": pytest.approx(36.0)}
    assert project_full_suite([{"scenario": "radar-only", "timing_s": {"total": 1.0}}],
                              workers=2)["cpu_serial_s"] is None


def test_projection_weights_scenes_that_range_every_object_by_their_own_count():
    from metamoran.eval.report import project_full_suite
    from metamoran.eval.scene import scores_bystanders
    from metamoran.eval.suite import paper_suite

    los = [s for s in paper_suite() if s["scenario"] == "depth-los"]
    n_every = sum(scores_bystanders(s) for s in los)
    assert 0 < n_every < len(los) and scores_bystanders(los[0]) and not scores_bystanders(los[1])
    records = [{"scenario": "depth-los", "bystanders": [], "timing_s": {"scene": 9.0}},
               {"scenario": "depth-los", "timing_s": {"scene": 3.0}}]
    proj = project_full_suite(records, workers=1)
    assert proj["serial_s"] == pytest.approx(n_every * 9.0 + (len(los) - n_every) * 3.0)
    assert proj["approximated"] == []
    only_every = project_full_suite(records[:1], workers=1)  # the other kind from it
    assert only_every["serial_s"] == pytest.approx(len(los) * 9.0)
    assert only_every["approximated"] == ["depth-los (targets)"]
