"""``make demo``: simulate a cluttered scene, run the full pipeline, show the result.

Equivalent to::

    metamoran simulate depth-los --out OUT/captures --seed 7 --count 1
    metamoran run OUT/captures/<bundle> --out OUT/run

followed by a table of each object's depth from Metamoran, the two baselines and the
simulator's ground truth: ``truth.json`` for the scene's target, and
:func:`metamoran.sim.bundle.bystander_truths` for the other cars, persons and signs the
pipeline ranged (the whole object's nearest point: one cut by the image edge is ranged
on its part in view). Figures and ``result.json`` are in ``OUT/run``.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from .cli.main import main as metamoran
from .sim.bundle import bystander_truths


def _table(result: dict, truth: dict, others: dict[int, float]) -> str:
    truth_by_id = {o["id"]: o for o in truth.get("objects", [])}
    lines = [f"{'id':>3} {'label':<10} {'role':<7} {'status':<10} {'truth':>8} "
             f"{'metamoran':>10} {'naive':>8} {'monocular':>10}"]

    def fmt(value):
        return f"{value:.2f}" if isinstance(value, int | float) else "-"

    for obj in result["objects"]:
        base = obj.get("baselines", {})
        target = obj["id"] in truth_by_id
        true_depth = (truth_by_id[obj["id"]].get("depth_m") if target
                      else others.get(obj["id"]))
        lines.append(
            f"{obj['id']:>3} {obj['label']:<10} {'target' if target else 'other':<7} "
            f"{obj['status']:<10} {fmt(true_depth):>8} "
            f"{fmt(obj['depth_m']):>10} {fmt(base.get('naive_fusion_depth_m')):>8} "
            f"{fmt(base.get('monocular_depth_m')):>10}"
        )
    return "\n".join(lines)


def run_demo(out_dir: Path, *, scenario: str = "depth-los", seed: int = 7) -> int:
    """Simulate one capture of ``scenario`` and run Metamoran on it; returns exit code."""
    captures = out_dir / "captures"
    code = metamoran(["simulate", scenario, "--out", str(captures), "--seed", str(seed),
                      "--count", "1"])
    if code:
        return code
    bundles = sorted(p for p in captures.iterdir() if (p / "capture.json").is_file())
    bundle = bundles[-1]
    run_dir = out_dir / "run"
    code = metamoran(["run", str(bundle), "--out", str(run_dir)])
    if code:
        return code
    result = json.loads((run_dir / "result.json").read_text())
    truth_path = bundle / "truth.json"
    truth = json.loads(truth_path.read_text()) if truth_path.is_file() else {}
    others = {t.id: t.depth_m for t in bystander_truths(scenario, seed=seed, index=0)}
    print(f"\ncapture: {bundle}\nresult:  {run_dir / 'result.json'}")
    print(_table(result, truth, others))
    figures = sorted(p.name for p in run_dir.glob("*.png"))
    print(f"figures: {', '.join(figures)}")
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("demo_output"))
    parser.add_argument("--scenario", default="depth-los")
    parser.add_argument("--seed", type=int, default=7)
    args = parser.parse_args(argv)
    return run_demo(args.out, scenario=args.scenario, seed=args.seed)


if __name__ == "__main__":
    sys.exit(main())
