"""Old vs new full-suite projection on the same measured scenes (session 8).

Usage: python projection_compare.py OLD_SRC N_SCENES OUT.json [cold]

Runs the bench's stratified subset of N_SCENES once (2 Dask workers, fresh cache, each
worker warmed up on the bench's ``WARM_UP_SPEC`` unless ``cold``), then
projects the whole ``paper`` suite from those records with this tree's
``project_full_suite`` and with the one under OLD_SRC (imported from its file), so the
two projections differ only in how they weight the records.
"""

import importlib.util
import json
import sys
import tempfile
import time
from pathlib import Path

from metamoran.eval.report import project_full_suite
from metamoran.eval.runner import run_scenes
from metamoran.eval.scene import evaluate_scene, scores_bystanders
from metamoran.eval.suite import interleave_strata, paper_suite, stratified_subset


def _old_projection(old_src: str):
    spec = importlib.util.spec_from_file_location(  # relative imports: this tree's
        "metamoran.eval._old_report", f"{old_src}/metamoran/eval/report.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.project_full_suite


def main(old_src: str, n_scenes: int, out: str, cold: bool) -> None:
    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))
    from bench_eval_paper_suite import WARM_UP_SPEC

    specs = interleave_strata(stratified_subset(paper_suite(), n_scenes))
    with tempfile.TemporaryDirectory(prefix="proj-") as cache:
        start = time.perf_counter()
        outcomes = run_scenes(specs, evaluate_scene, cache, workers=2, progress=False,
                              version="proj",
                              warm_up_spec=None if cold else WARM_UP_SPEC)
        wall_s = time.perf_counter() - start
    records = [o.result for o in outcomes if o.ok]
    new, old = project_full_suite(records), _old_projection(old_src)(records)
    doc = {"n_scenes": len(specs), "wall_s": wall_s, "cold": cold,
           "scene_s": {f"{o.spec['scenario']}/{o.spec.get('index')}":
                       o.result["timing_s"]["scene"] for o in outcomes if o.ok},
           "n_every_object": sum(scores_bystanders(s) for s in specs),
           "new": {k: new[k] for k in ("parallel_s", "cpu_serial_s", "approximated")},
           "old": {k: old[k] for k in ("parallel_s", "cpu_serial_s")}}
    json.dump(doc, open(out, "w"), indent=1)
    print(json.dumps(doc))


if __name__ == "__main__":
    main(sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4:] == ["cold"])
