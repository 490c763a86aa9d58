"""Range-azimuth heatmap of the elevation-0 channels, in per-sample amplitude units.

The heatmap is normalised so that a point reflector of per-sample IF amplitude A shows
a peak of about A (window and array gains divided out): peak values are comparable
across configurations and are the "received strength" of paper Sec. 4.3 and Sec. 8.1
("peak value from radar beamforming").
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..constants import SPEED_OF_LIGHT_M_PER_S
from ..radar.config import RadarConfig
from .template import ChannelSet

__all__ = ["Heatmap", "range_azimuth_heatmap", "ula_elements"]


@dataclass(frozen=True)
class Heatmap:
    """Complex beamformed image ``values[range_bin, angle]``.

    ``range_m`` (R,) and ``sin_azimuth`` (U,) label the axes; the azimuth grid is uniform
    in sin(azimuth), the natural variable of a ULA.
    """

    values: np.ndarray
    range_m: np.ndarray
    sin_azimuth: np.ndarray

    @property
    def magnitude(self) -> np.ndarray:
        return np.abs(self.values)

    @property
    def azimuth_rad(self) -> np.ndarray:
        return np.arcsin(self.sin_azimuth)

    def noise_floor(self) -> float:
        """Median magnitude (robust floor; objects occupy few cells)."""
        return float(np.median(self.magnitude))


def ula_elements(channels: ChannelSet, element_spacing_m: float) -> np.ndarray:
    """Index into ``channels`` of one channel per unique virtual azimuth position."""
    grid = np.rint(channels.virtual_x_m / element_spacing_m).astype(int)
    _, first = np.unique(grid, return_index=True)
    return np.sort(first)


def range_azimuth_heatmap(
    samples: np.ndarray,
    config: RadarConfig,
    channels: ChannelSet,
    *,
    element_spacing_m: float,
    range_pad: int = 2,
    n_angles: int = 512,
    max_sin_azimuth: float = 0.97,
    window: bool = True,
) -> Heatmap:
    """Beamform the elevation-0 ULA into a range-azimuth image.

    Parameters
    ----------
    samples : ndarray, shape (n_channels, n_samples)
        Loop-averaged IF samples of ``channels``.
    config : RadarConfig
    channels : ChannelSet
    element_spacing_m : float
        ULA pitch (``AntennaArray.element_spacing_m``) to find unique positions.
    range_pad : int, optional
        Zero-padding factor of the range FFT.
    n_angles : int, optional
        Points of the sin(azimuth) grid.
    max_sin_azimuth : float, optional
        The grid spans ``[-max, max]``.
    window : bool, optional
        Hann windows in range and azimuth (-31 dB sidelobes) or none (plain
        beamforming, as the paper's naive baseline).

    Returns
    -------
    Heatmap

    Notes
    -----
    Far-field Bartlett beamformer ``sum_m w_m X_m(r) exp(-j 2 pi f_c x_m u / c)``
    (phase of a plane wave on virtual element x_m, REFERENCE.md §1 sign) at the
    sweep's centre frequency f_c. Used to find and show peaks; every decision that needs
    accuracy is refined on the raw samples with the exact model.
    """
    elements = ula_elements(channels, element_spacing_m)
    x_m = channels.virtual_x_m[elements]
    data = samples[elements]
    n = data.shape[-1]
    range_window = np.hanning(n) if window else np.ones(n)
    angle_window = np.hanning(len(elements) + 2)[1:-1] if window else np.ones(len(elements))
    n_fft = range_pad * n
    spectrum = np.fft.fft(data * range_window, n=n_fft, axis=-1) / range_window.sum()
    sin_az = np.linspace(-max_sin_azimuth, max_sin_azimuth, n_angles)
    wavenumber = 2 * np.pi * config.center_freq_hz / SPEED_OF_LIGHT_M_PER_S
    steering = np.exp(-1j * wavenumber * np.outer(sin_az, x_m)) * angle_window
    steering /= angle_window.sum()
    # a plane wave from u adds phase -k x u to element x (delay shorter for x u > 0)
    values = np.conj(steering) @ spectrum  # (U, R)
    # complex baseband: bins 0..n_fft-1 cover ranges 0..c fs / (2 S)
    range_m = np.arange(n_fft) * SPEED_OF_LIGHT_M_PER_S * config.sample_rate_hz / (
        2 * abs(config.slope_hz_per_s) * n_fft
    )
    return Heatmap(values.T, range_m, sin_az)
