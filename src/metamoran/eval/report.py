"""Aggregate scene records into ``results.json``, figures and ``report.md``.

:func:`summarize` turns the runner's outcomes into the results document (headline depth
and imaging errors, breakdowns per object / LOS-PLOS / range bucket, long-range static
and moving detection ranges, radar-only errors and confusion matrix, reflectivity and
orientation ratios, timing, failures). :func:`compare_with_paper` sets every headline
number beside the paper's (REFERENCE.md §2) and, where we fall short, derives why from
the data. :func:`write_report` writes all of it atomically.

References
----------
Paper Sec. 8.1-8.2 (microbenchmarks), Sec. 9.1-9.3 and 9.5 (results), Fig. 8-13.
"""

from __future__ import annotations

import math
from collections import Counter, defaultdict
from collections.abc import Sequence
from os import PathLike
from pathlib import Path

import numpy as np

from ..fusion.confidence import GROSS_ERROR_M
from .metrics import error_summary
from .scene import spec_moving_frames

__all__ = ["PAPER", "METHODS", "RANGE_BUCKETS_M", "summarize", "compare_with_paper",
           "render_markdown", "write_report", "project_full_suite"]

METHODS = ("metamoran", "naive_fusion", "monocular")
"""Methods compared (paper Sec. 7, "Baselines")."""

METHOD_TITLES = {"metamoran": "Metamoran", "naive_fusion": "naive radar+camera",
                 "monocular": "monocular"}

RANGE_BUCKETS_M = (("0-20 m", 0.0, 20.0), ("20-60 m", 20.0, 60.0), ("60-95 m", 60.0, 95.0))
"""Range buckets of the depth breakdown: the paper's 4.2 cm (0-20 m) and 11.6 cm
(20-60 m) configurations (Sec. 9.1), plus the long-range static cars (Sec. 9.3)."""

MOSTLY_HIDDEN_FRACTION = 0.3
"""Objects of which less than this fraction of the radar-visible surface is seen (the
rest hidden by objects in front: truth ``visible_fraction``) are "mostly hidden"."""

STATIC_DETECTION_TOLERANCE_CELLS = 3
"""A static long-range car counts as detected when Metamoran's depth is within this
many range resolution cells of the truth (as for moving objects, scene.py)."""

PAPER = {
    "depth_error_m": {"metamoran": (0.28, 1.42), "naive_fusion": (3.75, 7.89),
                      "monocular": (6.5, 8.48)},
    "imaging_error_m": {"metamoran": (0.8, 1.82), "naive_fusion": (5.04, 8.27),
                        "monocular": (3.4, 6.59)},
    "improvement_x": {"naive_fusion": 13.0, "monocular": 23.0},
    "static_car_range_m": 90.0,
    "moving_range_m": {"car": 305.0, "stop sign": 298.0, "person": 229.0},
    "reflectivity_ratio_10_50": {"car": 16.7, "person": 63.0, "stop sign": 4.4},
    "orientation_ratio": {"car": 21.0, "stop sign": 1.68},
}
"""The paper's headline numbers (REFERENCE.md §2): (median, mean) errors in metres,
improvement ratios of the median depth error, detection ranges in metres, peak ratios."""


# --- aggregation ------------------------------------------------------------------------


def summarize(outcomes: Sequence, *, suite: str = "paper", limit: int | None = None,
              version: str | None = None) -> dict:
    """The ``results.json`` document of a run.

    Parameters
    ----------
    outcomes : sequence of SceneOutcome
        From :func:`metamoran.eval.runner.run_scenes` (records of
        :func:`metamoran.eval.scene.evaluate_scene`).
    suite, limit, version : optional
        Recorded in the document.

    Returns
    -------
    dict
        JSON-able; keys ``depth_error_m`` and ``imaging_error_m`` (``{method: {"median",
        "mean", "std", "n"}}``, the 3-58 m depth scenes), ``breakdowns``,
        ``long_range_static``, ``moving``, ``radar_only``, ``reflectivity``,
        ``orientation``, ``timing_s``, ``failed``, ``comparison``.
    """
    records = [o.result for o in outcomes if o.ok and o.result is not None]
    failed = [{"spec": o.spec, "error": o.error} for o in outcomes if not o.ok]
    by_kind = defaultdict(list)
    for record in records:
        by_kind[record["kind"]].append(record)
    depth_objects = _objects(by_kind["depth"], exclude_scenario="long-range-static")
    static_objects = _objects(by_kind["depth"], only_scenario="long-range-static")
    doc = {
        "format": "metamoran.eval", "version": 1, "suite": suite, "limit": limit,
        "code_version": version, "n_scenes": len(outcomes), "n_ok": len(records),
        "n_failed": len(failed),
        **_moving_frames_entry(outcomes),
        "depth_error_m": _method_summaries(depth_objects, "depth_error_m"),
        "imaging_error_m": _method_summaries(depth_objects, "imaging_error_m"),
        "detection": _detection(depth_objects),
        "pipeline_notes": _notes(by_kind["depth"]),
        "same_as_naive_fraction": _same_as_naive(depth_objects),
        "breakdowns": {key: _breakdowns(depth_objects + static_objects, key)
                       for key in ("depth_error_m", "imaging_error_m")},
        "samples": [_sample(o) for o in depth_objects + static_objects],
        "long_range_static": _long_range_static(static_objects),
        "bystanders": _bystanders(by_kind["depth"]),
        "confidence": _confidence(by_kind["depth"]),
        "moving": _moving(by_kind["moving"]),
        "radar_only": _radar_only(by_kind["radar_only"]),
        "reflectivity": _reflectivity(by_kind["reflectivity"]),
        "orientation": _orientation(by_kind["orientation"]),
        "timing_s": _timing(records),
        "projection": project_full_suite(records, suite=suite),
        "failed": failed,
    }
    doc["comparison"] = compare_with_paper(doc)
    return doc


