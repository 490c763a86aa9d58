"""The counter-case of the Doppler-depth rule (session 8): a static target with a
walker added in its span, `OFFSET_M` behind it (negative: in front), walking radially
at 1.4 m/s. The walker is an ordinary scene object (the camera segments it where it is
visible; it is not of interest), so the scene stays physically honest; only its
presence is constructed.

mover_behind_static.py OUT.json OFFSET_M SCENARIO:SEED:INDEX ...   (PYTHONPATH=src)

Rows: the target's truth and result (status, depth, notes) and whether its depth came
from a Doppler detection.
"""
import json
import sys

import numpy as np

import metamoran.sim.bundle as bundle
from metamoran.fusion.pipeline import run_pipeline
from metamoran.sim import scenarios
from metamoran.sim.scene import Scene

WALKER_SPEED_MPS = 1.4
"""A walker's pace (REFERENCE.md: pedestrians 1-1.5 m/s)."""

def walker_added(make_scene, offset_m: float):
    """``make_scene`` with a walker added ``offset_m`` behind each scene's target (negative:
    in front), on its line of sight, walking radially at :data:`WALKER_SPEED_MPS`."""

    def with_walker(name, *, seed, index=0, **kwargs):
        scene = make_scene(name, seed=seed, index=index, **kwargs)
        target = next(o for o in scene.objects if o.instance_id == scene.meta["target_id"])
        centre = np.asarray(target.scatterers.positions_m).reshape(-1, 3).mean(axis=0)
        direction = centre[:2] / np.linalg.norm(centre[:2])
        xy = centre[:2] + offset_m * direction
        rng = np.random.default_rng([int(seed), int(index), 777])
        walker = scenarios._build(
            scenarios.obj_builders.make_person, max(o.instance_id for o in scene.objects) + 1,
            scenarios._ground_point(*xy), lam=bundle.scene_config(scene).wavelength_m,
            rng=rng, yaw_rad=float(np.arctan2(direction[0], direction[1])),
            velocity_mps=WALKER_SPEED_MPS * np.array([direction[0], direction[1], 0.0]),
            of_interest=False)
        return Scene(scene.objects + (walker,), ground_z_m=scene.ground_z_m,
                     name=scene.name, meta=scene.meta)

    return with_walker


def main(argv):
    bundle.make_scene = walker_added(scenarios.make_scene, float(argv[2]))
    rows = []
    for item in argv[3:]:
        scen, seed, idx = item.split(":")
        cap = bundle.simulated_capture(scen, seed=int(seed), index=int(idx), image=False)
        truth = cap.truth[0]
        res = run_pipeline(cap)
        obj = next((o for o in res.objects if o.id == truth.id), None)
        row = {"item": item, "label": truth.label, "truth_m": truth.depth_m,
               "status": None if obj is None else obj.status,
               "depth_m": None if obj is None else obj.depth_m,
               "doppler": bool(obj and any(n.startswith("depth from Doppler")
                                           for n in obj.notes)),
               "static": None if obj is None else obj.diagnostics.get("static_choice"),
               "confidence": None if obj is None else obj.confidence,
               "n_moving": len(res.moving)}
        rows.append(row)
        print(row, flush=True)
    json.dump(rows, open(argv[1], "w"), indent=1)


if __name__ == "__main__":
    main(sys.argv)
