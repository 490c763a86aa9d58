"""Timing of the long-range moving detector and of the radar-only mode (one frame each)."""

from __future__ import annotations

import numpy as np

from harness import median_seconds, record
from metamoran.fusion.moving import detect_moving
from metamoran.fusion.radar_only import radar_only_objects_from_cube
from metamoran.radar.array import mmwcas_array
from metamoran.radar.config import PRESETS


def _noise(config, array, rng) -> np.ndarray:
    shape = (config.n_loops, array.n_tx, array.n_rx, config.n_samples)
    return (rng.standard_normal(shape) + 1j * rng.standard_normal(shape)).astype(np.complex64)


def run() -> list[dict]:
    array = mmwcas_array()
    rng = np.random.default_rng(0)
    far = PRESETS["range-320m"]
    near = PRESETS["range-20m"]
    far_cube = _noise(far, array, rng)
    near_cube = _noise(near, array, rng)
    return [
        record(
            "detect_moving_range320m_64loops",
            median_seconds(lambda: detect_moving(far_cube, far, array), repeat=3),
            cube_shape=list(far_cube.shape),
        ),
        record(
            "radar_only_objects_range20m_64loops",
            median_seconds(
                lambda: radar_only_objects_from_cube(near_cube, near, array), repeat=3
            ),
            cube_shape=list(near_cube.shape),
        ),
    ]