def _objects(records: list[dict], *, exclude_scenario: str | None = None,
             only_scenario: str | None = None) -> list[dict]:
    out = []
    for record in records:
        scenario = record.get("scenario")
        if exclude_scenario is not None and scenario == exclude_scenario:
            continue
        if only_scenario is not None and scenario != only_scenario:
            continue
        for obj in record["objects"]:
            out.append(dict(obj, scenario=scenario, spec=record.get("spec", {})))
    return out


def _bystanders(records: list[dict]) -> dict:
    """The simulated depth scenes ranged with every car, person and stop sign an object
    (:data:`metamoran.eval.scene.BYSTANDER_SCENE_EVERY`): their other cars, persons and
    signs in view ("bystanders"), by why one may be beyond the radar's reach (farther
    than the configuration's IF pass band, or mostly hidden), beside the same scenes'
    targets (3-58 m scenes)."""
    runs = [r for r in records if r.get("bystanders") is not None]
    targets = [o for r in runs if r.get("scenario") != "long-range-static"
               for o in r["objects"]]
    others = [o for r in runs for o in r["bystanders"]]
    beyond = [o for o in others if o["beyond_passband"]]
    in_range = [o for o in others if not o["beyond_passband"]]
    hidden = [o for o in in_range
              if (o.get("visible_fraction") or 0.0) < MOSTLY_HIDDEN_FRACTION]
    rest = [o for o in in_range
            if (o.get("visible_fraction") or 0.0) >= MOSTLY_HIDDEN_FRACTION]
    groups = {"targets": targets, "bystanders": others, "bystanders_in_view": rest,
              "bystanders_beyond_passband": beyond, "bystanders_mostly_hidden": hidden}
    return {"n_scenes": len(runs),
            "groups": {name: _group_summary(g) for name, g in groups.items()},
            "bystanders_by_label": {label: _group_summary([o for o in others
                                                            if o["label"] == label])
                                    for label in ("car", "person", "stop sign")}}


CONFIDENCE_BINS = (0.25, 0.5, 0.75, 0.9)
"""Edges of the reliability table of Metamoran's ``confidence``."""


def _confidence(records: list[dict]) -> dict:
    """How well Metamoran's ``confidence`` (P(within :data:`GROSS_ERROR_M`),
    :mod:`metamoran.fusion.confidence`) tells its gross errors: over every ranged object
    of the depth scenes, targets and bystanders; ROC AUC of (1 - confidence) for gross,
    Brier score, and predicted vs observed share within 2 m per confidence bin."""
    from sklearn.metrics import brier_score_loss, roc_auc_score

    pairs = [(o["confidence"], abs(o["depth_error_m"]["metamoran"]) <= GROSS_ERROR_M)
             for r in records for o in r["objects"] + (r.get("bystanders") or [])
             if o.get("confidence") is not None
             and o["depth_error_m"].get("metamoran") is not None]
    if not pairs:
        return {"n": 0}
    conf = np.array([c for c, _ in pairs])
    good = np.array([g for _, g in pairs])
    bins = np.digitize(conf, CONFIDENCE_BINS)
    edges = (0.0,) + CONFIDENCE_BINS + (1.0,)
    table = [{"confidence": [edges[k], edges[k + 1]], "n": int((bins == k).sum()),
              "mean_confidence": float(conf[bins == k].mean()),
              "within_2m_fraction": float(good[bins == k].mean())}
             for k in range(len(edges) - 1) if np.any(bins == k)]
    both = len(set(good.tolist())) > 1
    return {"n": len(pairs), "n_gross": int((~good).sum()),
            "auc_gross": float(roc_auc_score(~good, -conf)) if both else None,
            "brier": float(brier_score_loss(good, conf)), "bins": table}


