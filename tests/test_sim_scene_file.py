"""Scene files (``metamoran simulate --scene``): reading, checking, building, simulating."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from metamoran.cli.main import main
from metamoran.errors import InputError
from metamoran.fusion.pipeline import run_pipeline
from metamoran.io.capture import load_capture
from metamoran.sim.bundle import object_truth, simulate_capture
from metamoran.sim.scenarios import _SceneBuilder
from metamoran.sim.scene_file import read_scene_file, scene_file_warnings, scene_from_spec

DOCS_SCENES = Path(__file__).resolve().parents[1] / "docs" / "scenes"


def _write(tmp_path: Path, doc: object, name: str = "scene.json") -> Path:
    path = tmp_path / name
    path.write_text(json.dumps(doc) if not isinstance(doc, str) else doc)
    return path


def _scene(*objects, **top) -> dict:
    return {"scene_format_version": 1, "objects": list(objects), **top}


CAR = {"kind": "car", "position_m": [0.0, 12.0]}


@pytest.mark.parametrize(("doc", "key", "expected", "found"), [
    ({"objects": [CAR]}, "scene_format_version", "present", "missing"),
    (_scene(dict(CAR, speed=3)), "objects[0].speed", "one of the keys kind,", "unknown key"),
    (_scene({"kind": "car", "position_m": [0, 5], "range_m": 5, "azimuth_deg": 0}),
     "objects[0] position", "position_m, or range_m with azimuth_deg", "both"),
    (_scene({"kind": "car"}), "objects[0] position", "position_m", "neither"),
    (_scene({"kind": "car", "range_m": 9.0}), "objects[0] position", "azimuth_deg",
     "only range_m"),
    (_scene({"kind": "person", "position_m": [1.0, -2.0]}), "objects[0].position_m",
     "in front of the radar", "y = -2 m"),
    (_scene(dict(CAR, end_m=[1, 20])), "objects[0].end_m", "only on a fence or wall", "car"),
    (_scene({"kind": "fence", "position_m": [5, 5]}), "objects[0].end_m",
     "present for a fence", "missing"),
    (_scene({"kind": "cart", "position_m": [0, 5], "velocity_mps": [0, 1]}),
     "objects[0].velocity_mps", "only on a car, person or stop sign", "cart"),
    (_scene({"kind": "tree", "position_m": [0, 5], "yaw_deg": 30}), "objects[0].yaw_deg",
     "no yaw on a tree", "30"),
    (_scene({"kind": "lamp post", "position_m": [0, 5], "of_interest": True}),
     "objects[0].of_interest", "only on a car, person or stop sign", "lamp post"),
    (_scene({"kind": "person", "position_m": [0, 5], "width_m": 2}), "objects[0].width_m",
     "a size key of a person (height_m)", "width_m"),
    (_scene(CAR, preset="range-90m"), "preset", '"range-20m"', 'range-90m'),
    (_scene({"kind": "car", "position_m": [0, "far"]}), "objects[0].position_m[1]",
     "number", 'far'),
    (_scene(CAR, name="../escape"), "name", "pattern", '../escape'),
    (_scene(), "objects", ">= 1 items", "0 items"),
])
def test_a_bad_scene_file_is_one_line_naming_the_file_and_the_key(
        tmp_path, doc, key, expected, found):
    path = _write(tmp_path, doc)
    with pytest.raises(InputError) as info:
        read_scene_file(path)
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith(f"{path}: {key} (expected ")
    assert expected in message and found in message


def test_unreadable_scene_files_name_the_file(tmp_path):
    with pytest.raises(InputError, match=r"missing\.json: scene file \(expected a file, "
                                         r"found missing\)"):
        read_scene_file(tmp_path / "missing.json")
    with pytest.raises(InputError, match=r"bad\.json: JSON \(expected valid JSON"):
        read_scene_file(_write(tmp_path, "{not json", "bad.json"))


def test_positions_yaw_and_the_preset_are_read_as_documented(tmp_path):
    spec = read_scene_file(_write(tmp_path, _scene(
        {"kind": "person", "range_m": 20.0, "azimuth_deg": 30.0, "velocity_mps": [1.0, 1.0]},
        {"kind": "car", "position_m": [-2.0, 30.0], "of_interest": False},
        {"kind": "wall", "position_m": [8.0, 5.0], "end_m": [8.0, 80.0]},
    ), "my scene.json"))
    person, car, wall = spec.objects
    assert person.position_m == pytest.approx((10.0, 20.0 * np.cos(np.radians(30.0))))
    assert person.yaw_rad == pytest.approx(np.pi / 4)  # heads where it walks
    assert person.of_interest and not car.of_interest and not wall.of_interest
    assert car.yaw_rad == 0.0 and wall.end_m == (8.0, 80.0)
    # the person (20 m + 0.3 m, moving: +1 m) decides, not the parked car or the wall
    assert spec.preset == "range-60m" and spec.site == "open" and spec.camera
    assert spec.name == "my-scene"  # the stem made folder-safe
    far = read_scene_file(_write(tmp_path, _scene(
        {"kind": "car", "range_m": 250.0, "azimuth_deg": 0.0, "velocity_mps": [0, -10]})))
    assert far.preset == "range-320m"
    fixed = read_scene_file(_write(tmp_path, _scene(CAR, preset="range-120m", name="x")))
    assert fixed.preset == "range-120m" and fixed.name == "x"


def test_the_scene_holds_the_objects_in_file_order_then_the_site_clear_of_each_target(
        tmp_path):
    targets = [{"kind": "car", "position_m": [-6.0, 30.0], "yaw_deg": 90},
               {"kind": "person", "position_m": [5.0, 18.0]},
               {"kind": "stop sign", "range_m": 40.0, "azimuth_deg": 20.0}]
    spec = read_scene_file(_write(tmp_path, _scene(
        *targets, {"kind": "cart", "position_m": [0.0, 8.0]}, site="parking-lot")))
    scene = scene_from_spec(spec, seed=4)
    labels = [o.label for o in scene.objects]
    assert labels[:4] == ["car", "person", "stop sign", "cart"]
    assert [o.instance_id for o in scene.objects[:4]] == [1, 2, 3, 4]
    assert [o.of_interest for o in scene.objects[:4]] == [True, True, True, False]
    assert labels[-1] == "ground" and len(scene.objects) > 10  # the site's clutter
    assert scene.meta["target_id"] == 1 and scene.meta["preset"] == "range-60m"
    # every target stays in line of sight among the site's clutter
    assert all(object_truth(scene, o).los for o in scene.objects[:3])
    again = scene_from_spec(spec, seed=4)
    assert [o.label for o in again.objects] == labels
    first = scene.objects[0].scatterers
    assert np.array_equal(again.objects[0].scatterers.sqrt_rcs_m, first.sqrt_rcs_m)
    other = scene_from_spec(spec, seed=4, index=1)
    assert not np.array_equal(other.objects[0].scatterers.sqrt_rcs_m, first.sqrt_rcs_m)


def test_one_target_is_kept_clear_exactly_as_before():
    """The builder's (N, 2) form with one row is its single-target form."""
    rng_one, rng_two = np.random.default_rng(0), np.random.default_rng(0)
    one = _SceneBuilder(0.004, rng_one, np.array([6.0, 30.0]))
    two = _SceneBuilder(0.004, rng_two, np.array([[6.0, 30.0]]))
    for xy in rng_one.uniform(-20, 40, (200, 2)):
        assert one.clear_of_target(xy, 1.5) == two.clear_of_target(xy, 1.5)
    for x in (-12.0, 3.0, 7.0, 15.0):
        assert one.lateral_beyond_target(x) == two.lateral_beyond_target(x)
    both = _SceneBuilder(0.004, rng_two, np.array([[6.0, 30.0], [10.0, 20.0]]))
    assert both.lateral_beyond_target(7.0) == 13.0  # beyond the farther-out target
    assert not both.clear_of_target((5.0, 10.0), 0.5)  # on the second one's line


