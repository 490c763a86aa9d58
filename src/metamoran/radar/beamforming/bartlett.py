"""Bartlett (conventional delay-and-sum) beamformer with exact steering vectors.

References
----------
Paper Sec. 3 (angular resolution set by the antennas) and Sec. 8 ("standard radar
beamforming" of the baselines); Van Trees, *Optimum Array Processing*, Ch. 2.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np

from ..array import AntennaArray
from ..config import RadarConfig
from .base import Beamformer, check_snapshots, default_channels
from .steering import Channels, steering_vectors

__all__ = ["BartlettBeamformer", "default_azimuth_grid_rad"]


def default_azimuth_grid_rad() -> np.ndarray:
    """-75 deg .. +75 deg in 0.25 deg steps (601 azimuths)."""
    return np.deg2rad(np.linspace(-75.0, 75.0, 601))


@dataclass(frozen=True)
class BartlettBeamformer(Beamformer):
    """``P(az) = mean_s |a(az)^H x_s|^2 / n^2`` on any array, any azimuth grid.

    Parameters
    ----------
    azimuth_rad : ndarray, optional
        Azimuths to evaluate; default :func:`default_azimuth_grid_rad`.
    elevation_rad : float
        Elevation of the scan; default 0.
    channels : (tx_index, rx_index), optional
        Virtual channels to combine; default the azimuth ULA. Any subset works (the
        steering vectors are exact per channel); duplicated positions add gain.

    Notes
    -----
    Evaluated as one matrix product ``A^H X`` (azimuths x channels times channels x
    snapshots*cells), equivalent to the literal per-cell, per-angle sum.
    """

    name: ClassVar[str] = "bartlett"
    azimuth_rad: np.ndarray = field(default_factory=default_azimuth_grid_rad)
    elevation_rad: float = 0.0
    channels: Channels | None = None

    def azimuth_power(
        self, snapshots: np.ndarray, config: RadarConfig, array: AntennaArray
    ) -> tuple[np.ndarray, np.ndarray]:
        snapshots = check_snapshots(snapshots, array)
        tx, rx = default_channels(array) if self.channels is None else self.channels
        azimuth_rad = np.sort(np.asarray(self.azimuth_rad, dtype=float).ravel())
        a = steering_vectors(
            array, config, azimuth_rad, self.elevation_rad, channels=(tx, rx)
        ).astype(np.complex64)  # (A, C)
        x = snapshots[:, tx, rx, :]  # (S, C, K)
        n_snap, n_chan, n_cells = x.shape
        beams = a.conj() @ x.transpose(1, 0, 2).reshape(n_chan, n_snap * n_cells)
        power = (beams.real**2 + beams.imag**2).reshape(-1, n_snap, n_cells).mean(axis=1)
        return (power.T / np.float32(n_chan**2)).astype(np.float32), azimuth_rad
