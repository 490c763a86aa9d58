import json

import pytest

from metamoran.cli.main import main
from metamoran.eval import runner

TINY = ["eval", "--suite", "paper", "--limit", "3", "--only", "depth-los",
        "--only", "reflectivity", "--only", "orientation", "--workers", "2", "--quiet"]


@pytest.fixture
def fixed_version(monkeypatch):
    # colleagues edit the package while tests run: pin the cache's code version
    monkeypatch.setattr(runner, "code_version", lambda: "test-cli-eval")


def test_eval_tiny_suite_end_to_end_on_local_cluster_then_resumes(tmp_path, fixed_version,
                                                                   capsys):
    out = tmp_path / "eval"
    assert main([*TINY, "--out", str(out)]) == 0
    doc = json.loads((out / "results.json").read_text())
    for key in ("depth_error_m", "imaging_error_m"):
        assert set(doc[key]) == {"metamoran", "naive_fusion", "monocular"}
        for summary in doc[key].values():
            assert {"median", "mean", "n"} <= set(summary)
    assert doc["n_scenes"] == 3 and doc["n_ok"] + doc["n_failed"] == 3
    assert doc["failed"] == [], doc["failed"]
    # the depth-los scene: a car scored by all three methods against its truth
    assert doc["detection"]["n_objects"] == 1
    assert doc["depth_error_m"]["naive_fusion"]["n"] == 1
    assert doc["depth_error_m"]["monocular"]["n"] == 1
    assert doc["reflectivity"]["by_label"]["car"]["by_distance_m"]["10"]["median_peak"] > 0
    assert doc["orientation"]["by_label"]["stop sign"]["peak"][0] > 0
    report = (out / "report.md").read_text()
    assert "| depth error, Metamoran, median (m) |" in report and "0.28" in report
    assert (out / "figures" / "depth_cdf.png").exists()
    assert "3 of 3 scenes scored" in capsys.readouterr().out

    # resume: every scene comes from the cache, no cluster is needed
    (out / "results.json").unlink()
    assert main([*TINY, "--out", str(out)]) == 0
    saved = json.loads((out / "outcomes.json").read_text())
    assert [o["cached"] for o in saved["outcomes"]] == [True, True, True]
    assert json.loads((out / "results.json").read_text())["n_ok"] == 3

    # re-render from the saved outcomes
    assert main(["eval", "--out", str(out), "--report-only", "--no-figures"]) == 0
    # a failed scene among them: reported, and the exit status says so (as run's batch)
    saved["outcomes"][0].update(ok=False, result=None, error="RuntimeError: boom")
    (out / "outcomes.json").write_text(json.dumps(saved))
    capsys.readouterr()
    assert main(["eval", "--out", str(out), "--report-only", "--no-figures"]) == 2
    assert capsys.readouterr().err.strip() == (
        f"metamoran eval: 1 of 3 scenes failed (listed in {out / 'results.json'} and "
        f"{out / 'report.md'})")


def test_eval_report_only_without_a_run_is_a_one_line_error(tmp_path, capsys):
    assert main(["eval", "--out", str(tmp_path / "none"), "--report-only"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("metamoran: error:") and "outcomes" in err and "\n" not in err


def test_eval_rejects_unknown_suite_and_empty_captures(tmp_path, capsys):
    assert main(["eval", "--suite", "nope", "--out", str(tmp_path / "o")]) != 0
    assert main(["eval", "--captures", str(tmp_path), "--out", str(tmp_path / "o")]) == 2
    assert "capture.json" in capsys.readouterr().err


@pytest.mark.parametrize("text, what", [("{\"suite\": ", "JSON (expected valid JSON"),
                                        ("{\"suite\": \"x\"}", "keys (expected suite"),
                                        ("{\"suite\": \"x\", \"limit\": null, \"version\": "
                                         "\"v\", \"outcomes\": [3]}", "outcomes[0]")])
def test_eval_report_only_on_a_broken_outcomes_file_is_a_one_line_error(tmp_path, capsys,
                                                                        text, what):
    (tmp_path / "outcomes.json").write_text(text)
    assert main(["eval", "--out", str(tmp_path), "--report-only", "--no-figures"]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "outcomes.json" in err and what in err


def test_eval_exits_non_zero_when_no_capture_could_be_scored(tmp_path, fixed_version, capsys):
    broken = tmp_path / "caps" / "one"
    broken.mkdir(parents=True)
    (broken / "capture.json").write_text("{not json")
    out = tmp_path / "o"
    assert main(["eval", "--captures", str(tmp_path / "caps"), "--out", str(out),
                 "--workers", "1", "--quiet", "--no-figures"]) == 2
    assert "no scene could be scored" in capsys.readouterr().err
    assert json.loads((out / "results.json").read_text())["n_failed"] == 1


def test_report_only_refuses_the_options_of_a_run_and_only_names_the_scenarios(
        tmp_path, capsys):
    assert main(["eval", "--out", str(tmp_path), "--report-only", "--limit", "5",
                 "--only", "depth-los"]) == 2
    assert capsys.readouterr().err.strip() == (
        "metamoran: error: --report-only (expected no options of a run (the report is of "
        "the saved run), found --limit, --only)")
    assert main(["eval", "--out", str(tmp_path / "o"), "--only", "nothing-like-it"]) == 2
    err = capsys.readouterr().err.strip()
    assert "no scene of nothing-like-it (the scenes' scenarios: depth-los, depth-plos, " in err
    assert "\n" not in err


def test_eval_workers_with_a_scheduler_or_a_malformed_scheduler_is_a_one_line_error(
        tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["eval", "--suite", "paper", "--limit", "1", "--out", str(out),
                 "--workers", "2", "--scheduler", "tcp://127.0.0.1:1"]) == 2
    assert capsys.readouterr().err.strip() == (
        "metamoran: error: --workers and --scheduler exclude each other (--workers sizes "
        "the local Dask cluster that --scheduler replaces) (see metamoran eval --help)")
    assert not out.exists()
    assert main(["eval", "--suite", "paper", "--limit", "1", "--out", str(out),
                 "--scheduler", "nowhere", "--quiet"]) == 2
    assert capsys.readouterr().err.strip().splitlines()[-1] == (
        "metamoran: error: scheduler address (expected a running Dask scheduler at "
        "tcp://host:port, found nowhere: missing port number in address 'nowhere')")
