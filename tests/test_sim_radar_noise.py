"""Thermal noise of the simulator: level, frame streams, independence."""

from __future__ import annotations

import numpy as np
import pytest

from metamoran.sim.radar_signal.receiver import _add_noise


def test_noise_power_is_std_squared_on_both_rails():
    cube = np.zeros((2, 64, 4096), np.complex64)
    _add_noise(cube, np.random.default_rng(3), 40.0)
    n = cube.size
    power = np.mean(np.abs(cube.astype(complex)) ** 2)
    # the mean of n |n|^2 values (exponential, sd = mean) is within 5 sd / sqrt(n)
    assert power == pytest.approx(40.0**2, rel=5 / np.sqrt(n))
    assert np.mean(cube.real.astype(float) ** 2) == pytest.approx(800.0, rel=7 / np.sqrt(n))
    assert np.mean(cube.imag.astype(float) ** 2) == pytest.approx(800.0, rel=7 / np.sqrt(n))
    assert abs(np.mean(cube.real.astype(float) * cube.imag)) < 5 * 800.0 / np.sqrt(n)


def test_each_frame_has_its_own_stream_and_frames_are_independent():
    full = np.zeros((3, 8, 1000), np.complex64)
    _add_noise(full, np.random.default_rng([5, 1]), 10.0)
    kept = np.zeros((2, 8, 1000), np.complex64)
    _add_noise(kept, np.random.default_rng([5, 1]), 10.0, frames=(2, 0), n_frames=3)
    assert kept[0].tobytes() == full[2].tobytes()
    assert kept[1].tobytes() == full[0].tobytes()
    flat = full.reshape(3, -1).astype(complex)
    n = flat.shape[1]
    for a, b in [(0, 1), (0, 2), (1, 2)]:
        correlation = abs(np.vdot(flat[a], flat[b])) / np.sqrt(
            np.vdot(flat[a], flat[a]).real * np.vdot(flat[b], flat[b]).real)
        assert correlation < 5 / np.sqrt(n)
    with pytest.raises(ValueError, match="frames"):
        _add_noise(kept, np.random.default_rng(0), 1.0, frames=(3, 0), n_frames=3)