def _group_summary(objects: list[dict]) -> dict:
    errors = [abs(e) for e in (o["depth_error_m"].get("metamoran") for o in objects)
              if e is not None]
    return {"n": len(objects), "statuses": _detection(objects)["statuses"],
            "depth_error_m": _method_summaries(objects, "depth_error_m"),
            "gross_error_fraction": (sum(e > GROSS_ERROR_M for e in errors) / len(errors)
                                     if errors else None)}


def _notes(records: list[dict]) -> dict:
    """How many depth scenes carried each pipeline-configuration note (scene.py)."""
    counts = defaultdict(int)
    for record in records:
        for note in record.get("notes", []):
            counts[note] += 1
    return {"n_scenes": len(records), "counts": dict(counts)}


SAME_PEAK_M = 0.5
"""Metamoran and naive fusion depths closer than this (metres) chose the same peak."""


def _same_as_naive(objects: list[dict]) -> float | None:
    """Fraction of objects where Metamoran's depth is the naive baseline's peak (it did not
    move off the strongest in-span reflector)."""
    pairs = [(o["depth_m"].get("metamoran"), o["depth_m"].get("naive_fusion"))
             for o in objects]
    pairs = [(a, b) for a, b in pairs if a is not None and b is not None]
    if not pairs:
        return None
    return sum(abs(a - b) < SAME_PEAK_M for a, b in pairs) / len(pairs)


def _method_summaries(objects: list[dict], key: str) -> dict:
    return {m: error_summary(o[key].get(m) for o in objects) for m in METHODS}


def _detection(objects: list[dict]) -> dict:
    statuses = defaultdict(int)
    for obj in objects:
        statuses[obj["status"]] += 1
    n = len(objects)
    return {"n_objects": n, "statuses": dict(statuses),
            "metamoran_found_fraction": statuses["ok"] / n if n else None}


def range_bucket(depth_m: float) -> str | None:
    """The :data:`RANGE_BUCKETS_M` name of a truth depth (None beyond the last)."""
    for name, low, high in RANGE_BUCKETS_M:
        if low <= depth_m < high:
            return name
    return None


def _breakdowns(objects: list[dict], key: str) -> dict:
    groups = {"by_label": defaultdict(list), "by_los": defaultdict(list),
              "by_range": defaultdict(list)}
    for obj in objects:
        if obj.get("scenario") != "long-range-static":
            groups["by_label"][obj["label"]].append(obj)
            groups["by_los"]["LOS" if obj["los"] else "PLOS"].append(obj)
        bucket = range_bucket(obj["truth_depth_m"])
        if bucket is not None:
            groups["by_range"][bucket].append(obj)
    order = {"by_label": ("car", "person", "stop sign"), "by_los": ("LOS", "PLOS"),
             "by_range": tuple(b[0] for b in RANGE_BUCKETS_M)}
    return {name: {g: _method_summaries(groups[name][g], key)
                   for g in order[name] if g in groups[name]}
            for name in groups}


def _sample(obj: dict) -> dict:
    return {"scenario": obj["scenario"], "label": obj["label"], "los": obj["los"],
            "truth_depth_m": obj["truth_depth_m"], "status": obj["status"],
            "depth_error_m": obj["depth_error_m"], "imaging_error_m": obj["imaging_error_m"]}


def _long_range_static(objects: list[dict]) -> dict:
    points, detected = [], []
    for obj in objects:
        error = obj["depth_error_m"].get("metamoran")
        resolution = obj.get("range_resolution_m") or 0.3
        ok = error is not None and abs(error) <= STATIC_DETECTION_TOLERANCE_CELLS * resolution
        points.append({"truth_depth_m": obj["truth_depth_m"], "status": obj["status"],
                       "depth_error_m": error, "detected": bool(ok)})
        if ok:
            detected.append(obj["truth_depth_m"])
    return {"n": len(objects), "n_detected": len(detected),
            "max_detected_range_m": max(detected) if detected else None,
            "max_tried_range_m": max((p["truth_depth_m"] for p in points), default=None),
            "depth_error_m": error_summary(p["depth_error_m"] for p in points),
            "points": sorted(points, key=lambda p: p["truth_depth_m"])}


