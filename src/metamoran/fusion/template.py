"""Exact per-channel FMCW model of point reflectors (Eq. 1) and the data it is matched to.

The pipeline works on the elevation-0 virtual channels (TX4-TX12 x RX1-RX16 on the
MMWCAS: 144 channels, 86 unique azimuth positions), averaged over the loops of a frame
(static objects: the zero-Doppler component). On those channels every antenna has
z = 0, so a point's path lengths depend only on its range and on ``x``; the model is
nevertheless evaluated with the exact TX->point->RX distances of each channel, never a
far-field angle.

References
----------
Paper Sec. 4.1, Eq. 1: ``h_i(n) = alpha exp(j 4 pi D_i / lambda) exp(j 2 pi D_i n / D_max)``.
REFERENCE.md §1 gives the exact IF model used here, of which Eq. 1 is the monostatic
far-field form: ``s(t) = A exp(+j 2 pi (f0 tau + S tau t - S tau^2 / 2))`` with tau the
exact bistatic delay of the channel and t = n / fs.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..constants import SPEED_OF_LIGHT_M_PER_S
from ..radar.array import AntennaArray
from ..radar.config import RadarConfig

__all__ = [
    "ChannelSet",
    "elevation_zero_channels",
    "static_channel_data",
    "round_trip_delays_s",
    "synthesize_template",
    "RangeSpectrum",
    "range_spectrum",
]


@dataclass(frozen=True)
class ChannelSet:
    """Virtual channels used by the pipeline: (tx, rx) indices and their positions."""

    tx_index: np.ndarray
    rx_index: np.ndarray
    tx_positions_m: np.ndarray
    rx_positions_m: np.ndarray

    @property
    def n_channels(self) -> int:
        return int(self.tx_index.size)

    @property
    def virtual_x_m(self) -> np.ndarray:
        """x of each virtual element (TX + RX), metres."""
        return self.tx_positions_m[:, 0] + self.rx_positions_m[:, 0]


def elevation_zero_channels(array: AntennaArray) -> ChannelSet:
    """All (tx, rx) channels whose virtual element lies at elevation index 0.

    Parameters
    ----------
    array : AntennaArray

    Returns
    -------
    ChannelSet
        Channels in TX-id then RX order.
    """
    rows = array.elevation_rows()
    if 0 not in rows:
        raise ValueError("array has no elevation-0 virtual channels")
    tx, rx = rows[0]
    order = np.lexsort((rx, tx))
    tx, rx = tx[order], rx[order]
    return ChannelSet(tx, rx, array.tx_positions_m[tx], array.rx_positions_m[rx])


def static_channel_data(cube: np.ndarray, channels: ChannelSet) -> np.ndarray:
    """Loop-averaged samples of the selected channels.

    Parameters
    ----------
    cube : ndarray, shape (loops, tx, rx, samples)
        One frame, TX in TX-id order.
    channels : ChannelSet

    Returns
    -------
    ndarray, complex128, shape (n_channels, samples)
        The zero-Doppler (static) component of each channel.
    """
    cube = np.asarray(cube)
    if cube.ndim != 4:
        raise ValueError(f"radar cube must be (loops, tx, rx, samples), got {cube.shape}")
    mean = cube.mean(axis=0, dtype=np.complex128)
    return mean[channels.tx_index, channels.rx_index, :]


def round_trip_delays_s(points_m: np.ndarray, channels: ChannelSet) -> np.ndarray:
    """Exact bistatic delays ``(|p - tx| + |p - rx|) / c`` of points on every channel.

    Parameters
    ----------
    points_m : ndarray, shape (..., 3)
    channels : ChannelSet

    Returns
    -------
    ndarray, shape (..., n_channels)

    Notes
    -----
    ``|p - a| = sqrt(|p|^2 - 2 p.a + |a|^2)``, evaluated with one matrix product per
    antenna set instead of forming ``p - a`` (same value, far less memory traffic).
    """
    points_m = np.asarray(points_m, dtype=np.float64)
    norm2 = np.sum(points_m**2, axis=-1)[..., None]
    total = np.zeros(points_m.shape[:-1] + (channels.n_channels,))
    for antennas in (channels.tx_positions_m, channels.rx_positions_m):
        total += np.sqrt(np.maximum(
            norm2 - 2.0 * points_m @ antennas.T + np.sum(antennas**2, axis=-1), 0.0
        ))
    return total / SPEED_OF_LIGHT_M_PER_S


def carrier_phase_rad(delay_s: np.ndarray, config: RadarConfig) -> np.ndarray:
    """Sample-independent IF phase ``2 pi (f0 tau - S tau^2 / 2)`` (REFERENCE.md §1)."""
    return 2.0 * np.pi * (
        config.adc_start_freq_hz * delay_s - 0.5 * config.slope_hz_per_s * delay_s**2
    )


def synthesize_template(
    points_m: np.ndarray,
    config: RadarConfig,
    channels: ChannelSet,
    *,
    amplitudes: np.ndarray | None = None,
) -> np.ndarray:
    """IF samples that point reflectors produce on each channel (Eq. 1, exact form).

    Parameters
    ----------
    points_m : ndarray, shape (P, 3)
        Reflector positions in the radar frame.
    config : RadarConfig
    channels : ChannelSet
    amplitudes : ndarray, shape (P,), optional
        Complex amplitude alpha of each reflector (default 1).

    Returns
    -------
    ndarray, complex128, shape (n_channels, n_samples)
        ``sum_i alpha_i exp(j 2 pi (f0 tau_ic + S tau_ic n / fs - S tau_ic^2 / 2))``.
    """
    points_m = np.atleast_2d(np.asarray(points_m, dtype=np.float64))
    delays = round_trip_delays_s(points_m, channels)  # (P, C)
    alpha = np.ones(len(points_m)) if amplitudes is None else np.asarray(amplitudes)
    n = np.arange(config.n_samples)
    beat = config.slope_hz_per_s * delays / config.sample_rate_hz  # cycles per sample
    turns = (carrier_phase_rad(delays, config) / (2 * np.pi))[..., None] + beat[..., None] * n
    turns -= np.floor(turns)  # exact reduction in float64 before the exponential
    return np.einsum("p,pcn->cn", alpha, np.exp(2j * np.pi * turns))


@dataclass(frozen=True)
class RangeSpectrum:
    """Zero-padded range spectrum of each channel, for evaluation at any delay.

    ``values[k, c] = sum_n h[c, n] exp(-j 2 pi k n / n_fft)``, ``n_fft = pad * N``
    (bin-major, complex64: the channels of one point are read from neighbouring rows).
    """

    values: np.ndarray
    n_fft: int
    config: RadarConfig

    def at_delay(self, delay_s: np.ndarray) -> np.ndarray:
        """``H_c(tau) = sum_n h[c, n] exp(-j 2 pi S tau n / fs)`` on the last axis's channels.

        Parameters
        ----------
        delay_s : ndarray, shape (..., n_channels)

        Returns
        -------
        ndarray, complex64, same shape

        Notes
        -----
        The DTFT is read off the zero-padded FFT with linear interpolation between
        bins; with the default 16x padding the magnitude error is below ~0.5 % (the
        Dirichlet kernel's curvature over 1/16 of a bin), far below noise.
        """
        cfg = self.config
        position = delay_s * (cfg.slope_hz_per_s / cfg.sample_rate_hz * self.n_fft)
        lower = np.floor(position)
        frac = (position - lower).astype(np.float32)
        n_ch = self.values.shape[1]
        index = (lower.astype(np.int64) % self.n_fft) * n_ch + np.arange(n_ch)
        flat = self.values.reshape(-1)
        low = flat[index]
        index += n_ch
        index[index >= flat.size] -= flat.size
        high = flat[index]
        return low + (high - low) * frac


def range_spectrum(samples: np.ndarray, config: RadarConfig, *, pad: int = 16) -> RangeSpectrum:
    """Zero-padded FFT of each channel's samples (no window: exact correlation)."""
    from ..radar.processing import range_fft

    n_fft = int(pad) * samples.shape[-1]
    spectrum = range_fft(samples, window=None, n_fft=n_fft)
    return RangeSpectrum(np.ascontiguousarray(spectrum.T), n_fft, config)