def test_a_scene_file_bundle_is_ranged_by_the_pipeline(tmp_path):
    spec = read_scene_file(_write(tmp_path, _scene(
        {"kind": "car", "position_m": [-2.5, 12.0], "yaw_deg": 90},
        {"kind": "person", "position_m": [3.0, 8.0], "velocity_mps": [0.0, 1.2]},
        name="pair")))
    bundle = simulate_capture(spec, tmp_path / "pair_0_0", seed=0, n_frames=2)
    capture = load_capture(bundle)
    assert capture.config.max_range_m == pytest.approx(21.41, abs=0.01)  # range-20m
    truth = {t.id: t for t in capture.truth}
    assert sorted((t.label, t.moving) for t in truth.values()) == [
        ("car", False), ("person", True)]
    assert truth[2].velocity_mps == pytest.approx(1.2 * 8.0 / np.hypot(3.0, 8.0), abs=0.05)
    result = run_pipeline(capture)
    ranged = {o.id: o for o in result.objects}
    assert ranged[1].status == "ok"
    assert abs(ranged[1].depth_m - truth[1].depth_m) < 0.3
    assert any(abs(m["range_m"] - truth[2].depth_m) < 1.0 for m in result.moving)


def test_the_documented_example_scenes_read_and_build():
    files = sorted(DOCS_SCENES.glob("*.json"))
    assert len(files) >= 2
    for path in files:
        spec = read_scene_file(path)
        scene = scene_from_spec(spec, seed=0)
        assert spec.name == json.loads(path.read_text())["name"]
        assert sum(o.of_interest for o in scene.objects) >= 1


