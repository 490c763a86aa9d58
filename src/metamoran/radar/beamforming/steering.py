"""Exact far-field steering vectors of the virtual channels of any :class:`AntennaArray`.

References
----------
Paper Sec. 3 (angular resolution from the number of antennas) and Eq. (1) (the phase
``4 pi D / lambda`` of a point reflector); REFERENCE.md §1 (virtual channel = TX + RX
position, MMWCAS positions in units of lambda/2 at 76.8 GHz).
"""

from __future__ import annotations

import numpy as np

from ..array import AntennaArray
from ..config import RadarConfig

__all__ = ["Channels", "all_channels", "direction_cosines", "steering_vectors"]

Channels = tuple[np.ndarray, np.ndarray]
"""Virtual channels as ``(tx_index, rx_index)`` integer arrays of equal length."""


def all_channels(array: AntennaArray) -> Channels:
    """Every virtual channel in (TX-id, RX) row-major order: ``n_tx * n_rx`` of them."""
    tx, rx = np.meshgrid(np.arange(array.n_tx), np.arange(array.n_rx), indexing="ij")
    return tx.ravel(), rx.ravel()


def direction_cosines(
    azimuth_rad: np.ndarray | float, elevation_rad: np.ndarray | float = 0.0
) -> np.ndarray:
    """Unit vectors ``(cos el sin az, cos el cos az, sin el)``, shape ``(..., 3)``.

    The inverse of azimuth = atan2(x, y), elevation = atan2(z, hypot(x, y))
    (CAPTURE_FORMAT.md, radar frame x right, y forward, z up).
    """
    az, el = np.broadcast_arrays(np.asarray(azimuth_rad, float), np.asarray(elevation_rad, float))
    return np.stack([np.cos(el) * np.sin(az), np.cos(el) * np.cos(az), np.sin(el)], axis=-1)


def steering_vectors(
    array: AntennaArray,
    config: RadarConfig,
    azimuth_rad: np.ndarray | float,
    elevation_rad: np.ndarray | float = 0.0,
    *,
    channels: Channels | None = None,
) -> np.ndarray:
    """Far-field response of each virtual channel to a plane wave from a direction.

    Parameters
    ----------
    array : AntennaArray
        TX and RX positions (radar frame, metres).
    config : RadarConfig
        Sets the wavelength, :attr:`RadarConfig.wavelength_m` (centre of the sampled
        sweep).
    azimuth_rad, elevation_rad : float or ndarray
        Directions; broadcast against each other.
    channels : (tx_index, rx_index), optional
        Virtual channels to return; default :func:`all_channels`.

    Returns
    -------
    ndarray, complex128, shape ``broadcast(azimuth, elevation).shape + (n_channels,)``
        ``exp(-j 2 pi u . (p_tx + p_rx) / lambda)`` with ``u`` the unit direction.

    Notes
    -----
    A far point at range ``R`` in direction ``u`` has round-trip path
    ``|p - p_tx| + |p - p_rx| ~ 2 R - u . (p_tx + p_rx)``; the IF phase is
    ``+2 pi f tau`` (REFERENCE.md §1), hence the minus sign. The frequency is the one
    that the range-FFT bin phase refers to: the windowed sum over the samples of
    ``exp(j 2 pi (f0 + S t) tau)`` takes the phase at the centre of the ADC window,
    i.e. the centre frequency of the sampled sweep, not the 76.8 GHz of the layout.
    """
    tx_index, rx_index = all_channels(array) if channels is None else channels
    tx_index, rx_index = np.asarray(tx_index), np.asarray(rx_index)
    if tx_index.shape != rx_index.shape or tx_index.ndim != 1:
        raise ValueError("channels must be two 1-D index arrays of equal length")
    virtual_m = array.tx_positions_m[tx_index] + array.rx_positions_m[rx_index]  # (C, 3)
    u = direction_cosines(azimuth_rad, elevation_rad)  # (..., 3)
    path_m = u @ virtual_m.T  # (..., C)
    return np.exp(-2j * np.pi / config.wavelength_m * path_m)
