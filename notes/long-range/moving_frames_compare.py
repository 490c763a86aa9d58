"""Compare two `metamoran eval --only long-range-moving` runs (e.g. --moving-frames 1 and 2).

    python notes/long-range/moving_frames_compare.py RUN_A RUN_B

Per class: targets detected, farthest detected range, range error median; the targets
detected in one run only; and the detections that match no target (false alarms, or
duplicates of a target) in each run.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path


def _scenes(run: Path) -> dict:
    outcomes = json.loads((run / "outcomes.json").read_text())["outcomes"]
    scenes = {}
    for o in outcomes:
        if not o["ok"]:
            continue
        spec = o["spec"]
        scenes[(spec["seed"], spec["index"])] = o["result"]
    return scenes


def main(run_a: str, run_b: str) -> None:
    a, b = _scenes(Path(run_a)), _scenes(Path(run_b))
    rows = {}
    for key in sorted(a.keys() & b.keys()):
        for ra, rb in zip(a[key]["objects"], b[key]["objects"], strict=True):
            rows.setdefault(ra["label"], []).append((key, ra, rb))
    for label, entries in rows.items():
        print(f"{label}: {len(entries)} targets")
        for name, pick in (("A", 1), ("B", 2)):
            hits = [e[pick] for e in entries if e[pick]["detected"]]
            far = max((h["truth_depth_m"] for h in hits), default=float("nan"))
            errors = sorted(abs(h["range_error_m"]) for h in hits)
            med = errors[len(errors) // 2] if errors else float("nan")
            print(f"  {name}: detected {len(hits)}, farthest {far:.1f} m, "
                  f"median |range error| {med:.3f} m")
        for key, ra, rb in entries:
            if ra["detected"] != rb["detected"]:
                print(f"  scene {key} at {ra['truth_depth_m']:.1f} m: A {ra['detected']} "
                      f"({ra['snr_db']}), B {rb['detected']} ({rb['snr_db']})")
    for name, run in (("A", a), ("B", b)):
        extra = sum(r["n_detections"] - sum(o["detected"] for o in r["objects"])
                    for r in run.values())
        frames = sum(1 for _ in run.values())
        print(f"{name}: {extra} detections matching no target over {frames} scenes")
    for name, run in (("A", a), ("B", b)):
        moving_s = sorted(r["timing_s"]["moving"] for r in run.values())
        print(f"{name}: moving stage median {moving_s[len(moving_s) // 2]:.3f} s, "
              f"total {sum(moving_s):.1f} s")


if __name__ == "__main__":
    main(*sys.argv[1:3])