def _moving(records: list[dict]) -> dict:
    by_label = defaultdict(list)
    for record in records:
        for obj in record["objects"]:
            by_label[obj["label"]].append(obj)
    out = {}
    for label in ("car", "person", "stop sign"):
        objs = by_label.get(label, [])
        if not objs:
            continue
        hits = [o for o in objs if o["detected"]]
        out[label] = {
            "n": len(objs), "n_detected": len(hits),
            "max_detected_range_m": max((o["truth_depth_m"] for o in hits), default=None),
            "max_tried_range_m": max(o["truth_depth_m"] for o in objs),
            "range_error_m": error_summary(o["range_error_m"] for o in hits),
            "points": sorted(({"truth_depth_m": o["truth_depth_m"], "detected": o["detected"],
                               "snr_db": o["snr_db"], "range_error_m": o["range_error_m"]}
                              for o in objs), key=lambda p: p["truth_depth_m"]),
        }
    return {"by_label": out}


def _radar_only(records: list[dict]) -> dict:
    classes = ("car", "person/sign")
    matrix = np.zeros((2, 3), dtype=int)  # columns: predicted car, person/sign, missed
    errors = []
    for record in records:
        for obj in record["objects"]:
            row = classes.index(obj["true_class"])
            col = classes.index(obj["predicted_class"]) if obj["predicted_class"] in classes \
                else 2
            matrix[row, col] += 1
            errors.append(obj["depth_error_m"])
    classified = matrix[:, :2].sum()
    return {"n": int(matrix.sum()), "depth_error_m": error_summary(errors),
            "confusion": {"true": list(classes), "predicted": [*classes, "missed"],
                          "matrix": matrix.tolist()},
            "accuracy": float(np.trace(matrix[:, :2]) / classified) if classified else None}


def _reflectivity(records: list[dict]) -> dict:
    peaks = defaultdict(lambda: defaultdict(list))
    for record in records:
        for obj in record["objects"]:
            if obj["peak"] is not None:
                peaks[obj["label"]][round(obj["distance_m"])].append(obj["peak"])
    out = {}
    for label, by_distance in peaks.items():
        table = {str(d): {"median_peak": float(np.median(v)), "mean_peak": float(np.mean(v)),
                          "std_peak": float(np.std(v)), "n": len(v)}
                 for d, v in sorted(by_distance.items())}
        ratio = None
        if "10" in table and "50" in table and table["50"]["median_peak"] > 0:
            ratio = table["10"]["median_peak"] / table["50"]["median_peak"]
        out[label] = {"by_distance_m": table, "ratio_10_to_50": ratio}
    return {"by_label": out}


def _orientation(records: list[dict]) -> dict:
    peaks = defaultdict(list)
    for record in records:
        for obj in record["objects"]:
            if obj["peak"] is not None:
                peaks[obj["label"]].append((obj["yaw_deg"], obj["peak"]))
    out = {}
    for label, values in peaks.items():
        values.sort(key=lambda v: (v[0] is None, v[0]))
        p = np.array([v[1] for v in values])
        out[label] = {"yaw_deg": [v[0] for v in values], "peak": p.tolist(),
                      "ratio_max_min": float(p.max() / p.min()) if p.min() > 0 else None}
    return {"by_label": out}


def _timing(records: list[dict]) -> dict:
    stages = defaultdict(list)
    for record in records:
        for stage, seconds in record.get("timing_s", {}).items():
            stages[stage].append(float(seconds))
    return {stage: {"median": float(np.median(v)), "mean": float(np.mean(v)),
                    "total": float(np.sum(v)), "n": len(v)}
            for stage, v in sorted(stages.items())}


