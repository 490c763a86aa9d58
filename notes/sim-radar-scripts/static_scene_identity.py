"""Dump the scatterers (positions, amplitudes, velocities) of depth-los, depth-plos,
radar-only and long-range-moving (car) scenes, to compare two code versions:

    python notes/sim-radar-scripts/static_scene_identity.py dump NEW.pkl
    PYTHONPATH=OLD_TREE/src python notes/sim-radar-scripts/static_scene_identity.py dump OLD.pkl
    python notes/sim-radar-scripts/static_scene_identity.py compare OLD.pkl NEW.pkl

(session 12: all 178 objects equal between 9965b18 and the swaying-gait code).
"""
import pickle
import sys

import numpy as np

SCENES = [("depth-los", dict(seed=41)), ("depth-plos", dict(seed=42)),
          ("radar-only", dict(seed=1)), ("long-range-moving", dict(seed=1))]


def dump(path):
    from metamoran.sim.scenarios import make_scene

    out = {}
    for name, options in SCENES:
        for k in range(3):
            if name == "long-range-moving":
                scene = make_scene(name, **options, label="car", distance_m=200.0)
            else:
                scene = make_scene(name, **options, index=k)
            for obj in scene.objects:
                s = obj.scatterers
                out[(name, k, obj.instance_id)] = (obj.label, s.positions_m, s.sqrt_rcs_m,
                                                   s.velocities_mps)
    with open(path, "wb") as f:
        pickle.dump(out, f)


def compare(old_path, new_path):
    with open(old_path, "rb") as f:
        old = pickle.load(f)
    with open(new_path, "rb") as f:
        new = pickle.load(f)
    assert old.keys() == new.keys()
    differ = [k for k in old if not all(np.array_equal(a, b)
                                        for a, b in zip(old[k][1:], new[k][1:], strict=True))]
    labels = sorted({v[0] for v in old.values()})
    print(f"{len(old)} objects ({', '.join(labels)}); differ: {len(differ)} {differ}")


if __name__ == "__main__":
    if sys.argv[1] == "dump":
        dump(sys.argv[2])
    else:
        compare(sys.argv[2], sys.argv[3])
