"""The range-azimuth power of the loop-averaged (static) frame: range FFT, the virtual
array's near-field (Fresnel) focus at each range, FFT beamforming.
"""

from __future__ import annotations

import numpy as np

from ...radar.array import AntennaArray
from ...radar.beamforming.fft import FFTBeamformer
from ...radar.config import RadarConfig
from ...radar.processing import range_bin_to_m, range_fft


def _range_azimuth_power(
    cube: np.ndarray,
    config: RadarConfig,
    array: AntennaArray,
    *,
    n_azimuth_fft: int,
    azimuth_window: str | None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(range, azimuth) power of the loop-averaged (static) frame."""
    cube = np.asarray(cube)
    if cube.ndim != 4 or cube.shape[1:] != (array.n_tx, array.n_rx, config.n_samples):
        raise ValueError(
            "radar cube shape: expected (loops, "
            f"{array.n_tx}, {array.n_rx}, {config.n_samples}), found {cube.shape}"
        )
    static = range_fft(cube.mean(axis=0, keepdims=True))
    range_m = range_bin_to_m(np.arange(static.shape[-1]), config, static.shape[-1])
    static = static * _fresnel_focus(array, range_m, config.wavelength_m)[None]
    beamformer = FFTBeamformer(n_fft=n_azimuth_fft, window=azimuth_window)
    power, azimuth_rad = beamformer.azimuth_power(static, config, array)
    return power, range_m, azimuth_rad


def _fresnel_focus(array: AntennaArray, range_m: np.ndarray, wavelength_m: float) -> np.ndarray:
    """(tx, rx, range) phase factors focusing the far-field beamformer at each range.

    The two-way path to a point at range R and azimuth az is, to second order in the
    element offsets, ``2R - (x_t + x_r) sin(az) + (x_t^2 + x_r^2) cos^2(az) / (2R)``.
    The far-field FFT beamformer models only the linear term; at 5 m the quadratic
    one reaches about 1 rad across the 0.17 m MMWCAS aperture (far field begins at
    2 D^2 / lambda ~ 15 m) and raises sidelobes that look like extra scatterers at
    the same range. Multiplying by ``exp(-j 2 pi (x_t^2 + x_r^2) / (2 R lambda))``
    removes it at boresight (the ``cos^2`` factor is left out: 25 % of it remains at
    30 deg). Bins below 0.1 m are left unfocused.
    """
    x_tx = array.tx_positions_m[:, 0]
    x_rx = array.rx_positions_m[:, 0]
    square_m2 = x_tx[:, None] ** 2 + x_rx[None, :] ** 2
    inverse_range = np.where(range_m > 0.1, 1.0 / np.maximum(range_m, 0.1), 0.0)
    phase = -np.pi * square_m2[..., None] * inverse_range[None, None, :] / wavelength_m
    return np.exp(1j * phase).astype(np.complex64)
