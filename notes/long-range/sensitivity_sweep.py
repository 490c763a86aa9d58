"""``sweep_detection_range`` of the old and new ``fusion.moving`` on cached frames (Session 4).

Usage (from the tree root, after ``sensitivity_frames.py FRAMES``; OLD_ROOT as in
``sensitivity_compare.py``)::

    PYTHONPATH=src python notes/long-range/sensitivity_sweep.py OLD_ROOT FRAMES
"""

from __future__ import annotations

import json
import pickle
import sys

GRIDS = {"person": list(range(150, 261, 10)), "car": [300, 305, 310], "stop sign": [298, 305]}


def main(old_root: str, frames: str) -> None:
    sys.path.insert(0, old_root)
    import metamoran_old.fusion.moving as old

    from metamoran.fusion import moving as new

    def cached(label: str, range_m: float, seed: int):
        with open(f"{frames}/{label.replace(' ', '_')}_{range_m:g}_{seed}.pkl", "rb") as handle:
            return pickle.load(handle)

    for name, module in (("old", old), ("new", new)):
        for label, ranges in GRIDS.items():
            sweep = module.sweep_detection_range(ranges, labels=(label,), seeds=(1, 2),
                                                 simulate=cached)[label].to_dict()
            keys = ("range_m", "detection_rate", "median_snr_db", "max_detection_range_m")
            print(name, label, json.dumps({k: sweep[k] for k in keys}), flush=True)


if __name__ == "__main__":
    main(*sys.argv[1:3])