def test_cli_simulates_a_scene_file_and_refuses_both_or_neither(tmp_path, capsys):
    path = _write(tmp_path, _scene({"kind": "stop sign", "position_m": [0.0, 18.6]},
                                   name="sign", camera=False, preset="range-20m"))
    out = tmp_path / "out"
    assert main(["simulate", "--scene", str(path), "--out", str(out), "--seed", "2"]) == 0
    bundle = out / "sign_2_0"
    captured = capsys.readouterr()
    assert captured.out.strip() == str(bundle)
    assert captured.err == (f"metamoran simulate: warning: {path}: objects[0] (stop sign): "
                            "19.0 m away, beyond range-20m's usable 18.8 m; the IF filter "
                            "attenuates its return\n")
    capture = load_capture(bundle)
    assert capture.image is None and capture.truth[0].label == "stop sign"
    assert main(["simulate", "--out", str(out)]) == 2
    assert "give a SCENARIO or --scene FILE" in capsys.readouterr().err
    assert main(["simulate", "radar-only", "--scene", str(path), "--out", str(out)]) == 2
    assert "not both" in capsys.readouterr().err
    bad = _write(tmp_path, _scene({"kind": "fence", "position_m": [1, 2]}), "bad.json")
    assert main(["simulate", "--scene", str(bad), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert err.startswith(f"metamoran: error: {bad}: objects[0].end_m (expected present")


def test_objects_standing_on_each_other_are_refused(tmp_path):
    path = _write(tmp_path, _scene(
        {"kind": "car", "position_m": [0.0, 12.0], "yaw_deg": 90},
        {"kind": "person", "position_m": [1.0, 14.0]},  # beside the car, 0.95 m clear
        {"kind": "person", "position_m": [2.0, 12.4]},  # on its bonnet (length along x)
    ))
    with pytest.raises(InputError) as info:
        read_scene_file(path)
    assert str(info.value) == (f"{path}: objects[2] (person) (expected a footprint clear of "
                               "the other objects', found it overlaps objects[0] (car))")
    # a building extends behind its front face: a tree 3 m behind the face stands in it
    with pytest.raises(InputError, match=r"objects\[1\] \(tree\).*objects\[0\] \(building\)"):
        read_scene_file(_write(tmp_path, _scene(
            {"kind": "building", "position_m": [0.0, 40.0]},
            {"kind": "tree", "position_m": [0.0, 43.0]})))
    read_scene_file(_write(tmp_path, _scene(  # in front of the face it is fine
        {"kind": "building", "position_m": [0.0, 40.0]},
        {"kind": "tree", "position_m": [0.0, 39.0]})))


def test_the_site_keeps_off_placed_footprints():
    from metamoran.sim.scene_file import PlacedObject, footprint_m

    wall = footprint_m(PlacedObject("wall", (-9.0, 5.0), end_m=(-9.0, 60.0)))
    assert wall[:, 0].min() == pytest.approx(-9.15) and wall[:, 1].max() == pytest.approx(60)
    builder = _SceneBuilder(0.004, np.random.default_rng(0), None, footprints_m=(wall,))
    assert not builder.clear_of_target((-8.0, 30.0), 1.0)  # 0.85 m from the wall
    assert builder.clear_of_target((-7.0, 30.0), 1.0)
    assert not builder.clear_of_target((-9.0, 61.0), 1.5)  # past its end, 1 m away
    assert builder.lateral_beyond_target(-8.0) == pytest.approx(-12.15)  # beyond it
    assert builder.lateral_beyond_target(6.0) == 6.0  # the other side is free


def test_warnings_name_what_the_capture_cannot_show(tmp_path):
    doc = _scene({"kind": "car", "range_m": 20.0, "azimuth_deg": 45.0},
                 {"kind": "car", "range_m": 10.0, "azimuth_deg": 30.0},  # partly in view
                 {"kind": "person", "range_m": 58.0, "azimuth_deg": 0.0},
                 {"kind": "building", "range_m": 75.0, "azimuth_deg": 5.0},  # clutter
                 preset="range-60m")
    spec = read_scene_file(_write(tmp_path, doc))
    assert scene_file_warnings(spec) == (
        "objects[0] (car): outside the camera's field of view; the radar sees it, the "
        "camera does not",
        "objects[2] (person): 58.3 m away, beyond range-60m's usable 52.3 m; the IF "
        "filter attenuates its return")
    # the rig's barrel distortion (sim.camera.project_points, as the render uses it)
    # brings a trunk 5 m away at 32.5 deg into the image, beyond the undistorted 30 deg
    edge = read_scene_file(_write(tmp_path, _scene(
        {"kind": "tree", "range_m": 5.0, "azimuth_deg": 32.5},
        {"kind": "person", "position_m": [0.0, 5.0]})))
    assert scene_file_warnings(edge) == ()
    blind = read_scene_file(_write(tmp_path, dict(doc, camera=False, preset="range-120m")))
    assert scene_file_warnings(blind) == ()  # no camera to miss it; in range now
    for path in DOCS_SCENES.glob("*.json"):
        assert scene_file_warnings(read_scene_file(path)) == ()
