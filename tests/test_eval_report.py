import json

import pytest

from metamoran.eval.report import PAPER, render_markdown, summarize, write_report
from metamoran.eval.runner import SceneOutcome


def _depth_obj(label, los, truth, errors, imaging, status="ok", resolution=0.116):
    return {"id": 1, "label": label, "los": los, "truth_depth_m": truth, "distance_m": truth,
            "range_resolution_m": resolution, "status": status,
            "depth_m": {m: None if e is None else truth + e for m, e in errors.items()},
            "depth_error_m": errors, "imaging_error_m": imaging, "n_lidar_points": 50}


def _depth(scenario, obj):
    return {"kind": "depth", "scenario": scenario, "objects": [obj],
            "timing_s": {"objects": 2.0, "total": 3.0, "simulate": 10.0}}


def _outcomes():
    records = [
        _depth("depth-los", _depth_obj("car", True, 10.0,
                                       {"metamoran": 0.1, "naive_fusion": 2.0, "monocular": -5.0},
                                       {"metamoran": 0.3, "naive_fusion": 4.0, "monocular": 3.0})),
        _depth("depth-los", _depth_obj("person", True, 30.0,
                                       {"metamoran": -0.3, "naive_fusion": 6.0, "monocular": 7.0},
                                       {"metamoran": 0.5, "naive_fusion": 6.0, "monocular": 4.0})),
        _depth("depth-plos", _depth_obj("stop sign", False, 45.0,
                                        {"metamoran": None, "naive_fusion": -9.0,
                                         "monocular": 12.0},
                                        {"metamoran": None, "naive_fusion": 9.0,
                                         "monocular": 8.0}, status="not_found")),
        _depth("long-range-static", _depth_obj("car", True, 75.0,
                                               {"metamoran": 0.4, "naive_fusion": 20.0,
                                                "monocular": -30.0},
                                               {"metamoran": 1.0, "naive_fusion": None,
                                                "monocular": None}, resolution=0.3)),
        {"kind": "moving", "scenario": "long-range-moving", "timing_s": {"total": 1.0},
         "objects": [{"label": "car", "truth_depth_m": 250.0, "detected": True,
                      "range_m": 251.0, "range_error_m": 1.0, "snr_db": 12.0},
                     ]},
        {"kind": "moving", "scenario": "long-range-moving", "timing_s": {"total": 1.0},
         "objects": [{"label": "car", "truth_depth_m": 300.0, "detected": False,
                      "range_m": None, "range_error_m": None, "snr_db": None}]},
        {"kind": "radar_only", "scenario": "radar-only", "timing_s": {"total": 1.0},
         "objects": [{"true_class": "car", "predicted_class": "car", "depth_error_m": 0.05},
                     {"true_class": "person/sign", "predicted_class": "car",
                      "depth_error_m": -0.1},
                     {"true_class": "person/sign", "predicted_class": None,
                      "depth_error_m": None}]},
    ]
    for distance, peak in ((10.0, 40.0), (10.0, 60.0), (50.0, 5.0)):
        records.append({"kind": "reflectivity", "scenario": "reflectivity", "timing_s": {},
                        "objects": [{"label": "car", "distance_m": distance, "peak": peak,
                                     "yaw_deg": None}]})
    for yaw, peak in ((0.0, 2.0), (45.0, 3.5)):
        records.append({"kind": "orientation", "scenario": "orientation", "timing_s": {},
                        "objects": [{"label": "stop sign", "distance_m": 4.0, "peak": peak,
                                     "yaw_deg": yaw}]})
    outcomes = [SceneOutcome({"i": i}, True, r, None, False) for i, r in enumerate(records)]
    outcomes.append(SceneOutcome({"scenario": "depth-los", "index": 99}, False, None,
                                 "RuntimeError: boom", False))
    return outcomes


