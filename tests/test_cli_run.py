"""``metamoran run``: result.json exactly per CAPTURE_FORMAT, figures, one-line errors."""

from __future__ import annotations

import json
import os

import numpy as np
import pytest

from fixtures.fusion_scenes import SceneSpec, fixture_config, make_scene, person_box, write_scene
from metamoran.cli.main import main
from metamoran.io.capture import load_schema


@pytest.fixture(scope="module")
def bundle(tmp_path_factory):
    spec = SceneSpec("cli", (person_box(1, 12.0, -3.0),), mono_scale=1.2, seed=9)
    capture = make_scene(spec, config=fixture_config(n_samples=256))
    return write_scene(capture, tmp_path_factory.mktemp("cap") / "bundle"), capture


@pytest.mark.slow
def test_run_writes_contract_result_and_figures(bundle, tmp_path, capsys):
    path, capture = bundle
    out = tmp_path / "run"
    assert main(["run", str(path), "--out", str(out), "--no-weak-bounds"]) == 0
    doc = json.loads((out / "result.json").read_text())
    import jsonschema

    jsonschema.validate(doc, load_schema("result"))
    assert doc["format"] == "metamoran.result" and doc["version"] == 1
    assert doc["mode"] == "fusion" and isinstance(doc["moving"], list)
    (obj,) = doc["objects"]
    assert set(obj) >= {"id", "label", "status", "depth_m", "azimuth_deg", "confidence",
                        "depth_image", "baselines"}
    assert obj["status"] == "ok" and obj["label"] == "person"
    assert abs(obj["depth_m"] - capture.truth[0].depth_m) < 0.3
    assert set(obj["baselines"]) == {"naive_fusion_depth_m", "monocular_depth_m"}
    points = np.array(obj["depth_image"]["points_m"])
    assert points.shape[1] == 3 and len(points) > 10
    assert doc["timing_s"]["total"] > 0
    for name in ("heatmap.png", "matched_filter.png", "depth_image.png", "labels.png"):
        assert (out / name).stat().st_size > 1000
    assert "metamoran run:" in capsys.readouterr().err  # progress on stderr


