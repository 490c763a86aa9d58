"""Scenario scenes: names, determinism, range configurations, objects, truth."""

from __future__ import annotations

import numpy as np
import pytest

from metamoran.radar.config import PRESETS
from metamoran.sim.bundle import object_truth
from metamoran.sim.objects import gait_rate_rad_per_s, make_car, make_person, with_ground_bounce
from metamoran.sim.scenarios import (
    GROUND_Z_M,
    LONG_RANGE_MOVING_DISTANCES_M,
    LONG_RANGE_STATIC_DISTANCES_M,
    ORIENTATION_CAR_YAWS_DEG,
    ORIENTATION_SIGN_YAWS_DEG,
    SCENARIOS,
    _target_extent_m,
    make_scene,
    preset_for_range,
    scene_camera,
    scene_config,
)

CLUTTER = {"building", "fence", "pole", "wall", "train", "tree"}


def _target(scene):
    targets = [o for o in scene.objects if o.of_interest]
    assert len(targets) == 1
    return targets[0]


def test_unknown_scenario_and_label_are_refused():
    with pytest.raises(ValueError, match="unknown scenario"):
        make_scene("nope", seed=0)
    with pytest.raises(ValueError, match="label"):
        make_scene("depth-los", seed=0, label="bicycle")


@pytest.mark.parametrize("name", SCENARIOS)
def test_same_seed_same_scene_other_seed_other_scene(name):
    a = make_scene(name, seed=3, index=1)
    b = make_scene(name, seed=3, index=1)
    assert [o.label for o in a.objects] == [o.label for o in b.objects]
    for oa, ob in zip(a.objects, b.objects, strict=True):
        np.testing.assert_array_equal(oa.scatterers.positions_m, ob.scatterers.positions_m)
        np.testing.assert_array_equal(oa.scatterers.sqrt_rcs_m, ob.scatterers.sqrt_rcs_m)
    c = make_scene(name, seed=4, index=1)
    assert not np.array_equal(
        np.concatenate([o.scatterers.sqrt_rcs_m for o in a.objects]),
        np.concatenate([o.scatterers.sqrt_rcs_m for o in c.objects]))
    ids = [o.instance_id for o in a.objects]
    assert len(set(ids)) == len(ids) and min(ids) > 0
    assert a.meta["scenario"] == name and a.meta["preset"] in PRESETS


def test_presets_follow_the_paper_range_buckets():
    assert preset_for_range(8.0) == "range-20m"
    assert preset_for_range(35.0) == "range-60m"
    assert preset_for_range(85.0) == "range-120m"
    assert preset_for_range(300.0) == "range-320m"
    for name, index in [("depth-los", 0), ("depth-los", 1), ("long-range-static", 0),
                        ("long-range-moving", 2), ("radar-only", 0)]:
        scene = make_scene(name, seed=0, index=index)
        truth = object_truth(scene, _target(scene))
        assert truth.depth_m + 2.5 < 0.9 * scene_config(scene).max_range_m


def test_depth_scenes_span_3_to_58_m_in_clutter_at_two_sites():
    sites, labels, distances = set(), set(), []
    for index in range(12):
        scene = make_scene("depth-los", seed=1, index=index)
        target = _target(scene)
        labels.add(target.label)
        sites.add(scene.meta["site"])
        clutter = [o for o in scene.objects if o.label in CLUTTER or not o.of_interest]
        assert len(clutter) >= 5
        distances.append(np.hypot(*target.primitives[0].bounds()[0][:2]))
        truth = object_truth(scene, target)
        assert truth.los, f"index {index}: LOS scene hides its target"
    assert sites == {"parking-lot", "roadside"}
    assert labels == {"car", "person", "stop sign"}
    assert 3.0 <= min(distances) and max(distances) <= 60.0


def test_plos_scenes_hide_part_of_the_target_behind_carts():
    hidden = 0
    for index in range(6):
        scene = make_scene("depth-plos", seed=2, index=index)
        assert any(o.label == "cart" for o in scene.objects)
        truth = object_truth(scene, _target(scene))
        hidden += not truth.los
        assert 0.0 < truth.extra["visible_fraction"] <= 1.0
    assert hidden >= 4


def test_truth_depth_is_nearest_visible_surface():
    scene = make_scene("reflectivity", seed=0, label="car", distance_m=20.0, yaw_rad=0.0)
    truth = object_truth(scene, _target(scene))
    # car centred at 20 m, driving away: its rear face is 2.25 m nearer
    assert truth.depth_m == pytest.approx(20.0 - 2.25, abs=0.05)
    assert truth.azimuth_deg[0] < 0 < truth.azimuth_deg[1]
    assert not truth.moving and truth.velocity_mps == 0.0


def _distance_m(scene) -> float:
    truth = object_truth(scene, _target(scene))
    return float(truth.extra["distance_m"])


