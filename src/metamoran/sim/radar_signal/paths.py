"""The TX -> scatterer -> RX paths of every virtual channel: ranges, unit vectors, the
radar-equation amplitude with the element gains, and the static tones of a channel
(amplitude, beat frequency, chirp rate) from the exact bistatic delay.
"""

from __future__ import annotations

import numpy as np

from ...constants import SPEED_OF_LIGHT_M_PER_S
from ...radar.config import RadarConfig
from ..link_budget import (
    LinkBudget,
    counts_per_sqrt_watt,
    element_gain_linear,
    radar_equation_amplitude_sqrt_w,
)
from .receiver import if_filter_gain
from .tones import _unit_phasor


def _path_geometry(
    positions_m: np.ndarray, tx_m: np.ndarray, rx_m: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Ranges (K, T), (K, R) and unit vectors (K, T, 3), (K, R, 3) from the TX ``tx_m``
    (T, 3) and RX ``rx_m`` (R, 3) to scatterers at ``positions_m`` (K, 3)."""
    to_tx = positions_m[:, None, :] - tx_m[None, :, :]
    to_rx = positions_m[:, None, :] - rx_m[None, :, :]
    range_tx = np.linalg.norm(to_tx, axis=-1)
    range_rx = np.linalg.norm(to_rx, axis=-1)
    return range_tx, range_rx, to_tx / range_tx[..., None], to_rx / range_rx[..., None]


def _path_amplitude_sqrt_w(range_tx, range_rx, unit_tx, unit_rx, *, config, budget):
    """Radar-equation amplitude sqrt(P_r / sigma) (K, T, R) of every TX -> scatterer -> RX
    path, with the element gains towards the scatterer (:func:`_path_geometry`'s output)."""
    return radar_equation_amplitude_sqrt_w(
        wavelength_m=config.wavelength_m,
        range_tx_m=range_tx[:, :, None],
        range_rx_m=range_rx[:, None, :],
        gain_tx=element_gain_linear(unit_tx, budget)[:, :, None],
        gain_rx=element_gain_linear(unit_rx, budget)[:, None, :],
        budget=budget,
    )


def _channel_tones(
    positions_m: np.ndarray,
    velocities_mps: np.ndarray,
    sqrt_rcs_m: np.ndarray,
    tx_m: np.ndarray,
    rx_m: np.ndarray,
    *,
    config: RadarConfig,
    budget: LinkBudget,
    delay_offset_s: np.ndarray,
    gain: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Complex amplitude (counts), beat frequency (rad/sample) and chirp rate per channel.

    ``positions_m`` (K, 3) at the ADC start of the chirp; ``tx_m`` (T, 3), ``rx_m``
    (R, 3). Returns amplitude and omega (K, T, R) and the within-chirp drift of the beat
    frequency beta = 2 pi S dtau/dt / fs^2 (K,) (rad/sample^2, channel mean).
    """
    range_tx, range_rx, unit_tx, unit_rx = _path_geometry(positions_m, tx_m, rx_m)
    tau = (range_tx[:, :, None] + range_rx[:, None, :]) / SPEED_OF_LIGHT_M_PER_S
    tau = tau + delay_offset_s[None]
    range_rate_tx = np.einsum("kd,ktd->kt", velocities_mps, unit_tx)
    range_rate_rx = np.einsum("kd,krd->kr", velocities_mps, unit_rx)
    tau_rate = (range_rate_tx[:, :, None] + range_rate_rx[:, None, :]) / SPEED_OF_LIGHT_M_PER_S
    slope = config.slope_hz_per_s
    f0 = config.adc_start_freq_hz
    phase = 2.0 * np.pi * (f0 * tau - 0.5 * slope * tau**2)
    omega = 2.0 * np.pi * (slope * tau + f0 * tau_rate) / config.sample_rate_hz
    amplitude_sqrt_w = _path_amplitude_sqrt_w(range_tx, range_rx, unit_tx, unit_rx,
                                              config=config, budget=budget)
    scale = counts_per_sqrt_watt(config.rx_gain_db, budget)
    passband = if_filter_gain(omega * config.sample_rate_hz / (2.0 * np.pi),
                              sample_rate_hz=config.sample_rate_hz)
    amplitude = (scale * amplitude_sqrt_w * sqrt_rcs_m[:, None, None] * passband
                 * _unit_phasor(phase))
    chirp_rate = 2.0 * np.pi * slope * tau_rate.mean(axis=(1, 2)) / config.sample_rate_hz**2
    return amplitude * gain[None], omega, chirp_rate

