"""Link budget of a moving target on ``long-range-moving`` (notes/long-range.md, Session 3).

Usage (from the tree root)::

    PYTHONPATH=src python notes/long-range/person_budget.py LABEL SEEDS RANGES OUT.json [free]
    PYTHONPATH=src python notes/long-range/person_budget.py person 1,2 100,110,120 out.json

With ``free`` the target's ground-bounce entries are dropped (the target in free space).

Per (seed, range), one JSON line on stdout and one record in OUT.json:

- ``peak_db``: largest cell of the detector's own beam-power map (``_beam_powers``: max over
  the 12 aliasing hypotheses, all 192 channels) of the target-only, noise-free frame, over
  the exact per-beam noise ``192 sigma^2 N_samples N_loops`` (rectangular windows, as the
  detector); ``energy_db`` the sum over Doppler at the peak's (range, beam);
  ``top{1,3,5}_share`` the strongest 1/3/5 Doppler lines' share of that energy.
- ``detected`` / ``det_snr_db``: ``detect_moving`` on the target-only frame plus the scene's
  own thermal noise draw. The scene's static clutter is left out: the mean over loops
  removes it exactly (checked on full scenes: same SNR to 0.01 dB).
- ``groups``: per body segment (one velocity = one Doppler line), the coherent sum
  ``|sum_i sqrt(sigma_i) exp(-j 4 pi r_i / lambda)|^2`` of its direct entries
  (``sigma_free_dbsm``) and of all entries including the ground-bounce ones
  (``sigma_bounce_dbsm``), and the power-weighted height of its direct entries.
"""

from __future__ import annotations

import dataclasses
import json
import sys
import time

import numpy as np

from metamoran.fusion import moving
from metamoran.fusion.moving.beams import _beam_powers
from metamoran.radar.array import mmwcas_array
from metamoran.radar.processing import doppler_fft, range_fft, remove_static_clutter
from metamoran.sim.link_budget import noise_std_counts
from metamoran.sim.radar_signal import simulate_scene
from metamoran.sim.scatterers import ScattererSet
from metamoran.sim.scenarios import make_scene, scene_config

ARRAY = mmwcas_array()
MATCH_AZIMUTH_RAD = np.deg2rad(1.5)  # as sweep_detection_range
MATCH_RANGE_M = 3.0


def _db(x: float) -> float:
    return float(10 * np.log10(x + 1e-30))


def _segment_groups(scene, target) -> list[dict]:
    s = target.scatterers
    pos, amp = np.asarray(s.positions_m), np.asarray(s.sqrt_rcs_m)
    dist = np.linalg.norm(pos, axis=1)
    direct = pos[:, 2] > scene.ground_z_m  # image and mixed-path entries lie below it
    wavelength_m = scene_config(scene).wavelength_m
    phasor = amp * np.exp(-4j * np.pi * dist / wavelength_m) * (dist.min() / dist) ** 2
    _, group = np.unique(np.round(np.asarray(s.velocities_mps), 4), axis=0,
                         return_inverse=True)
    out = []
    for g in np.unique(group):
        m = group.reshape(-1) == g
        weights = np.abs(amp[m & direct]) ** 2
        out.append(dict(
            n=int(m.sum()), n_direct=int((m & direct).sum()),
            sigma_free_dbsm=_db(abs(phasor[m & direct].sum()) ** 2),
            sigma_bounce_dbsm=_db(abs(phasor[m].sum()) ** 2),
            height_m=float(np.average(pos[m & direct, 2], weights=weights)) - scene.ground_z_m,
        ))
    return out


def _without_ground_bounce(scene, target):
    s = target.scatterers
    keep = np.asarray(s.positions_m)[:, 2] > scene.ground_z_m
    direct = ScattererSet(np.asarray(s.positions_m)[keep], np.asarray(s.sqrt_rcs_m)[keep],
                          np.asarray(s.velocities_mps)[keep])
    return dataclasses.replace(target, scatterers=direct)


def _frame(label: str, seed: int, range_m: float, *, free_space: bool = False) -> dict:
    t0 = time.process_time()
    scene = make_scene("long-range-moving", seed=seed, label=label, distance_m=range_m)
    config = scene_config(scene)
    target = next(o for o in scene.objects if o.instance_id == scene.meta["target_id"])
    if free_space:
        target = _without_ground_bounce(scene, target)
    only = type(scene)(objects=(target,), ground_z_m=scene.ground_z_m, meta=scene.meta)
    empty = type(scene)(objects=(), ground_z_m=scene.ground_z_m, meta=scene.meta)
    clean = simulate_scene(only, config=config, array=ARRAY, n_frames=1, noise=False,
                           quantize=False)[0]
    noise = simulate_scene(empty, config=config, array=ARRAY, n_frames=1, seed=seed,
                           noise=True, quantize=False)[0]
    spectrum = doppler_fft(remove_static_clutter(range_fft(clean, window="boxcar"), axis=0),
                           window="boxcar", axis=0)
    _, n_tx, n_rx, _ = spectrum.shape
    sigma2 = noise_std_counts(config.sample_rate_hz, config.rx_gain_db) ** 2
    powers = _beam_powers(spectrum, config, ARRAY) / (
        n_tx * n_rx * sigma2 * config.n_samples * config.n_loops)
    _, range_bin, beam = np.unravel_index(np.argmax(powers), powers.shape)
    line = np.sort(powers[:, range_bin, beam])[::-1]
    pos = np.asarray(target.scatterers.positions_m)
    pos = pos[pos[:, 2] > scene.ground_z_m]
    truth_m = float(np.linalg.norm(pos, axis=1).min())
    azimuth = np.arctan2(pos[:, 0], pos[:, 1])
    matched = [
        det for det in moving.detect_moving(clean + noise, config, ARRAY)
        if abs(det.range_m - truth_m) <= MATCH_RANGE_M
        and azimuth.min() - MATCH_AZIMUTH_RAD <= det.azimuth_rad
        <= azimuth.max() + MATCH_AZIMUTH_RAD
    ]
    best = max(matched, key=lambda det: det.snr_db) if matched else None
    return dict(
        label=label, seed=seed, range_m=range_m, truth_m=truth_m, free_space=free_space,
        peak_db=_db(line[0]), energy_db=_db(line.sum()),
        top1_share=float(line[0] / line.sum()), top3_share=float(line[:3].sum() / line.sum()),
        top5_share=float(line[:5].sum() / line.sum()),
        detected=best is not None, det_snr_db=None if best is None else float(best.snr_db),
        det_integrated=None if best is None else best.doppler_integrated,
        groups=_segment_groups(scene, target), cpu_s=time.process_time() - t0,
    )


def main(argv: list[str]) -> None:
    label, seeds, ranges, out_path = argv[:4]
    free_space = argv[4:] == ["free"]
    records = []
    for seed in (int(s) for s in seeds.split(",")):
        for range_m in (float(r) for r in ranges.split(",")):
            record = _frame(label, seed, range_m, free_space=free_space)
            print(json.dumps({k: v for k, v in record.items() if k != "groups"}), flush=True)
            records.append(record)
    with open(out_path, "w") as handle:
        json.dump(records, handle, indent=1)


if __name__ == "__main__":
    main(sys.argv[1:])
