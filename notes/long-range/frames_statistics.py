"""Two-frame non-coherent integration of the moving detector's statistics: margin vs one frame."""
import sys, json, math
import numpy as np
from metamoran.radar.array import mmwcas_array
from metamoran.radar.cfar import max_exponential_sum_threshold
from metamoran.radar.processing import range_bin_to_m
from metamoran.sim.radar_signal import simulate_scene
from metamoran.sim.scenarios import make_scene, scene_config
from metamoran.fusion.moving.spectrum import _check_cube, _moving_spectrum
from metamoran.fusion.moving.beams import _beam_noise_power, _beam_powers
from metamoran.fusion.moving.coherent import _allowed_cells
from metamoran.fusion.moving.integrated import _gait_window_bins, _n_windows

label = sys.argv[1]; seeds = [int(s) for s in sys.argv[2].split(',')]
ranges = [float(r) for r in sys.argv[3].split(',')]
nf = int(sys.argv[4]) if len(sys.argv) > 4 else 2
array = mmwcas_array()
rows = []
for r in ranges:
    for seed in seeds:
        scene = make_scene("long-range-moving", seed=seed, label=label, distance_m=r)
        config = scene_config(scene).with_(n_frames=nf)
        target = next(o for o in scene.objects if o.instance_id == scene.meta["target_id"])
        pos = np.asarray(target.scatterers.positions_m)
        truth = float(np.linalg.norm(pos, axis=1).min())
        cubes = simulate_scene(scene, config=config, array=array, n_frames=nf, seed=seed)
        per = []
        for f in range(nf):
            cube = _check_cube(cubes[f], config, array)
            spec = _moving_spectrum(cube, range_window="boxcar", doppler_window="boxcar")
            nd, ntx, nrx, nr = spec.shape
            L = len(config.tx_order)
            p = _beam_powers(spec, config, array, fft_order=True)
            p /= _beam_noise_power(p, L)[None, :, None].astype(np.float32)
            per.append(p)
        allowed = _allowed_cells((nd, nr), config, min_range_m=1.0, zero_doppler_guard_bins=0)
        nb = per[0].shape[-1]
        W = _gait_window_bins(config, nd, 1.5)
        rng_m = range_bin_to_m(np.arange(nr), config, nr)
        near = np.abs(rng_m - truth - 1.0) < 3.0
        open_rows = allowed.any(axis=1)
        def stats(p, k):
            coh = p.max(axis=-1) * allowed
            masked = p * open_rows[:, None, None]
            pad = np.concatenate([masked, masked[:W - 1]], 0)
            c = np.cumsum(pad, 0, dtype=np.float64); c = np.concatenate([np.zeros((1, nr, nb)), c], 0)
            sums = (c[W:] - c[:-W])[:nd]
            tau_c = max_exponential_sum_threshold(0.01 / (int(allowed.sum()) * nb), n_integrated=k, n_max=L)
            tau_i = max_exponential_sum_threshold(0.01 / (_n_windows(W, nd) * nr * nb), n_integrated=W * k, n_max=L)
            return (10*math.log10(coh[:, near].max() / tau_c), 10*math.log10(sums[:, near].max() / tau_i))
        row = {"range_m": r, "seed": seed, "truth_m": truth}
        open_d = int(open_rows.sum())
        dmax = [(p * open_rows[:, None, None]).max(axis=0) for p in per]  # (range, beam)
        for k in range(1, nf + 1):
            tau = max_exponential_sum_threshold(0.01 / (nr * nb), n_integrated=k, n_max=L * open_d)
            row[f"dmax{k}"] = 10 * math.log10(sum(dmax[:k])[near].max() / tau)
        for f in range(nf):
            row[f"f{f}"] = stats(per[f], 1)
        for k in range(2, nf + 1):
            row[f"sum{k}"] = stats(sum(per[:k]), k)
        rows.append(row); print(json.dumps(row), flush=True)