def project_full_suite(records: list[dict], *, suite: str = "paper",
                       workers: int = 2) -> dict:
    """Projected time of the whole suite from the scenes measured.

    Parameters
    ----------
    records : list of dict
        Scene records (each with ``scenario`` and ``timing_s``).
    suite : str
        Suite whose scenario counts weight the projection (``paper``); other suites
        (real captures) project over the records themselves.
    workers : int
        Parallel worker processes assumed (this machine: 2 cores).

    Returns
    -------
    dict
        ``serial_s`` (sum over the suite's projection groups of its scene count times
        the mean measured per-scene wall seconds: ``timing_s["scene"]``, the whole
        evaluation of the scene, or ``simulate`` + pipeline ``total`` for records
        without it; a group is a scenario's scenes that range every object, see
        :func:`metamoran.eval.scene.scores_bystanders`, or its other scenes),
        ``parallel_s`` (``serial_s / workers``: scenes are independent, one per
        worker), ``stage_s`` (the same projection per stage; ``other`` is what the
        scene took beyond ``simulate`` and the pipeline: scoring, metrics) and
        ``dominant_stage``; ``cpu_serial_s`` and ``cpu_stage_s`` (``simulate``,
        ``score``) project the CPU seconds of ``cpu_s`` the same way (None without
        them); scenarios not measured are listed in ``unmeasured``, and groups
        projected from the scenario's other group (none of their kind measured) in
        ``approximated``.

    Notes
    -----
    A scene that ranges every object costs about 3x one that ranges its target alone,
    and a small stratified subset need not hold the suite's share of them (one in four
    depth scenes), so each kind is weighted by its own count.
    Pipeline stages are nested in ``total``; ``stage_s`` splits ``total`` into them
    and adds ``simulate``. Wall seconds on a shared machine include waiting for the CPU;
    the CPU projection does not.
    """
    measured_by_group, measured_by_scenario = defaultdict(list), defaultdict(list)
    for record in records:
        measured_by_group[_projection_group(record)].append(record)
        measured_by_scenario[record.get("scenario")].append(record)
    counts = _suite_group_counts(suite) or Counter(
        {group: len(v) for group, v in measured_by_group.items()})
    serial, stages, unmeasured, approximated = 0.0, defaultdict(float), [], []
    cpu_serial, cpu_stages = 0.0, defaultdict(float)
    has_cpu = True
    for (scenario, every_object), count in counts.items():
        measured = measured_by_group.get((scenario, every_object))
        if not measured:
            measured = measured_by_scenario.get(scenario)
            if not measured:
                if scenario not in unmeasured:  # both of its groups reach here
                    unmeasured.append(scenario)
                continue
            approximated.append(f"{scenario} ({'every object' if every_object else 'targets'})")
        timings = [_stage_timing(r.get("timing_s", {})) for r in measured]
        serial += count * float(np.mean([t["scene"] for t in timings]))
        for stage in {k for t in timings for k in t if k not in ("total", "scene")}:
            stages[stage] += count * float(np.mean([t.get(stage, 0.0) for t in timings]))
        cpu = [r.get("cpu_s") for r in measured]
        if any(c is None for c in cpu):
            has_cpu = False
            continue
        cpu_serial += count * float(np.mean([c["scene"] for c in cpu]))
        for stage in ("simulate", "score"):
            cpu_stages[stage] += count * float(np.mean([c.get(stage, 0.0) for c in cpu]))
    dominant = max(stages, key=stages.get) if stages else None
    return {"workers": workers, "serial_s": serial, "parallel_s": serial / workers,
            "stage_s": dict(sorted(stages.items(), key=lambda kv: -kv[1])),
            "dominant_stage": dominant, "unmeasured": unmeasured,
            "approximated": approximated,
            "cpu_serial_s": cpu_serial if has_cpu and records else None,
            "cpu_stage_s": dict(cpu_stages) if has_cpu and records else None,
            "target_s": 600.0, "meets_target": bool(serial / workers <= 600.0)
            if not unmeasured else None}


def _projection_group(record: dict) -> tuple[str, bool]:
    """A scene record's projection group: its scenario, and whether every object of the
    scene was ranged (a bystander scene, about 3x the cost of its target alone)."""
    return record.get("scenario"), "bystanders" in record


def _suite_group_counts(suite: str) -> Counter | None:
    """Scenes of the named suite per projection group (None for a suite of captures)."""
    from .scene import scores_bystanders
    from .suite import SUITES, paper_suite

    if suite not in SUITES:
        return None
    return Counter((spec["scenario"], scores_bystanders(spec))
                   for spec in paper_suite(suite=suite))


def _stage_timing(timing: dict) -> dict:
    """A scene's wall seconds with ``scene`` (whole evaluation) and ``other`` (beyond
    ``simulate`` + pipeline ``total``) filled in."""
    timing = {k: float(v) for k, v in timing.items()}
    inner = timing.get("simulate", 0.0) + timing.get("total", 0.0)
    if timing.get("scene", inner) > inner:
        timing["other"] = timing["scene"] - inner
    timing.setdefault("scene", inner)
    return timing


# --- side by side with the paper --------------------------------------------------------


