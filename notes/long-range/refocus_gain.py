"""How much an acceleration (Doppler-rate) search in slow time adds to the swaying walker's
single-frame coherent peak (notes/long-range.md, Session 13).

    PYTHONPATH=src python notes/long-range/refocus_gain.py SEEDS RANGES
    PYTHONPATH=src python notes/long-range/refocus_gain.py 1,2,3 100,150,175,230,240

Per (seed, range), the walker alone (noise-free frame 0, rectangular windows), the largest
cell of the detector's beam-power map (``_beam_powers``) over the exact per-beam noise, dB:
``sway`` as simulated; ``sway_acc`` the best over accelerations -8..8 m/s^2 (1 m/s^2 steps)
of the same map after multiplying the slow-time samples by exp(-j 2 pi a t^2 / lambda)
(t from the frame's middle, loop time only); ``frozen`` the session-11 walker (each
centre at its time-0 velocity for the whole frame); ``rigid`` every centre at the body's
velocity (one Doppler line).
"""
import dataclasses
import json
import sys

import numpy as np

from metamoran.fusion.moving.beams import _beam_powers
from metamoran.radar.array import mmwcas_array
from metamoran.radar.processing import doppler_fft, range_fft, remove_static_clutter
from metamoran.sim.link_budget import noise_std_counts
from metamoran.sim.radar_signal import simulate_scene
from metamoran.sim.scenarios import make_scene, scene_config

ARRAY = mmwcas_array()

def rigid(target):
    s = target.scatterers
    still = dataclasses.replace(s, sway_m=np.zeros_like(s.sway_m))
    return dataclasses.replace(target, scatterers=still)


def frozen(target):
    s = target.scatterers
    return dataclasses.replace(target, scatterers=dataclasses.replace(
        s, velocities_mps=s.velocities_at(np.zeros(1))[:, 0], sway_m=np.zeros_like(s.sway_m)))

def peak(clean, config, accels):
    rf = remove_static_clutter(range_fft(clean, window="boxcar"), axis=0)
    sigma2 = noise_std_counts(config.sample_rate_hz, config.rx_gain_db) ** 2
    norm = 192 * sigma2 * config.n_samples * config.n_loops
    t = np.arange(config.n_loops) * config.loop_period_s
    t = t - t.mean()
    out = {}
    for a in accels:
        ph = np.exp(-1j * 2 * np.pi * a / config.wavelength_m * t**2).astype(np.complex64)
        spec = doppler_fft(rf * ph[:, None, None, None], window="boxcar", axis=0)
        out[float(a)] = float(10 * np.log10(_beam_powers(spec, config, ARRAY).max() / norm))
    return out

accels = np.arange(-8, 8.01, 1.0)
for seed in map(int, sys.argv[1].split(",")):
    for r in map(float, sys.argv[2].split(",")):
        scene = make_scene("long-range-moving", seed=seed, label="person", distance_m=r)
        config = scene_config(scene)
        target = next(o for o in scene.objects if o.instance_id == scene.meta["target_id"])
        res = {}
        for name, obj in (("sway", target), ("frozen", frozen(target)), ("rigid", rigid(target))):
            only = type(scene)(objects=(obj,), ground_z_m=scene.ground_z_m, meta=scene.meta)
            clean = simulate_scene(only, config=config, array=ARRAY, n_frames=1, noise=False,
                                   quantize=False)[0]
            p = peak(clean, config, [float(x) for x in accels] if name == "sway" else [0.0])
            res[name] = p
        best_a = max(res["sway"], key=res["sway"].get)
        row = {name: round(res[name][0.0], 2) for name in ("rigid", "frozen", "sway")}
        print(json.dumps(dict(seed=seed, r=r, **row, sway_acc=round(res["sway"][best_a], 2),
                              best_a=float(best_a))), flush=True)