def test_malformed_capture_is_one_line_error(tmp_path, capsys):
    bad = tmp_path / "bad"
    bad.mkdir()
    (bad / "capture.json").write_text("{not json")
    assert main(["run", str(bad), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "capture.json" in err
    assert not (tmp_path / "out").exists()


def test_bad_objects_option(bundle, tmp_path, capsys):
    path, _ = bundle
    assert main(["run", str(path), "--out", str(tmp_path / "o"), "--objects", "x"]) == 2
    assert "--objects" in capsys.readouterr().err


def _result_of(path, out, *extra):
    assert main(["run", str(path), "--out", str(out), "--no-figures", *extra]) == 0
    return json.loads((out / "result.json").read_text())


def test_radar_only_flag_forces_radar_only_mode(bundle, tmp_path, capsys):
    path, _ = bundle
    doc = _result_of(path, tmp_path / "ro", "--radar-only")
    assert doc["mode"] == "radar_only"
    assert all(o["label"] in ("car", "person/sign") for o in doc["objects"])
    assert "radar-only mode: requested" in capsys.readouterr().err


def test_night_frame_with_empty_segmentation_enters_radar_only_mode(bundle, tmp_path, capsys):
    import shutil

    from PIL import Image

    from metamoran.io.segmentation import write_segmentation
    from metamoran.types import Segmentation

    path, _ = bundle
    night = tmp_path / "night"
    shutil.copytree(path, night)
    manifest = json.loads((night / "capture.json").read_text())
    image = np.asarray(Image.open(night / manifest["camera"]["image"]).convert("RGB"))
    Image.fromarray(np.zeros_like(image)).save(night / manifest["camera"]["image"])
    write_segmentation(night / manifest["segmentation"], Segmentation(()))  # found nothing
    doc = _result_of(night, tmp_path / "out")
    assert doc["mode"] == "radar_only"
    assert "radar-only mode: dark frame" in capsys.readouterr().err


def test_given_segmentation_is_trusted_on_a_dark_frame(bundle, tmp_path):
    path, _ = bundle  # the fixture's frame is nearly black, its segmentation holds a person
    doc = _result_of(path, tmp_path / "out")
    assert doc["mode"] == "fusion"


def test_run_into_the_capture_folder_keeps_the_capture(bundle, tmp_path):
    import shutil

    path, _ = bundle
    own = tmp_path / "capture"
    shutil.copytree(path, own)
    before = sorted(p.relative_to(own) for p in own.rglob("*"))
    (own / "labels.png").write_text("an earlier run's figure")  # owned by run: replaced
    doc = _result_of(own, own, "--objects", "1")
    assert doc["objects"][0]["id"] == 1
    after = sorted(p.relative_to(own) for p in own.rglob("*"))
    assert set(before) <= set(after) and "result.json" in {p.name for p in after}
    assert not (own / "labels.png").exists()  # --no-figures: no stale figure left
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]


def test_unknown_object_id_is_a_one_line_error_before_any_output(bundle, tmp_path, capsys):
    path, _ = bundle
    assert main(["run", str(path), "--out", str(tmp_path / "o"), "--objects", "1,999"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1].startswith("metamoran: error: --objects (expected instance ids")
    assert err[-1].endswith("found 999)") and not (tmp_path / "o").exists()


def test_moving_frames_the_capture_lacks_is_a_one_line_error_before_any_output(
        bundle, tmp_path, capsys):
    path, _ = bundle  # frames 0 and 1, radar.frame 1
    assert main(["run", str(path), "--out", str(tmp_path / "o"), "--moving-frames", "2"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"metamoran: error: {path}: radar frames")
    assert err[0].endswith("(expected frames 1..2 (2 from the processed frame, 1), "
                           "found frames 0..1)")
    assert not (tmp_path / "o").exists()


def test_output_path_through_a_file_fails_before_the_pipeline(bundle, tmp_path, capsys):
    path, _ = bundle
    (tmp_path / "afile").write_text("x")
    assert main(["run", str(path), "--out", str(tmp_path / "afile" / "sub")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "afile is a file" in err[0]  # no progress line: no work


def test_usage_errors_are_one_line(tmp_path, capsys):
    assert main(["run", str(tmp_path / "missing"), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("metamoran: error: Invalid value for")
    assert "(see metamoran run --help)" in err[0]


def test_sigterm_while_writing_removes_the_temporary_output(bundle, tmp_path, monkeypatch,
                                                             capsys):
    import os
    import signal

    import metamoran.fusion.result as result_module

    path, _ = bundle
    out = tmp_path / "o"
    out.mkdir()
    (out / "result.json").write_text("previous")

    def killed(*args, **kwargs):
        os.kill(os.getpid(), signal.SIGTERM)

    monkeypatch.setattr(result_module, "write_result", killed)
    before = signal.getsignal(signal.SIGTERM)
    status = main(["run", str(path), "--out", str(out), "--no-figures", "--objects", "1"])
    assert status == 128 + signal.SIGTERM
    assert capsys.readouterr().err.splitlines()[-1] == "metamoran: terminated"
    assert (out / "result.json").read_text() == "previous"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["o"]
    assert signal.getsignal(signal.SIGTERM) is before


def test_a_broken_truth_file_does_not_stop_a_run(bundle, tmp_path, capsys):
    import shutil

    path, _ = bundle
    own = tmp_path / "capture"
    shutil.copytree(path, own)
    (own / "truth.json").write_text("{not json")
    doc = _result_of(own, tmp_path / "o", "--objects", "1")
    assert doc["objects"][0]["status"] == "ok"
    assert "ground truth ignored: " in capsys.readouterr().err


def _without_timing(path):
    doc = json.loads(path.read_text())
    doc.pop("timing_s")
    return doc


@pytest.fixture(scope="module")
def several(bundle, tmp_path_factory):
    """Two copies of the fixture bundle and a broken capture, and one plain run's result."""
    import shutil

    path, _ = bundle
    root = tmp_path_factory.mktemp("several")
    for name in ("north", "south"):
        shutil.copytree(path, root / name)
    (root / "broken").mkdir()
    (root / "broken" / "capture.json").write_text("{not json")
    single = root / "single"
    assert main(["run", str(path), "--out", str(single), "--no-figures", "--objects", "1"]) == 0
    return root, _without_timing(single / "result.json")


def _run_north_broken_south(several, out, capsys, *, workers=None, scheduler=None):
    """Run the batch north, broken, south: exit 2, the two good results as the plain
    run's; what it printed."""
    root, single = several
    captures = [str(root / name) for name in ("north", "broken", "south")]
    where = (["--workers", str(workers)] if workers is not None else
             ["--scheduler", scheduler])
    assert main(["run", *captures, "--out", str(out), "--no-figures", "--objects", "1",
                 *where]) == 2
    assert sorted(p.name for p in out.iterdir()) == ["north", "south"]
    for name in ("north", "south"):
        assert _without_timing(out / name / "result.json") == single
    return capsys.readouterr()


def test_several_captures_each_get_a_folder_and_a_bad_one_stops_only_itself(
        several, tmp_path, capsys):
    root, _ = several
    out = tmp_path / "out"
    captured = _run_north_broken_south(several, out, capsys, workers=1)
    err = captured.err.strip().splitlines()
    assert err[0].startswith(f"{root / 'broken'}: error: ") and "capture.json" in err[0]
    assert err[1] == (f"metamoran run: 3 captures: 2 run, 1 failed ({root / 'broken'})")
    assert len(err) == 2
    assert f"{root / 'north'}: {out / 'north' / 'result.json'} (" in captured.out
    assert f"{root / 'south'}: 1 person: ok" in captured.out


def test_captures_with_one_folder_name_are_refused_before_any_work(bundle, tmp_path, capsys):
    import shutil

    path, _ = bundle
    for parent in ("day1", "day2"):
        shutil.copytree(path, tmp_path / parent / "cap")
    out = tmp_path / "out"
    first, second = tmp_path / "day1" / "cap", tmp_path / "day2" / "cap"
    assert main(["run", str(first), str(second), f"{first}/", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["metamoran: error: captures (expected distinct folder names (each names "
                   f"its output subfolder), found cap: {first}, {second})"]
    assert not out.exists()
    # one folder given twice is one capture: run as a single capture, into OUT itself
    assert main(["run", str(first), f"{first}/", "--out", str(out), "--no-figures",
                 "--objects", "1"]) == 0
    assert (out / "result.json").is_file()


@pytest.mark.slow
def test_several_captures_on_dask_workers_give_the_same_results(several, tmp_path, capsys):
    root, _ = several
    captured = _run_north_broken_south(several, tmp_path / "out", capsys, workers=2)
    err = captured.err.strip().splitlines()
    assert [line.split(": error: ")[0] for line in err[:-1]] == [str(root / "broken")]
    assert err[-1] == (f"metamoran run: 3 captures: 2 run, 1 failed ({root / 'broken'})")


@pytest.mark.filterwarnings(r"ignore:Port \d+ is already in use:UserWarning")  # as dask_client
def test_several_captures_on_a_running_scheduler_give_the_same_results(several, tmp_path,
                                                                      capsys):
    from dask.distributed import LocalCluster

    root, _ = several
    with LocalCluster(n_workers=1, threads_per_worker=2, processes=False,
                      dashboard_address=None) as cluster:
        captured = _run_north_broken_south(several, tmp_path / "out", capsys,
                                           scheduler=cluster.scheduler_address)
    err = captured.err.strip().splitlines()
    assert [line.split(": error: ")[0] for line in err[:-1]] == [str(root / "broken")]
    assert err[-1] == (f"metamoran run: 3 captures: 2 run, 1 failed ({root / 'broken'})")


def test_workers_with_a_scheduler_and_a_malformed_scheduler_are_one_line_errors(
        several, tmp_path, capsys):
    root, _ = several
    captures = [str(root / "north"), str(root / "south")]
    out = tmp_path / "out"
    assert main(["run", *captures, "--out", str(out), "--workers", "2",
                 "--scheduler", "tcp://127.0.0.1:1"]) == 2
    assert capsys.readouterr().err.strip() == (
        "metamoran: error: --workers and --scheduler exclude each other (--workers sizes "
        "the local Dask cluster that --scheduler replaces) (see metamoran run --help)")
    assert main(["run", *captures, "--out", str(out), "--scheduler", "nowhere"]) == 2
    assert capsys.readouterr().err.strip().splitlines()[-1] == (
        "metamoran: error: scheduler address (expected a running Dask scheduler at "
        "tcp://host:port, found nowhere: missing port number in address 'nowhere')")


def test_frame_option_picks_the_processed_frame(bundle, several, tmp_path, capsys):
    path, _ = bundle  # frames 0 and 1 hold the same cube, radar.frame is 1
    _, single = several
    doc = _result_of(path, tmp_path / "f0", "--objects", "1", "--frame", "0")
    doc.pop("timing_s")
    assert doc == single
    import shutil

    silent = tmp_path / "silent"  # frame 0 recorded nothing
    shutil.copytree(path, silent)
    cube = np.load(silent / "adc.npy")
    cube[0] = 0
    np.save(silent / "adc.npy", cube)
    assert _result_of(silent, tmp_path / "s1", "--objects", "1")["objects"] == single["objects"]
    (obj,) = _result_of(silent, tmp_path / "s0", "--objects", "1", "--frame", "0")["objects"]
    assert obj["status"] != "ok"
    capsys.readouterr()
    assert main(["run", str(path), "--out", str(tmp_path / "f2"), "--frame", "2"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1] == (f"metamoran: error: {path}: --frame (expected 0..1 (the recorded "
                       "frames), found 2)")
    assert not (tmp_path / "f2").exists()


def test_a_capture_that_breaks_the_pipeline_does_not_stop_the_batch(several, tmp_path,
                                                                     capsys, monkeypatch):
    import metamoran.fusion.pipeline as pipeline

    root, single = several
    real = pipeline.run_pipeline

    def breaks_on_north(capture, **kwargs):
        if capture.root.name == "north":
            raise RuntimeError("boom")
        return real(capture, **kwargs)

    monkeypatch.setattr(pipeline, "run_pipeline", breaks_on_north)
    out = tmp_path / "out"
    assert main(["run", str(root / "north"), str(root / "south"), "--out", str(out),
                 "--no-figures", "--objects", "1", "--workers", "1"]) == 2
    assert _without_timing(out / "south" / "result.json") == single
    assert not (out / "north").exists()
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"{root / 'north'}: error: RuntimeError: boom",
                   f"metamoran run: 2 captures: 1 run, 1 failed ({root / 'north'})"]


def _identity(path):
    stat = path.stat()
    return stat.st_ino, stat.st_mtime_ns


def test_resume_skips_what_is_up_to_date_and_reruns_what_changed(bundle, tmp_path, capsys):
    import shutil

    path, _ = bundle
    capture = tmp_path / "cap"
    shutil.copytree(path, capture)
    out = tmp_path / "out"
    args = ["run", str(capture), "--out", str(out), "--no-figures", "--objects", "1"]
    assert main(args) == 0
    record = json.loads((out / "run.json").read_text())
    assert record["format"] == "metamoran.run_record" and "resume" not in record["options"]
    assert record["options"]["object_ids"] == [1] and record["n_files"] >= 4
    written = _identity(out / "result.json")
    capsys.readouterr()

    assert main([*args, "--resume"]) == 0  # nothing changed: nothing rewritten
    assert capsys.readouterr().out == f"{out / 'result.json'} (up to date: --resume)\n"
    assert _identity(out / "result.json") == written
    assert main([*args, "--frame", "1", "--resume"]) == 0  # radar.frame: the same run
    assert capsys.readouterr().out == f"{out / 'result.json'} (up to date: --resume)\n"

    assert main(args) == 0  # without --resume the run is redone
    assert _identity(out / "result.json") != written
    written = _identity(out / "result.json")
    assert main([*args, "--frame", "0", "--resume"]) == 0  # another option
    assert _identity(out / "result.json") != written
    assert main([*args, "--frame", "0", "--resume"]) == 0
    written = _identity(out / "result.json")
    assert main([*args, "--frame", "0", "--resume"]) == 0
    assert _identity(out / "result.json") == written
    capsys.readouterr()
    stat = (capture / "capture.json").stat()  # a capture file touched
    os.utime(capture / "capture.json", ns=(stat.st_atime_ns, stat.st_mtime_ns + 10**9))
    assert main([*args, "--frame", "0", "--resume"]) == 0
    assert _identity(out / "result.json") != written
    assert "up to date" not in capsys.readouterr().out


def test_resume_in_a_batch_runs_only_the_captures_not_done(several, tmp_path, capsys):
    root, single = several
    out = tmp_path / "out"
    args = ["run", str(root / "north"), str(root / "south"), "--out", str(out),
            "--no-figures", "--objects", "1", "--workers", "1", "--resume"]
    assert main(args) == 0
    north = _identity(out / "north" / "result.json")
    (out / "south" / "run.json").unlink()  # as if south had been cut off
    capsys.readouterr()
    assert main(args) == 0
    captured = capsys.readouterr()
    assert captured.err.splitlines()[-1] == (
        "metamoran run: 2 captures: 1 run, 1 up to date (--resume), 0 failed")
    lines = captured.out.splitlines()
    assert lines[0] == f"{root / 'north'}: {out / 'north' / 'result.json'} (up to date: --resume)"
    assert lines[1].startswith(f"{root / 'south'}: 1 person: ok")
    assert _identity(out / "north" / "result.json") == north
    assert _without_timing(out / "south" / "result.json") == single
    assert (out / "south" / "run.json").is_file()


def test_resume_check_that_cannot_read_the_capture_leaves_it_to_the_run(bundle, tmp_path,
                                                                       monkeypatch):
    from metamoran.runs import RunSettings, code_version, record

    path, _ = bundle
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out), "--no-figures", "--objects", "1"]) == 0
    settings = RunSettings(object_ids=(1,), figures=False, resume=True)
    code = code_version()
    assert record.is_up_to_date(path, out, settings, code)

    def unreadable(*args, **kwargs):
        raise PermissionError(13, "Permission denied", str(path / "adc.npy"))

    monkeypatch.setattr(record, "run_record_of", unreadable)
    assert not record.is_up_to_date(path, out, settings, code)


def test_resume_with_the_batch_output_inside_one_of_its_captures(several, tmp_path,
                                                                  capsys):
    import shutil

    root, _ = several
    north, south = tmp_path / "north", tmp_path / "south"
    shutil.copytree(root / "north", north)
    shutil.copytree(root / "south", south)
    out = north / "results"  # south's result lands inside the north capture
    args = ["run", str(north), str(south), "--out", str(out), "--no-figures",
            "--objects", "1", "--workers", "1", "--resume"]
    assert main(args) == 0
    capsys.readouterr()
    assert main(args) == 0
    assert capsys.readouterr().err.splitlines()[-1] == (
        "metamoran run: 2 captures: 0 run, 2 up to date (--resume), 0 failed")
    (out / "south" / "result.json").write_text('{"cut')  # spoilt: run again
    assert main(args) == 0
    assert capsys.readouterr().err.splitlines()[-1] == (
        "metamoran run: 2 captures: 1 run, 1 up to date (--resume), 0 failed")
    assert json.loads((out / "south" / "result.json").read_text())["objects"]


def test_the_pipeline_runs_with_one_blas_thread_as_on_the_workers(bundle, tmp_path,
                                                                   monkeypatch):
    import metamoran.fusion.pipeline as pipeline

    threadpoolctl = pytest.importorskip("threadpoolctl")
    path, _ = bundle
    real, seen = pipeline.run_pipeline, []

    def counting(capture, **kwargs):
        seen.append([pool["num_threads"] for pool in threadpoolctl.threadpool_info()])
        return real(capture, **kwargs)

    monkeypatch.setattr(pipeline, "run_pipeline", counting)
    assert main(["run", str(path), "--out", str(tmp_path / "o"), "--no-figures",
                 "--objects", "1"]) == 0
    assert seen and seen[0] and all(n == 1 for n in seen[0])  # numpy's BLAS at least


def test_the_runs_library_reports_each_capture_and_what_became_of_it(several, tmp_path):
    from metamoran.runs import CaptureOutcome, RunSettings, run_captures

    root, single = several
    captures = [root / "north", root / "broken"]
    seen: list[CaptureOutcome] = []
    settings = RunSettings(object_ids=(1,), figures=False)
    outcome = run_captures(captures, tmp_path / "out", settings, workers=1,
                           report=seen.append)
    assert outcome.run == (root / "north",) and outcome.failed == (root / "broken",)
    by_capture = {o.capture: o for o in seen}
    north = by_capture[root / "north"].run
    assert north.result_path == tmp_path / "out" / "north" / "result.json"
    (obj,) = north.objects
    assert (obj.id, obj.label, obj.status) == (1, "person", "ok")
    assert round(obj.depth_m, 4) == single["objects"][0]["depth_m"]  # result.json: 4 digits
    assert not by_capture[root / "broken"].ok
    assert "capture.json" in by_capture[root / "broken"].error
    again = run_captures(captures[:1], tmp_path / "out",
                         RunSettings(object_ids=(1,), figures=False, resume=True), workers=1)
    assert again.up_to_date == (root / "north",) and again.run == ()