def compare_with_paper(doc: dict) -> list[dict]:
    """Rows ``{"quantity", "ours", "paper", "better", "meets", "why"}``.

    ``better`` is ``"lower"`` or ``"higher"``; ``meets`` is None when we have no number;
    ``why`` (computed from the breakdowns) says what drives a shortfall.
    """
    rows = []
    for key, title in (("depth_error_m", "depth error"), ("imaging_error_m", "imaging error")):
        for method in METHODS:
            ours = doc[key][method]
            for stat, k in (("median", 0), ("mean", 1)):
                rows.append(_row(f"{title}, {METHOD_TITLES[method]}, {stat} (m)",
                                 ours[stat], PAPER[key][method][k], "lower",
                                 _why_error(doc, key, method, stat)
                                 if method == "metamoran" else "", is_ours=method == "metamoran"))
    median = doc["depth_error_m"]["metamoran"]["median"]
    for method in ("naive_fusion", "monocular"):
        other = doc["depth_error_m"][method]["median"]
        ratio = other / median if median and other is not None else None
        rows.append(_row(f"median depth error, {METHOD_TITLES[method]} / Metamoran (x)",
                         ratio, PAPER["improvement_x"][method], "higher",
                         "follows from the Metamoran median above"))
    static = doc["long_range_static"]
    rows.append(_row("static car detected to (m)", static["max_detected_range_m"],
                     PAPER["static_car_range_m"], "higher",
                     _why_range(static, PAPER["static_car_range_m"])))
    for label, paper_range in PAPER["moving_range_m"].items():
        entry = doc["moving"]["by_label"].get(label)
        rows.append(_row(f"moving {label} detected to (m)",
                         entry["max_detected_range_m"] if entry else None, paper_range,
                         "higher", _why_range(entry, paper_range) if entry else
                         "no moving scene of this class in the run"))
    for label, paper_ratio in PAPER["reflectivity_ratio_10_50"].items():
        entry = doc["reflectivity"]["by_label"].get(label)
        rows.append(_row(f"reflectivity 10 m / 50 m peak, {label} (x)",
                         entry["ratio_10_to_50"] if entry else None, paper_ratio, "close",
                         _why_ratio(entry, "reflectivity")))
    for label, paper_ratio in PAPER["orientation_ratio"].items():
        entry = doc["orientation"]["by_label"].get(label)
        rows.append(_row(f"orientation max / min peak, {label} (x)",
                         entry["ratio_max_min"] if entry else None, paper_ratio, "close",
                         _why_ratio(entry, "orientation")))
    return rows


def _row(quantity, ours, paper, better, why, *, is_ours=True) -> dict:
    meets = None
    if ours is not None:
        if better == "lower":
            meets = ours <= paper
        elif better == "higher":
            meets = ours >= paper
        else:  # a physical ratio: within a factor of 2 of the paper's measurement
            meets = paper / 2 <= ours <= paper * 2
    if not is_ours:
        meets, why = None, "baseline (reproduced, not a target)"
    elif meets or ours is None:
        why = "" if meets else (why or "no data in this run")
    return {"quantity": quantity, "ours": ours, "paper": paper, "better": better,
            "meets": meets, "why": why}


def _why_error(doc: dict, key: str, method: str, stat: str) -> str:
    """What drives the error: missed objects, the worst stratum, the tail."""
    parts = []
    detection = doc["detection"]
    found = detection["metamoran_found_fraction"]
    if found is not None and found < 1:
        missed = detection["n_objects"] - detection["statuses"].get("ok", 0)
        parts.append(f"{missed} of {detection['n_objects']} objects without a Metamoran "
                     f"depth ({', '.join(f'{k}: {v}' for k, v in detection['statuses'].items())})"
                     f" are excluded from its errors")
    notes = doc.get("pipeline_notes", {})
    for note, count in notes.get("counts", {}).items():
        parts.append(f"{count} of {notes['n_scenes']} depth scenes: {note}")
    same = doc.get("same_as_naive_fraction")
    if same:
        parts.append(f"Metamoran kept the naive (strongest in-span) peak for {same:.0%} of "
                     f"objects")
    worst = None
    for name, groups in doc["breakdowns"][key].items():
        for group, summaries in groups.items():
            if group == RANGE_BUCKETS_M[-1][0]:  # long-range static: not in the headline
                continue
            s = summaries[method]
            if s["n"] and (worst is None or s[stat] > worst[2]):
                worst = (name, group, s[stat], s["n"])
    if worst:
        parts.append(f"worst group {worst[1]} ({worst[0][3:]}): {stat} {worst[2]:.2f} m, "
                     f"n={worst[3]}")
    s = doc[key][method]
    if s["n"]:
        if stat == "mean" and s["median"] is not None and s["mean"] > 2 * s["median"]:
            parts.append(f"long tail: mean {s['mean']:.2f} m vs median {s['median']:.2f} m")
        if s["n"] < 30:
            parts.append(f"only n={s['n']} objects (subset run)")
    return "; ".join(parts)


def _why_range(entry: dict | None, paper_range_m: float) -> str:
    if not entry:
        return "no scene of this kind in the run"
    tried = entry.get("max_tried_range_m")
    detected = entry.get("max_detected_range_m")
    text = f"{entry['n_detected']} of {entry['n']} detected"
    if detected is not None:
        beyond = [p for p in entry.get("points", []) if p["truth_depth_m"] > detected]
        if beyond:
            text += f"; missed all {len(beyond)} scenes beyond {detected:.0f} m"
    if tried is not None and tried < paper_range_m:
        text += f"; farthest scene in this run at {tried:.0f} m (< {paper_range_m:.0f} m)"
    return text


