"""FFT beamformer over the uniform linear azimuth array (the 86-element MMWCAS ULA).

References
----------
Paper Sec. 3 and Sec. 8: 86 virtual azimuth antennas, 1.4 deg resolution; the standard
beamforming of the paper's baselines (Sec. 8, "Baselines").
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np
import scipy.fft

from ..array import AntennaArray
from ..config import RadarConfig
from ..processing import window_weights
from .base import Beamformer, check_snapshots

__all__ = ["FFTBeamformer", "ula_sine_axis", "ula_spacing_m"]


def ula_spacing_m(array: AntennaArray) -> float:
    """Element pitch of the azimuth ULA, measured from the channel positions."""
    tx, rx = array.azimuth_ula()
    x_m = array.tx_positions_m[tx, 0] + array.rx_positions_m[rx, 0]
    if x_m.size < 2:
        raise ValueError("the azimuth ULA has fewer than 2 elements")
    return float(np.mean(np.diff(x_m)))


def ula_sine_axis(n_fft: int, spacing_m: float, wavelength_m: float) -> np.ndarray:
    """``sin(azimuth)`` of each fftshifted bin of an (inverse-kernel) ULA FFT.

    Bin ``k`` (``-n_fft/2 .. n_fft/2 - 1``) holds ``u = (k / n_fft) * lambda / d``; the
    element pitch ``d`` is the physical one (lambda/2 at 76.8 GHz on the MMWCAS), and
    ``lambda`` the true carrier wavelength, so ``d / lambda`` is not exactly 1/2.
    """
    k = np.arange(n_fft) - n_fft // 2
    return k / n_fft * wavelength_m / spacing_m


@dataclass(frozen=True)
class FFTBeamformer(Beamformer):
    """Zero-padded FFT across the ULA elements, bins mapped to azimuth exactly.

    Parameters
    ----------
    n_fft : int
        Angle FFT length (zero padding); default 256.
    window : str or array_like or None
        Taper across the elements; default ``None`` (rectangular, full 1.4 deg
        resolution). A window lowers sidelobes and widens the main lobe.
    workers : int, optional
        Threads for :func:`scipy.fft.ifft`.

    Notes
    -----
    Equivalent to :class:`~metamoran.radar.beamforming.bartlett.BartlettBeamformer` on
    the ULA channels evaluated at the azimuths ``arcsin(k lambda / (n_fft d))``, in
    ``O(n log n)``: with ``x_m ~ exp(-j 2 pi u m d / lambda)`` the unscaled inverse DFT
    ``sum_m x_m exp(+j 2 pi k m / n_fft)`` is ``a(u_k)^H x`` up to a unit phase. Bins
    with ``|u| > 1`` (invisible region, only when ``d < lambda / 2``) are dropped. The
    grid is exact for elevation 0; a source at elevation ``el`` appears at
    ``sin(az) cos(el)``.
    """

    name: ClassVar[str] = "fft"
    n_fft: int = 256
    window: str | np.ndarray | None = None
    workers: int | None = None

    def azimuth_power(
        self, snapshots: np.ndarray, config: RadarConfig, array: AntennaArray
    ) -> tuple[np.ndarray, np.ndarray]:
        snapshots = check_snapshots(snapshots, array)
        tx, rx = array.azimuth_ula()
        if self.n_fft < tx.size:
            raise ValueError(f"n_fft ({self.n_fft}) must be >= ULA size ({tx.size})")
        elements = snapshots[:, tx, rx, :]  # (S, M, K)
        weights = window_weights(self.window, tx.size)
        spectrum = scipy.fft.ifft(
            elements * weights[None, :, None], n=self.n_fft, axis=1, norm="forward",
            workers=self.workers,
        )
        spectrum = scipy.fft.fftshift(spectrum, axes=1)
        power = np.mean(spectrum.real**2 + spectrum.imag**2, axis=0) / np.float32(
            weights.sum() ** 2
        )
        sine = ula_sine_axis(self.n_fft, ula_spacing_m(array), config.wavelength_m)
        visible = np.abs(sine) <= 1.0
        return power[visible].T.astype(np.float32), np.arcsin(sine[visible])

