"""Capon / MVDR beamformer with diagonal loading.

References
----------
J. Capon, "High-resolution frequency-wavenumber spectrum analysis", Proc. IEEE 57(8),
1969; Van Trees, *Optimum Array Processing*, Ch. 6 (MVDR, diagonal loading). Used here
as a higher-resolution option beside the paper's standard beamforming (Sec. 8).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np

from ..array import AntennaArray
from ..config import RadarConfig
from .bartlett import default_azimuth_grid_rad
from .base import Beamformer, check_snapshots, default_channels
from .steering import Channels, steering_vectors

__all__ = ["CaponBeamformer"]


@dataclass(frozen=True)
class CaponBeamformer(Beamformer):
    """``P(az) = 1 / (a^H (R + delta I)^-1 a)`` per cell, ``R`` the snapshot covariance.

    Parameters
    ----------
    azimuth_rad : ndarray, optional
        Azimuths to evaluate; default -75..75 deg in 0.25 deg steps.
    elevation_rad : float
        Elevation of the scan; default 0.
    channels : (tx_index, rx_index), optional
        Virtual channels; default the azimuth ULA.
    loading : float
        Diagonal loading ``delta = loading * trace(R) / n``; default 0.01 (-20 dB).
        Needed whenever snapshots are fewer than channels (R is then singular) and
        against coherent sources (a static scene gives identical snapshots).

    Notes
    -----
    With ``R = p a0 a0^H + sigma^2 I`` the estimate at ``a0`` tends to ``p + sigma^2/n``
    as loading goes to 0: the same power scale as the Bartlett and FFT beamformers.
    Computed with one batched linear solve per cell, not an explicit inverse.
    """

    name: ClassVar[str] = "capon"
    azimuth_rad: np.ndarray = field(default_factory=default_azimuth_grid_rad)
    elevation_rad: float = 0.0
    channels: Channels | None = None
    loading: float = 0.01

    def azimuth_power(
        self, snapshots: np.ndarray, config: RadarConfig, array: AntennaArray
    ) -> tuple[np.ndarray, np.ndarray]:
        if self.loading < 0:
            raise ValueError(f"loading must be >= 0, got {self.loading}")
        snapshots = check_snapshots(snapshots, array)
        tx, rx = default_channels(array) if self.channels is None else self.channels
        azimuth_rad = np.sort(np.asarray(self.azimuth_rad, dtype=float).ravel())
        a = steering_vectors(array, config, azimuth_rad, self.elevation_rad, channels=(tx, rx))
        x = snapshots[:, tx, rx, :].astype(np.complex128).transpose(2, 1, 0)  # (K, C, S)
        n_cells, n_chan, n_snap = x.shape
        covariance = x @ x.conj().transpose(0, 2, 1) / n_snap  # (K, C, C)
        trace = np.real(np.trace(covariance, axis1=1, axis2=2))  # (K,)
        delta = self.loading * trace / n_chan
        delta = np.where(delta > 0, delta, np.finfo(float).tiny)
        covariance += delta[:, None, None] * np.eye(n_chan)
        steering = np.broadcast_to(a.T, (n_cells, n_chan, a.shape[0]))  # (K, C, A)
        solved = np.linalg.solve(covariance, steering)
        denominator = np.real(np.einsum("ca,kca->ka", a.T.conj(), solved))
        return (1.0 / denominator).astype(np.float32), azimuth_rad
