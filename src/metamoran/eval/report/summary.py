""":func:`summarize`: the runner's outcomes as the results document, one private helper
per entry (headline depth and imaging errors, breakdowns per object / LOS-PLOS / range
bucket, bystanders, confidence, long-range static and moving detection, radar-only,
reflectivity and orientation ratios, timing).
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Sequence

import numpy as np

from ...fusion.confidence import GROSS_ERROR_M
from ..metrics import error_summary
from ..scene import spec_moving_frames
from .comparison import compare_with_paper
from .definitions import (
    METHODS,
    MOSTLY_HIDDEN_FRACTION,
    RANGE_BUCKETS_M,
    STATIC_DETECTION_TOLERANCE_CELLS,
)
from .projection import project_full_suite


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


def _moving_frames_entry(outcomes: Sequence) -> dict:
    """``{"moving_frames": N}`` when the run's moving detector integrated ``N > 1``
    frames (``metamoran eval --moving-frames``); empty for the one-frame default."""
    frames = sorted({spec_moving_frames(o.spec) for o in outcomes if "capture" not in o.spec})
    if not frames or frames == [1]:
        return {}
    return {"moving_frames": frames[0] if len(frames) == 1 else frames}
