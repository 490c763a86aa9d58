""":func:`project_full_suite`: the time of the whole suite projected from the scenes a run
measured, weighted by the suite's scenario counts, against its 600 s target.
"""

from __future__ import annotations

from collections import Counter, defaultdict

import numpy as np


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
    from ..scene import scores_bystanders
    from ..suite import SUITES, paper_suite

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