def test_summary_headline_breakdowns_and_long_range():
    doc = summarize(_outcomes(), limit=12, version="v")
    depth = doc["depth_error_m"]
    assert depth["metamoran"]["n"] == 2  # the not-found sign has no Metamoran depth
    assert depth["metamoran"]["median"] == pytest.approx(0.2)
    assert depth["naive_fusion"]["median"] == pytest.approx(6.0)
    assert depth["monocular"]["mean"] == pytest.approx(8.0)
    assert doc["imaging_error_m"]["metamoran"]["median"] == pytest.approx(0.4)
    assert doc["detection"]["statuses"] == {"ok": 2, "not_found": 1}
    by_los = doc["breakdowns"]["depth_error_m"]["by_los"]
    assert by_los["PLOS"]["naive_fusion"]["median"] == pytest.approx(9.0)
    by_range = doc["breakdowns"]["depth_error_m"]["by_range"]
    assert set(by_range) == {"0-20 m", "20-60 m", "60-95 m"}
    assert doc["long_range_static"]["max_detected_range_m"] == 75.0
    car = doc["moving"]["by_label"]["car"]
    assert (car["n"], car["n_detected"], car["max_detected_range_m"]) == (2, 1, 250.0)
    assert doc["radar_only"]["confusion"]["matrix"] == [[1, 0, 0], [1, 0, 1]]
    assert doc["radar_only"]["accuracy"] == pytest.approx(0.5)
    assert doc["reflectivity"]["by_label"]["car"]["ratio_10_to_50"] == pytest.approx(10.0)
    assert doc["orientation"]["by_label"]["stop sign"]["ratio_max_min"] == pytest.approx(1.75)
    assert doc["failed"] == [{"spec": {"scenario": "depth-los", "index": 99},
                              "error": "RuntimeError: boom"}]
    assert doc["timing_s"]["simulate"]["median"] == 10.0
    json.dumps(doc, allow_nan=False)


def test_comparison_rows_judge_against_the_paper_and_explain_shortfalls():
    rows = {r["quantity"]: r for r in summarize(_outcomes())["comparison"]}
    median = rows["depth error, Metamoran, median (m)"]
    assert median["paper"] == PAPER["depth_error_m"]["metamoran"][0]
    assert median["meets"] is True
    ratio = rows["median depth error, naive radar+camera / Metamoran (x)"]
    assert ratio["ours"] == pytest.approx(30.0) and ratio["meets"] is True
    moving = rows["moving car detected to (m)"]
    assert moving["meets"] is False
    assert "1 of 2 detected" in moving["why"] and "beyond 250 m" in moving["why"]
    refl = rows["reflectivity 10 m / 50 m peak, car (x)"]
    assert refl["meets"] is True  # 10x is within a factor 2 of 16.7x
    orient = rows["orientation max / min peak, stop sign (x)"]
    assert orient["ours"] == pytest.approx(1.75) and orient["meets"] is True
    person = rows["moving person detected to (m)"]
    assert person["ours"] is None and person["meets"] is None  # no person scene ran
    missed = SceneOutcome({"i": 100}, True, {
        "kind": "moving", "scenario": "long-range-moving", "timing_s": {"total": 1.0},
        "objects": [{"label": "person", "truth_depth_m": 190.0, "detected": False,
                     "range_m": None, "range_error_m": None, "snr_db": None}]}, None, False)
    rows = {r["quantity"]: r for r in summarize([*_outcomes(), missed])["comparison"]}
    person = rows["moving person detected to (m)"]
    assert person["ours"] is None and person["meets"] is False  # tried, none detected
    assert person["why"].startswith("0 of 1 detected")


def test_write_report_outputs_results_report_and_figures(tmp_path):
    doc = summarize(_outcomes(), limit=12, version="v")
    paths = write_report(doc, tmp_path)
    saved = json.loads(paths["results"].read_text())
    assert saved["depth_error_m"]["metamoran"]["n"] == 2
    text = paths["report"].read_text()
    assert "| depth error, Metamoran, median (m) | 0.20 | 0.28 | yes |" in text
    assert "moving car detected to (m): 250.00 vs paper 305.00" in text
    names = {p.name for p in paths["figures"]}
    assert {"depth_cdf.png", "depth_by_los.png", "moving_long_range.png",
            "reflectivity_vs_range.png", "radar_only_confusion.png"} <= names
    for p in paths["figures"]:
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert f"figures/{p.name}" in text
    assert not list(tmp_path.glob(".*.tmp"))
    assert "| car | 1 | 0 | 0 |" in render_markdown(doc)  # radar-only confusion row
    assert "| person/sign | 1 | 0 | 1 |" in text