def _why_ratio(entry: dict | None, kind: str) -> str:
    if not entry:
        return f"no {kind} scene of this class in the run"
    if kind == "reflectivity":
        counts = {d: v["n"] for d, v in entry["by_distance_m"].items()}
        if "10" not in counts or "50" not in counts:
            return f"distances present: {sorted(counts)} m (need 10 and 50)"
        return (f"simulated RCS model; medians over {counts['10']} (10 m) and "
                f"{counts['50']} (50 m) orientations")
    return f"{len(entry['peak'])} orientations in this run; simulated RCS model"


# --- rendering --------------------------------------------------------------------------


def _fmt(value, digits=2) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "n/a"
    return f"{value:.{digits}f}"


def _moving_frames_entry(outcomes: Sequence) -> dict:
    """``{"moving_frames": N}`` when the run's moving detector integrated ``N > 1``
    frames (``metamoran eval --moving-frames``); empty for the one-frame default."""
    frames = sorted({spec_moving_frames(o.spec) for o in outcomes if "capture" not in o.spec})
    if not frames or frames == [1]:
        return {}
    return {"moving_frames": frames[0] if len(frames) == 1 else frames}


def render_markdown(doc: dict, figures: Sequence[str | PathLike] = ()) -> str:
    """``report.md``: headline table beside the paper, shortfalls, breakdowns, figures."""
    lines = [f"# Metamoran evaluation: suite `{doc['suite']}`", ""]
    limit = f" (stratified subset, --limit {doc['limit']})" if doc.get("limit") else ""
    lines += [f"{doc['n_scenes']} scenes{limit}: {doc['n_ok']} scored, "
              f"{doc['n_failed']} failed. Code version `{doc.get('code_version')}`.", ""]
    if doc.get("moving_frames"):
        lines += [f"The moving-object detector integrated {doc['moving_frames']} consecutive "
                  "frames from the processed one (`--moving-frames`; the paper's processing, "
                  "and the default, is one frame).", ""]
    lines += ["## Headline numbers beside the paper", "",
              "| quantity | ours | paper | target met | why (computed) |",
              "|---|---|---|---|---|"]
    for row in doc["comparison"]:
        met = {True: "yes", False: "**no**", None: "-"}[row["meets"]]
        lines.append(f"| {row['quantity']} | {_fmt(row['ours'])} | {_fmt(row['paper'])} | "
                     f"{met} | {row['why']} |")
    short = [r for r in doc["comparison"] if r["meets"] is False]
    lines += ["", f"{len(short)} of {sum(r['meets'] is not None for r in doc['comparison'])} "
              "targets missed" + (":" if short else "."), ""]
    for row in short:
        lines.append(f"- {row['quantity']}: {_fmt(row['ours'])} vs paper "
                     f"{_fmt(row['paper'])}. {row['why']}")
    lines += ["", "## Depth error breakdown (median / mean m, n)", ""]
    lines += _breakdown_table(doc["breakdowns"]["depth_error_m"])
    lines += ["", "## Imaging error breakdown (median / mean m, n)", ""]
    lines += _breakdown_table(doc["breakdowns"]["imaging_error_m"])
    det = doc["detection"]
    lines += ["", f"Metamoran status of the {det['n_objects']} depth objects: "
              + ", ".join(f"{k} {v}" for k, v in det["statuses"].items()) + "."]
    lines += _bystander_table(doc.get("bystanders"))
    lines += _confidence_lines(doc.get("confidence"))
    ro = doc["radar_only"]
    if ro["n"]:
        m = ro["confusion"]["matrix"]
        lines += ["", "## Radar-only (camera failure)", "",
                  f"Depth error median {_fmt(ro['depth_error_m']['median'], 3)} m, mean "
                  f"{_fmt(ro['depth_error_m']['mean'], 3)} m (n={ro['depth_error_m']['n']}); "
                  f"classification accuracy {_fmt(ro['accuracy'])}.", "",
                  "| true \\ predicted | car | person/sign | missed |", "|---|---|---|---|",
                  f"| car | {m[0][0]} | {m[0][1]} | {m[0][2]} |",
                  f"| person/sign | {m[1][0]} | {m[1][1]} | {m[1][2]} |"]
    lines += ["", "## Timing per scene (s)", "", "| stage | median | mean | total | n |",
              "|---|---|---|---|---|"]
    for stage, t in doc["timing_s"].items():
        lines.append(f"| {stage} | {_fmt(t['median'])} | {_fmt(t['mean'])} | "
                     f"{_fmt(t['total'], 1)} | {t['n']} |")
    proj = doc.get("projection")
    if proj and proj["serial_s"]:
        verdict = {True: "met", False: "NOT met",
                   None: "not all scenarios measured"}[proj["meets_target"]]
        lines += ["", f"Projected full `paper` suite on {proj['workers']} workers: "
                  f"{proj['parallel_s'] / 60:.1f} min (target 10 min: {verdict}"
                  f"); dominant stage `{proj['dominant_stage']}` "
                  f"({proj['stage_s'][proj['dominant_stage']] / proj['serial_s']:.0%} of "
                  "the serial time)."]
        if proj.get("cpu_serial_s"):
            cpu = proj["cpu_stage_s"]
            lines.append(f"In CPU seconds: {proj['cpu_serial_s'] / proj['workers'] / 60:.1f} "
                         f"min on {proj['workers']} workers (simulate "
                         f"{cpu.get('simulate', 0.0):.0f} s, score "
                         f"{cpu.get('score', 0.0):.0f} s serial).")
    if doc["failed"]:
        lines += ["", "## Failed scenes", ""]
        for f in doc["failed"]:
            lines.append(f"- `{f['spec']}`: {f['error']}")
    if figures:
        lines += ["", "## Figures", ""]
        for fig in figures:
            name = Path(fig).name
            lines += [f"![{Path(fig).stem}](figures/{name})", ""]
    return "\n".join(lines) + "\n"


