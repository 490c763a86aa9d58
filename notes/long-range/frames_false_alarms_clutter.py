"""Noise-only false alarms of detect_moving with 1, 2 and 4 frames on long-range-moving scenes
whose target is removed (static clutter, ground, thermal noise, int16 quantisation)."""
import sys, json, time
import numpy as np
from metamoran.fusion.moving import detect_moving
from metamoran.radar.array import mmwcas_array
from metamoran.sim.radar_signal import simulate_scene
from metamoran.sim.scenarios import make_scene, scene_config
array = mmwcas_array()
seeds = range(int(sys.argv[1]), int(sys.argv[2]))
nf = int(sys.argv[3])
for seed in seeds:
    scene = make_scene("long-range-moving", seed=seed, label="person", distance_m=250.0)
    objs = tuple(o for o in scene.objects if o.instance_id != scene.meta["target_id"])
    scene = type(scene)(objects=objs, ground_z_m=scene.ground_z_m, meta=scene.meta)
    config = scene_config(scene).with_(n_frames=nf)
    t = time.process_time()
    cubes = simulate_scene(scene, config=config, array=array, n_frames=nf, seed=1000 + seed)
    out = {"seed": seed}
    for k in sorted({1, 2, nf}):
        if k > nf: continue
        dets = detect_moving(cubes[:k] if k > 1 else cubes[0], config, array)
        out[f"f{k}"] = [(round(d.range_m, 1), round(d.snr_db, 1), d.frames_integrated, d.doppler_integrated) for d in dets]
    out["cpu_s"] = round(time.process_time() - t, 1)
    print(json.dumps(out), flush=True)