def _bystander(label, error, *, beyond=False, visible=1.0, status="ok"):
    obj = _depth_obj(label, visible > 0.98, 20.0,
                     {"metamoran": error, "naive_fusion": 5.0, "monocular": -4.0},
                     {"metamoran": None, "naive_fusion": None, "monocular": None},
                     status=status)
    return dict(obj, beyond_passband=beyond, visible_fraction=visible)


def test_bystanders_grouped_by_why_they_may_be_out_of_reach():
    target = dict(_depth_obj("car", True, 10.0, {"metamoran": 0.2, "naive_fusion": 1.0,
                                                 "monocular": 3.0}, {}),
                  beyond_passband=False, visible_fraction=1.0)
    others = [_bystander("car", 0.1), _bystander("car", -3.0),
              _bystander("person", -12.0, beyond=True),
              _bystander("car", 6.0, visible=0.1),
              _bystander("stop sign", None, visible=0.2, status="not_found")]
    static_target = dict(target, truth_depth_m=80.0)
    records = [
        dict(_depth("depth-los", target), bystanders=others[:3]),
        dict(_depth("depth-plos", target), bystanders=others[3:]),
        dict(_depth("long-range-static", static_target), bystanders=[]),
        _depth("depth-los", target),  # not a bystander scene
    ]
    outcomes = [SceneOutcome({"i": i}, True, r, None, False) for i, r in enumerate(records)]
    doc = summarize(outcomes)
    summary = doc["bystanders"]
    assert summary["n_scenes"] == 3
    groups = summary["groups"]
    assert groups["targets"]["n"] == 2  # the long-range static target is not a 3-58 m one
    assert groups["bystanders"]["n"] == 5
    assert groups["bystanders"]["depth_error_m"]["metamoran"]["n"] == 4
    assert groups["bystanders"]["gross_error_fraction"] == pytest.approx(3 / 4)
    assert groups["bystanders_in_view"]["n"] == 2
    assert groups["bystanders_in_view"]["gross_error_fraction"] == pytest.approx(0.5)
    assert groups["bystanders_beyond_passband"]["n"] == 1
    assert groups["bystanders_mostly_hidden"]["statuses"] == {"ok": 1, "not_found": 1}
    assert summary["bystanders_by_label"]["car"]["n"] == 3
    text = render_markdown(doc)
    assert "## Every object in view, as `metamoran run` ranges by default" in text
    assert "| other cars, persons, signs | 5 | 4 | 4.50 / 5.28 | 75% | 4.00 |" in text
    json.dumps(doc, allow_nan=False)


def test_confidence_summary_tells_gross_errors_and_bins_them():
    def scored(error, confidence):
        return dict(_depth_obj("car", True, 20.0, {"metamoran": error, "naive_fusion": 1.0,
                                                   "monocular": 1.0}, {}),
                    confidence=confidence, beyond_passband=False, visible_fraction=1.0)
    record = dict(_depth("depth-los", scored(0.1, 0.95)),
                  bystanders=[scored(-9.0, 0.2), scored(0.3, 0.8), scored(5.0, 0.6),
                              scored(None, 0.1)])
    doc = summarize([SceneOutcome({}, True, record, None, False)])
    conf = doc["confidence"]
    assert (conf["n"], conf["n_gross"]) == (4, 2)  # the unranged one is left out
    assert conf["auc_gross"] == pytest.approx(1.0)
    assert conf["brier"] == pytest.approx((0.05**2 + 0.2**2 + 0.2**2 + 0.6**2) / 4)
    assert [b["n"] for b in conf["bins"]] == [1, 1, 1, 1]
    assert conf["bins"][0]["within_2m_fraction"] == 0.0
    assert "ROC AUC for the gross ones 1.000" in render_markdown(doc)


def test_a_run_that_integrated_frames_says_so():
    plain = summarize(_outcomes())
    assert "moving_frames" not in plain
    assert "consecutive frames" not in render_markdown(plain)
    outcomes = [SceneOutcome({**o.spec, "moving_frames": 4}, o.ok, o.result, o.error, o.cached)
                for o in _outcomes()]
    doc = summarize(outcomes)
    assert doc["moving_frames"] == 4
    assert "integrated 4 consecutive frames" in render_markdown(doc)