@pytest.mark.parametrize(("name", "index", "label", "distance_m"), [
    ("long-range-static", 0, "car", 60.0),
    ("long-range-static", 6, "car", 75.0),
    ("long-range-static", 14, "car", 95.0),  # the far end, past the paper's 90 m limit
    ("long-range-static", 15, "car", 60.0),  # cycled; the other site
    ("long-range-moving", 0, "car", 60.0),
    ("long-range-moving", 88, "person", LONG_RANGE_MOVING_DISTANCES_M[-1]),
    ("long-range-moving", 89, "stop sign", LONG_RANGE_MOVING_DISTANCES_M[-1]),
    ("long-range-moving", 3 * 27, "car", LONG_RANGE_MOVING_DISTANCES_M[27]),
])
def test_long_range_targets_sit_on_a_grid_that_reaches_the_span_ends(name, index, label,
                                                                      distance_m):
    scene = make_scene(name, seed=3, index=index)
    assert _target(scene).label == label
    # truth's distance is the mean of the object's surface samples, a few cm from the
    # placement point; the grids' steps are 2.5 and 8.7 m
    assert _distance_m(scene) == pytest.approx(distance_m, abs=0.25)


def test_long_range_grids_span_the_papers_ranges():
    static = np.array(LONG_RANGE_STATIC_DISTANCES_M)
    moving = np.array(LONG_RANGE_MOVING_DISTANCES_M)
    assert static[0] == 60.0 and len(static) % 2 == 1
    # the far end is a car centre; its near side (the depth scored, at least the centre
    # less the car's half size) must pass the paper's 90 m, to show where detection stops
    assert static[-1] - _target_extent_m("car") > 90.0
    # the moving grid reaches past the car's and sign's 305 / 298 m and stays in the IF band
    assert moving[0] == 60.0 and 305.0 < moving[-1] <= 0.88 * PRESETS["range-320m"].max_range_m
    assert len(moving) == 30 and np.all(np.diff(moving) > 0)


def test_long_range_moving_targets_move_and_clutter_is_stronger():
    """Every target moves; the strongest static clutter object is ~20 dB (or more) above
    the target in a typical scene. Not in every one: facades whose footprint would cross
    the line of sight are dropped, and a few scenes keep only poles and the rail car
    (seed 5: 5 of 90 below 15 dB), so the median and the fraction are tested."""
    excess_db = []
    for index in range(0, 90, 4):  # every class, 60-311 m
        scene = make_scene("long-range-moving", seed=5, index=index)
        target = _target(scene)
        truth = object_truth(scene, target)
        assert truth.moving and abs(truth.velocity_mps) > 0.5
        # the grid starts at 60 m; truth's distance (mean surface sample) is a few cm off
        assert 60.0 - 0.25 <= truth.extra["distance_m"] <= 321.0
        clutter_rcs = max(o.scatterers.rcs_m2.sum() for o in scene.objects
                          if not o.of_interest and o.label != "ground")
        excess_db.append(10 * np.log10(clutter_rcs / target.scatterers.rcs_m2.sum()))
    assert np.median(excess_db) > 20.0
    assert np.mean(np.array(excess_db) < 15.0) <= 0.2


@pytest.mark.parametrize(("seed", "index", "label", "distance_m"), [
    # paper-suite scenes that a 20-40 m facade beside the corridor used to hide
    (0, 40, None, None), (0, 70, None, None), (0, 77, None, None),
    (1, 0, "car", 100.0),
])
def test_long_range_moving_targets_are_in_line_of_sight(seed, index, label, distance_m):
    scene = make_scene("long-range-moving", seed=seed, index=index, label=label,
                       distance_m=distance_m)
    truth = object_truth(scene, _target(scene))
    assert truth.los and truth.extra["visible_fraction"] > 0.95


def test_radar_only_reflectivity_orientation_are_clutter_free():
    for name in ("radar-only", "reflectivity", "orientation"):
        scene = make_scene(name, seed=0)
        assert sorted(o.label for o in scene.objects if not o.of_interest) == ["ground"]
    yaws = {round(np.rad2deg(make_scene("orientation", seed=0, index=i).objects[0]
                             .primitives[0].normal[0]), 3) for i in range(7)}
    assert len(yaws) == len(ORIENTATION_SIGN_YAWS_DEG)
    labels = [_target(make_scene("orientation", seed=0, index=i)).label for i in range(15)]
    assert labels.count("car") == len(ORIENTATION_CAR_YAWS_DEG)


def test_camera_is_the_paper_rig():
    camera, extrinsics = scene_camera(make_scene("depth-los", seed=0))
    assert (camera.width, camera.height) == (1224, 1024)
    fov_deg = np.degrees(2 * np.arctan(camera.width / 2 / camera.K[0, 0]))
    assert 55 <= fov_deg <= 70
    np.testing.assert_allclose(extrinsics.rotation, [[1, 0, 0], [0, 0, 1], [0, -1, 0]])
    np.testing.assert_allclose(extrinsics.translation_m, [0, 0, 0.15])


