"""Timing of the moving-object detector (range-320m and depth-scene frames) and radar-only.

``detect_moving`` runs on every scene of the evaluation (pipeline ``moving_objects``);
with ``--moving-frames 2`` on two frames (``detect_moving_range320m_2frames_64loops``,
against one frame as its baseline).
Its map stage ``_beam_powers`` is compared with the previous implementation (one
position placement and FFT over the virtual ULA per aliasing integer, session 1),
kept here as the baseline. Wall-clock medians (``median_s``) and CPU medians
(``cpu_median_s``, ``time.process_time``) are both reported: the machine is shared.
"""

from __future__ import annotations

import functools
import math

import numpy as np
from scipy import fft as sp_fft

from harness import median_cpu_seconds, median_seconds, record
from metamoran.fusion.moving import detect_moving
from metamoran.fusion.moving.beams import _beam_powers, _tdm_correction
from metamoran.fusion.radar_only import radar_only_objects_from_cube
from metamoran.radar.array import mmwcas_array
from metamoran.radar.config import PRESETS
from metamoran.radar.processing import doppler_fft, range_fft, remove_static_clutter


def _noise(config, array, rng) -> np.ndarray:
    shape = (config.n_loops, array.n_tx, array.n_rx, config.n_samples)
    return (rng.standard_normal(shape) + 1j * rng.standard_normal(shape)).astype(np.complex64)


def _per_alias_fft_beam_max(spectrum, config, array) -> np.ndarray:
    """Session-1 map: per aliasing integer, placement over positions and an FFT."""
    grid = array.virtual_grid_index
    row0 = [t for t in range(array.n_tx) if np.all(grid[t, :, 1] == 0)]
    positions = grid[..., 0] - min(grid[t, :, 0].min() for t in row0)
    n_fft = int(2 ** math.ceil(math.log2(positions.max() + 1)))
    n_doppler, n_tx, n_rx, n_range = spectrum.shape
    measured_mps = (np.arange(n_doppler) - n_doppler // 2) * config.velocity_resolution_mps
    channels = np.ascontiguousarray(np.moveaxis(spectrum, 0, 2))  # (tx, rx, d, r)
    n_slots = len(config.tx_order)
    best = np.zeros((n_doppler, n_range), dtype=np.float32)
    ula = np.zeros((n_fft, n_doppler, n_range), dtype=np.complex64)
    for alias in range(-(n_slots // 2), n_slots - n_slots // 2):
        velocity = measured_mps + 2 * alias * config.max_velocity_mps
        correction = np.stack([_tdm_correction(v, config) for v in velocity]).astype(np.complex64)
        ula[:] = 0
        for t in range(n_tx):
            weight = correction[:, t][:, None]
            for r in range(n_rx):
                ula[positions[t, r]] += channels[t, r] * weight
        beams = sp_fft.fft(ula, axis=0)
        np.maximum(best, (beams.real**2 + beams.imag**2).max(axis=0), out=best)
    return best


def _moving_records(name: str, array, rng) -> list[dict]:
    config = PRESETS[name]
    cube = _noise(config, array, rng)
    spectrum = doppler_fft(remove_static_clutter(range_fft(cube, window="boxcar")), window="boxcar")
    key = name.replace("-", "")
    detect = functools.partial(detect_moving, cube, config, array)
    return [
        record(
            f"beam_powers_{key}_64loops",
            median_seconds(functools.partial(_beam_powers, spectrum, config, array), repeat=3),
            baseline="per-alias placement + FFT (session 1)",
            baseline_median_s=median_seconds(
                functools.partial(_per_alias_fft_beam_max, spectrum, config, array), repeat=3
            ),
            cube_shape=list(cube.shape),
        ),
        record(
            f"detect_moving_{key}_64loops",
            median_seconds(detect, repeat=3),
            cpu_median_s=median_cpu_seconds(detect, repeat=3),
            target_cpu_s=None if name == "range-320m" else 0.4,
            cube_shape=list(cube.shape),
        ),
    ]


def _two_frame_record(array, rng) -> dict:
    config = PRESETS["range-320m"]
    frames = np.stack([_noise(config, array, rng), _noise(config, array, rng)])
    two = functools.partial(detect_moving, frames, config, array)
    one = functools.partial(detect_moving, frames[0], config, array)
    return record(
        "detect_moving_range320m_2frames_64loops",
        median_seconds(two, repeat=3),
        cpu_median_s=median_cpu_seconds(two, repeat=3),
        baseline="the same detector on the first frame alone",
        baseline_median_s=median_seconds(one, repeat=3),
        cube_shape=list(frames.shape),
    )


def run() -> list[dict]:
    array = mmwcas_array()
    rng = np.random.default_rng(0)
    records = []
    for name in ("range-320m", "range-60m", "range-20m"):
        records += _moving_records(name, array, rng)
    records.append(_two_frame_record(array, rng))
    near = PRESETS["range-20m"]
    near_cube = _noise(near, array, rng)
    records.append(
        record(
            "radar_only_objects_range20m_64loops",
            median_seconds(
                functools.partial(radar_only_objects_from_cube, near_cube, near, array),
                repeat=3,
            ),
            cube_shape=list(near_cube.shape),
        )
    )
    return records
