"""Old vs new ``detect_moving`` on the cached frames of ``sensitivity_frames.py`` (Session 4).

Usage (from the tree root; OLD_ROOT holds a copy of the old package renamed
``metamoran_old``: ``git archive HEAD src | tar -x -C OLD_ROOT`` then
``cp -r OLD_ROOT/src/metamoran OLD_ROOT/metamoran_old``)::

    PYTHONPATH=src python notes/long-range/sensitivity_compare.py \
        OLD_ROOT FRAMES PATTERN REPEATS OUT.json

Per frame, the two detectors run back to back ``REPEATS`` times in alternation (CPU time,
``time.process_time``; the median per detector is kept), the target matched as
``sweep_detection_range`` does (3 m, 1.5 deg), and the detection lists recorded.
"""

from __future__ import annotations

import glob
import json
import math
import pickle
import sys
import time

import numpy as np


def _matcher(module):
    """``_match_target`` of a single-file ``fusion.moving`` or of the package's ``sweep``."""
    return getattr(module, "_match_target", None) or module.sweep._match_target


def main(old_root: str, frames: str, pattern: str, repeats: str, out_path: str) -> None:
    sys.path.insert(0, old_root)
    import metamoran_old.fusion.moving as old

    from metamoran.fusion import moving as new

    records = []
    for path in sorted(glob.glob(f"{frames}/{pattern}*.pkl")):
        with open(path, "rb") as handle:
            f = pickle.load(handle)
        if isinstance(f, dict):
            cube, config, array, frame = f["cube"], f["config"], f["array"], None
        else:
            cube, config, array, frame = f.cube, f.config, f.array, f
        rec = {"file": path.rsplit("/", 1)[-1]}
        cpu = {"old": [], "new": []}
        for _ in range(int(repeats)):
            for name, module in (("old", old), ("new", new)):
                start = time.process_time()
                dets = module.detect_moving(cube, config, array)
                cpu[name].append(time.process_time() - start)
                rec[name + "_list"] = [[round(d.range_m, 2),
                                        round(math.degrees(d.azimuth_rad), 2),
                                        round(d.velocity_mps, 3), round(d.snr_db, 2),
                                        d.doppler_integrated] for d in dets]
                if frame is not None:
                    m = _matcher(module)(dets, frame, match_range_m=3.0,
                                         match_azimuth_rad=math.radians(1.5))
                    rec[name + "_det"] = None if m is None else [
                        round(m.snr_db, 2), m.doppler_integrated,
                        round(m.range_m - frame.truth_range_m, 3)]
        for name in cpu:
            rec[name + "_cpu_s"] = float(np.median(cpu[name]))
        print(json.dumps(rec), flush=True)
        records.append(rec)
    with open(out_path, "w") as handle:
        json.dump(records, handle, indent=1)


if __name__ == "__main__":
    main(*sys.argv[1:6])