def test_rcs_of_the_object_models_matches_literature_ranges():
    """Free-space RCS (the literature's figure): the builders alone, without the ground
    bounce that the scenes add (that is propagation, not the object's RCS)."""
    lam = PRESETS["range-60m"].wavelength_m
    base = np.array([0.0, 30.0, GROUND_Z_M])
    person = [make_person(1, base, yaw_rad=y, wavelength_m=lam,
                          rng=np.random.default_rng(s)).scatterers.total_rcs_dbsm
              for s, y in enumerate(np.linspace(0, 2 * np.pi, 4, endpoint=False))]
    assert all(-10.0 <= v <= 0.0 for v in person)
    car = [make_car(1, base, yaw_rad=y, wavelength_m=lam,
                    rng=np.random.default_rng(s)).scatterers.total_rcs_dbsm
           for s, y in enumerate(np.random.default_rng(3).uniform(0, 2 * np.pi, 8))]
    assert 0.0 <= np.median(car) <= 20.0


def test_a_walkers_limbs_swing_through_the_gait_cycle():
    """Legs +-0.8, arms -+0.5, torso +0.14 (twice a cycle) of the walking velocity about
    the body's uniform motion, at Boulic's gait rate (0.95 Hz at 1.4 m/s, 1.75 m); the
    sway returns every cycle and the ground images carry it; a standing person has none."""
    lam = PRESETS["range-320m"].wavelength_m
    velocity = np.array([0.0, -1.4, 0.0])
    rate = gait_rate_rad_per_s(1.4, hip_height_m=0.49 * 1.75)
    assert 2 * np.pi * 0.94 < rate < 2 * np.pi * 0.96
    person = make_person(1, np.array([2.0, 150.0, GROUND_Z_M]), velocity_mps=velocity,
                         wavelength_m=lam, rng=np.random.default_rng(0), gait_phase=0.25)
    scatterers = person.scatterers
    assert scatterers.sways.all()
    factors = scatterers.velocities_at([0.0])[:, 0, 1] / velocity[1]
    # at a quarter cycle: legs at 1.8 and 0.2, arms at 0.5 and 1.5, torso at 1 + 0.14 sin(pi)
    np.testing.assert_allclose(sorted(set(np.round(factors, 6))), [0.2, 0.5, 1.0, 1.5, 1.8],
                               atol=1e-6)
    period_s = 2 * np.pi / rate
    times = np.array([0.0, 0.37, period_s, 3 * period_s])
    shift = scatterers.positions_at(times) - scatterers.positions_m[:, None]
    np.testing.assert_allclose(shift[:, 2:], np.broadcast_to(velocity * times[2:, None],
                                                             shift[:, 2:].shape), atol=1e-9)
    legs = np.isclose(factors, 1.8)
    assert np.abs(shift[legs, 1] - velocity * 0.37).max() > 0.1  # a leg is off its mean path
    assert np.ptp(scatterers.velocities_at(np.linspace(0, period_s, 50))[legs, :, 1]) > 2.0
    bounced = with_ground_bounce(make_person, 1, np.array([2.0, 150.0, GROUND_Z_M]),
                                 ground_z_m=GROUND_Z_M, velocity_mps=velocity,
                                 wavelength_m=lam, rng=np.random.default_rng(0),
                                 gait_phase=0.25)
    assert bounced.scatterers.sways.all()
    standing = make_person(1, np.array([2.0, 50.0, GROUND_Z_M]), wavelength_m=lam,
                           rng=np.random.default_rng(0))
    assert not standing.scatterers.moves.any()


def test_scene_objects_carry_their_ground_bounce():
    """Targets and clutter get the 4-path ground bounce (up to 2 extra entries per
    centre: image point and merged mixed point); the direct centres stay as built."""
    scene = make_scene("reflectivity", seed=2, label="car", distance_m=30.0, yaw_rad=0.4)
    target = _target(scene)
    lam = scene_config(scene).wavelength_m
    alone = make_car(1, np.array([0.0, 30.0, GROUND_Z_M]), yaw_rad=0.4, wavelength_m=lam,
                     rng=np.random.default_rng(0))
    assert len(target.scatterers) > 2 * len(alone.scatterers)
    np.testing.assert_allclose(target.scatterers.positions_m[:len(alone.scatterers)],
                               alone.scatterers.positions_m)
    below = target.scatterers.positions_m[:, 2] < GROUND_Z_M
    assert below.any()  # image points under the ground
    assert not (alone.scatterers.positions_m[:, 2] < GROUND_Z_M).any()
    clutter = make_scene("depth-los", seed=4, index=0)
    for obj in clutter.objects:
        if obj.label == "ground":
            assert not (obj.scatterers.positions_m[:, 2] < GROUND_Z_M).any()
        else:  # every object standing on the asphalt has its ground images
            assert (obj.scatterers.positions_m[:, 2] < GROUND_Z_M - 1e-6).any(), obj.label


def test_moving_truth_is_advanced_to_the_requested_time():
    scene = make_scene("long-range-moving", seed=1, index=0)
    target = _target(scene)
    at_start = object_truth(scene, target)
    later = object_truth(scene, target, time_s=0.123)
    assert later.depth_m - at_start.depth_m == pytest.approx(0.123 * at_start.velocity_mps)
    assert later.extra["time_s"] == 0.123