_BYSTANDER_TITLES = {
    "targets": "targets of these scenes (3-58 m)",
    "bystanders": "other cars, persons, signs",
    "bystanders_in_view": "- in range, mostly in view",
    "bystanders_beyond_passband": "- beyond the configuration's range",
    "bystanders_mostly_hidden": f"- mostly hidden (< {MOSTLY_HIDDEN_FRACTION:.0%} seen)",
}


def _bystander_table(summary: dict | None) -> list[str]:
    if not summary or not summary["n_scenes"]:
        return []
    lines = ["", "## Every object in view, as `metamoran run` ranges by default", "",
             f"{summary['n_scenes']} simulated depth scenes ranged with every car, person "
             "and stop sign an object, scored on the others too (the paper scores one "
             f"target per capture). Metamoran's depth; gross = more than {GROSS_ERROR_M:g} "
             "m off.", "",
             "| group | n | ranged | median / mean (m) | gross | monocular median (m) |",
             "|---|---|---|---|---|---|"]
    for name, title in _BYSTANDER_TITLES.items():
        g = summary["groups"][name]
        err, mono = g["depth_error_m"]["metamoran"], g["depth_error_m"]["monocular"]
        gross = "-" if g["gross_error_fraction"] is None else f"{g['gross_error_fraction']:.0%}"
        lines.append(f"| {title} | {g['n']} | {err['n']} | {_fmt(err['median'])} / "
                     f"{_fmt(err['mean'])} | {gross} | {_fmt(mono['median'])} |")
    return lines


def _confidence_lines(summary: dict | None) -> list[str]:
    if not summary or not summary.get("n"):
        return []
    auc = summary["auc_gross"]
    lines = ["", f"Metamoran's `confidence` over these {summary['n']} ranged objects "
             f"({summary['n_gross']} gross): ROC AUC for the gross ones "
             f"{_fmt(auc, 3) if auc is not None else 'n/a'}, Brier score "
             f"{_fmt(summary['brier'], 3)}.", "",
             "| confidence | n | mean confidence | within 2 m |", "|---|---|---|---|"]
    for b in summary["bins"]:
        lo, hi = b["confidence"]
        lines.append(f"| {lo:g}-{hi:g} | {b['n']} | {_fmt(b['mean_confidence'])} | "
                     f"{_fmt(b['within_2m_fraction'])} |")
    return lines


def _breakdown_table(breakdowns: dict) -> list[str]:
    lines = ["| group | " + " | ".join(METHOD_TITLES[m] for m in METHODS) + " |",
             "|---|" + "---|" * len(METHODS)]
    for groups in breakdowns.values():
        for group, summaries in groups.items():
            cells = [f"{_fmt(summaries[m]['median'])} / {_fmt(summaries[m]['mean'])} "
                     f"({summaries[m]['n']})" for m in METHODS]
            lines.append(f"| {group} | " + " | ".join(cells) + " |")
    return lines


def write_report(doc: dict, out_dir: str | PathLike, *, figures: bool = True) -> dict:
    """Write ``results.json``, ``figures/*.png`` and ``report.md`` atomically.

    Returns
    -------
    dict
        ``{"results": path, "report": path, "figures": [paths]}``.
    """
    from ..io.atomic import atomic_write_json, atomic_write_text

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    if figures:
        from .figures import write_figures

        paths = write_figures(doc, out / "figures")
    results = atomic_write_json(out / "results.json", doc)
    report = atomic_write_text(out / "report.md", render_markdown(doc, paths))
    return {"results": Path(results), "report": Path(report), "figures": paths}
