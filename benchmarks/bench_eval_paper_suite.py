"""Benchmark ``eval_paper_suite``: a reduced stratified ``paper`` suite on Dask.

Runs a stratified subset of the ``paper`` suite (16 scenes by default, environment
variable ``METAMORAN_BENCH_EVAL_SCENES``; every scenario is represented from 7 scenes
on) on a 2-process ``LocalCluster`` in a fresh cache, each worker first evaluating
one warm-up scene (:data:`WARM_UP_SPEC`, not timed per scene), and reports:

- ``median_s``: wall seconds per scene of the whole run (cluster start-up and warm-up
  included);
- ``projected_full_suite_s``: the whole suite's wall time on 2 workers
  (:func:`metamoran.eval.report.project_full_suite`: per-scenario mean scene time times
  the suite's scene counts), against the 10-minute target, and
  ``projected_full_suite_cpu_s``, the same from the workers' CPU seconds (what the
  suite costs without the other users of a shared machine);
- ``projected_stage_s`` (wall) and ``projected_stage_cpu_s`` (``simulate`` / ``score``)
  serial seconds per stage, the dominant stage, and the mean CPU seconds per scene of
  each scenario measured (``cpu_s_per_scene``).
"""

from __future__ import annotations

import os
import tempfile
import time
from collections import defaultdict

import numpy as np

from harness import record
from metamoran.eval.report import project_full_suite
from metamoran.eval.runner import run_scenes
from metamoran.eval.scene import evaluate_scene
from metamoran.eval.suite import interleave_strata, paper_suite, stratified_subset

N_SCENES = int(os.environ.get("METAMORAN_BENCH_EVAL_SCENES", "16"))
WORKERS = 2
WARM_UP_SPEC = {"scenario": "depth-plos", "seed": 97, "index": 4}
"""Scene each worker evaluates before the timed ones: a depth scene that ranges every
object (camera, clutter, fusion, bystander truth) on a seed the suite does not use, so
the first timed scene on a worker does not carry its imports and first-call costs (over
16 scenes those were projected onto whole scenarios)."""
TARGET_FULL_SUITE_S = 600.0
"""Target: the whole ``paper`` suite in 10 minutes on this 2-core machine (issue 6)."""


def run() -> list[dict]:
    specs = interleave_strata(stratified_subset(paper_suite(), N_SCENES))
    with tempfile.TemporaryDirectory(prefix="bench-eval-") as cache:  # fresh: no hits
        cpu_start, start = time.process_time(), time.perf_counter()
        outcomes = run_scenes(specs, evaluate_scene, cache, workers=WORKERS, progress=False,
                              version="bench", warm_up_spec=WARM_UP_SPEC)
        wall_s = time.perf_counter() - start
        driver_cpu_s = time.process_time() - cpu_start
    records = [o.result for o in outcomes if o.ok]
    projection = project_full_suite(records, workers=WORKERS)
    per_scenario = defaultdict(list)
    for r in records:
        per_scenario[r["scenario"]].append(r.get("cpu_s", {}).get("scene", float("nan")))
    cpu_parallel_s = (None if projection["cpu_serial_s"] is None
                      else projection["cpu_serial_s"] / WORKERS)
    return [record(
        "eval_paper_suite", wall_s / len(specs),
        n_scenes=len(specs), n_failed=len(outcomes) - len(records), workers=WORKERS,
        wall_s=round(wall_s, 2), driver_cpu_s=round(driver_cpu_s, 2),
        projected_full_suite_s=round(projection["parallel_s"], 1),
        projected_full_suite_cpu_s=None if cpu_parallel_s is None else round(cpu_parallel_s, 1),
        target_full_suite_s=TARGET_FULL_SUITE_S,
        meets_target=projection["parallel_s"] <= TARGET_FULL_SUITE_S,
        dominant_stage=projection["dominant_stage"],
        projected_stage_s={k: round(v, 1) for k, v in projection["stage_s"].items()},
        projected_stage_cpu_s={k: round(v, 1) for k, v in
                               (projection["cpu_stage_s"] or {}).items()},
        cpu_s_per_scene={k: round(float(np.mean(v)), 2) for k, v in per_scenario.items()},
        unmeasured_scenarios=projection["unmeasured"],
        load_average_1min=round(os.getloadavg()[0], 2),
    )]
