""":func:`compare_with_paper`: every headline number beside the paper's, and where ours
falls short, why, derived from the data.
"""

from __future__ import annotations

from .definitions import METHOD_TITLES, METHODS, PAPER, RANGE_BUCKETS_M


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
                     _why_range(static, PAPER["static_car_range_m"]),
                     tried=bool(static.get("n"))))
    for label, paper_range in PAPER["moving_range_m"].items():
        entry = doc["moving"]["by_label"].get(label)
        rows.append(_row(f"moving {label} detected to (m)",
                         entry["max_detected_range_m"] if entry else None, paper_range,
                         "higher", _why_range(entry, paper_range) if entry else
                         "no moving scene of this class in the run",
                         tried=bool(entry and entry.get("n"))))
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


def _row(quantity, ours, paper, better, why, *, is_ours=True, tried=False) -> dict:
    """One row; ``tried``: scenes for this number ran, so no number (nothing detected at
    all) is a miss, not a gap in the run."""
    meets = False if tried and ours is None else None
    if ours is not None:
        if better == "lower":
            meets = ours <= paper
        elif better == "higher":
            meets = ours >= paper
        else:  # a physical ratio: within a factor of 2 of the paper's measurement
            meets = paper / 2 <= ours <= paper * 2
    if not is_ours:
        meets, why = None, "baseline (reproduced, not a target)"
    elif meets or meets is None:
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
