"""The small interface every angle estimator implements."""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import ClassVar

import numpy as np

from ..array import AntennaArray
from ..config import RadarConfig
from .steering import Channels

__all__ = ["Beamformer", "default_channels", "check_snapshots"]


class Beamformer(ABC):
    """An azimuth estimator: channel snapshots in, power per (cell, azimuth) out.

    Implementations are frozen dataclasses holding their options; ``name`` is their key
    in :data:`metamoran.radar.beamforming.REGISTRY`.
    """

    name: ClassVar[str]

    @abstractmethod
    def azimuth_power(
        self, snapshots: np.ndarray, config: RadarConfig, array: AntennaArray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Power of a plane wave from each azimuth, per cell.

        Parameters
        ----------
        snapshots : ndarray, complex, shape (n_snapshots, n_tx, n_rx, n_cells)
            Channel data, TX in TX-id order; e.g. a range spectrum
            ``(loops, tx, rx, range_bins)`` (snapshots = loops, cells = range bins).
        config : RadarConfig
            Sets the wavelength (centre of the sampled sweep).
        array : AntennaArray
            Virtual channel positions.

        Returns
        -------
        power : ndarray, float32, shape (n_cells, n_azimuth)
            Estimated power of a source at each azimuth, scaled so that a unit-amplitude
            plane wave gives 1 at its own direction (averaged over snapshots).
        azimuth_rad : ndarray, shape (n_azimuth,)
            Ascending azimuths (positive right).
        """


def default_channels(array: AntennaArray) -> Channels:
    """The azimuth ULA of ``array`` (:meth:`AntennaArray.azimuth_ula`)."""
    return array.azimuth_ula()


def check_snapshots(snapshots: np.ndarray, array: AntennaArray) -> np.ndarray:
    """Validate the ``(n_snapshots, n_tx, n_rx, n_cells)`` layout; return complex64."""
    snapshots = np.asarray(snapshots)
    if snapshots.ndim != 4 or snapshots.shape[1:3] != (array.n_tx, array.n_rx):
        raise ValueError(
            "snapshots must have shape (n_snapshots, n_tx, n_rx, n_cells) with "
            f"(n_tx, n_rx) = {(array.n_tx, array.n_rx)}, got {snapshots.shape}"
        )
    if not np.iscomplexobj(snapshots):
        raise ValueError(f"snapshots must be complex, got dtype {snapshots.dtype}")
    return snapshots.astype(np.complex64, copy=False)
