"""Benchmark ``eval_paper_suite``: a reduced stratified ``paper`` suite on Dask.

Runs a stratified subset of the ``paper`` suite (16 scenes by default, environment
variable ``METAMORAN_BENCH_EVAL_SCENES``) on a 2-process ``LocalCluster`` in a fresh
cache, and reports the wall seconds per scene, the projected time of the full suite
(:func:`metamoran.eval.report.project_full_suite`: per-scenario mean scene time times the
suite's scene counts, over 2 workers) against the 10-minute target, and the stage that
dominates (simulation or a pipeline stage of ``timing_s``).
"""

from __future__ import annotations

import os
import tempfile
import time

from harness import record
from metamoran.eval.report import project_full_suite
from metamoran.eval.runner import run_scenes
from metamoran.eval.scene import evaluate_scene
from metamoran.eval.suite import interleave_strata, paper_suite, stratified_subset

N_SCENES = int(os.environ.get("METAMORAN_BENCH_EVAL_SCENES", "16"))
WORKERS = 2
TARGET_FULL_SUITE_S = 600.0
"""Target: the whole ``paper`` suite in 10 minutes on this 2-core machine (issue 6)."""


def run() -> list[dict]:
    specs = interleave_strata(stratified_subset(paper_suite(), N_SCENES))
    with tempfile.TemporaryDirectory(prefix="bench-eval-") as cache:
        start = time.perf_counter()
        outcomes = run_scenes(specs, evaluate_scene, cache, workers=WORKERS, progress=False,
                              version="bench")
        wall_s = time.perf_counter() - start
    records = [o.result for o in outcomes if o.ok]
    projection = project_full_suite(records, workers=WORKERS)
    return [record(
        "eval_paper_suite", wall_s / len(specs),
        n_scenes=len(specs), n_failed=len(outcomes) - len(records), workers=WORKERS,
        wall_s=wall_s, projected_full_suite_s=projection["parallel_s"],
        target_full_suite_s=TARGET_FULL_SUITE_S,
        meets_target=projection["parallel_s"] <= TARGET_FULL_SUITE_S,
        dominant_stage=projection["dominant_stage"],
        projected_stage_s={k: round(v, 1) for k, v in projection["stage_s"].items()},
        unmeasured_scenarios=projection["unmeasured"],
    )]
