"""Static-clutter removal and the range-Doppler spectrum of one frame (paper Sec. 5.3).

The frame's shape is checked against the config and array, then range FFT, removal of
the mean over loops (static clutter has zero radial velocity, so this deletes it exactly)
and Doppler FFT, in place and in FFT order along Doppler.
"""

from __future__ import annotations

import numpy as np
from scipy import fft as sp_fft

from ...radar.array import AntennaArray
from ...radar.config import RadarConfig
from ...radar.processing import range_fft, window_weights


def _check_cube(cube: np.ndarray, config: RadarConfig, array: AntennaArray) -> np.ndarray:
    cube = np.asarray(cube)
    expected = (config.n_loops, array.n_tx, array.n_rx, config.n_samples)
    if cube.ndim != 4 or cube.shape != expected:
        raise ValueError(f"radar cube shape: expected {expected}, found {cube.shape}")
    if len(config.tx_order) != array.n_tx:
        raise ValueError(
            f"tx_order has {len(config.tx_order)} slots for {array.n_tx} TX "
            "(one chirp per TX per loop expected)"
        )
    return cube.astype(np.complex64, copy=False)


def _check_frames(
    frames: np.ndarray, config: RadarConfig, array: AntennaArray
) -> tuple[np.ndarray, ...]:
    """One frame (loops, tx, rx, samples) or consecutive frames (frames, loops, tx, rx,
    samples), checked: a tuple of complex64 frames, the processed one first."""
    frames = np.asarray(frames)
    if frames.ndim == 5:
        if frames.shape[0] < 1:
            raise ValueError("radar frames: expected at least one frame, found 0")
        return tuple(_check_cube(frame, config, array) for frame in frames)
    if frames.ndim != 4:
        expected = (config.n_loops, array.n_tx, array.n_rx, config.n_samples)
        raise ValueError(f"radar cube shape: expected {expected} or (frames, *{expected}), "
                         f"found {frames.shape}")
    return (_check_cube(frames, config, array),)


def _moving_spectrum(
    cube: np.ndarray, *, range_window: str | None, doppler_window: str | None
) -> np.ndarray:
    """Range FFT, static-clutter removal and Doppler FFT of one frame, Doppler in FFT order.

    The same operations and float32 arithmetic as
    ``doppler_fft(remove_static_clutter(range_fft(cube)), axis=0)`` (tested: equal to the
    bit after ``fftshift``) but in place on the range FFT's output (a new array; the
    Doppler FFT with ``overwrite_x``), so the frame is allocated twice instead of four
    times (each fresh 50 MB array costs its page faults), and without the ``fftshift`` copy:
    Doppler row ``i`` of the shifted spectrum is row ``(i - n // 2) % n`` here
    (:func:`_doppler_row`).
    """
    spectrum = range_fft(cube, window=range_window)  # a new array: safe to overwrite
    spectrum -= spectrum.mean(axis=0, keepdims=True, dtype=np.complex64)
    weights = window_weights(doppler_window, spectrum.shape[0])
    if not np.all(weights == 1.0):
        spectrum *= weights[:, None, None, None]
    return sp_fft.fft(spectrum, axis=0, overwrite_x=True)


def _doppler_row(spectrum: np.ndarray, doppler_bin: int) -> np.ndarray:
    """Row ``doppler_bin`` (fftshifted index) of a spectrum in FFT order along axis 0."""
    n_doppler = spectrum.shape[0]
    return spectrum[(doppler_bin - n_doppler // 2) % n_doppler]
