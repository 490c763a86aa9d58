"""Range-azimuth heatmap of the elevation-0 channels, in per-sample amplitude units.

The heatmap is normalised so that a point reflector of per-sample IF amplitude A shows
a peak of about A (window and array gains divided out): peak values are comparable
across configurations and are the "received strength" of paper Sec. 5.3 and Sec. 9.1
("peak value from radar beamforming").
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..constants import SPEED_OF_LIGHT_M_PER_S
from ..numerics import median
from ..radar.config import RadarConfig
from .template import ChannelSet

__all__ = ["Heatmap", "HeatmapBeamformer", "azimuth_window", "heatmap_beamformer",
           "range_azimuth_heatmap", "ula_elements"]


@dataclass(frozen=True)
class Heatmap:
    """Complex beamformed image ``values[range_bin, angle]``.

    ``range_m`` (R,) and ``sin_azimuth`` (U,) label the axes; the azimuth grid is uniform
    in sin(azimuth), the natural variable of a ULA.

    Derived arrays (``magnitude``, ``azimuth_rad``, the noise floor) are computed once
    per heatmap and kept: treat ``values`` as read-only.
    """

    values: np.ndarray
    range_m: np.ndarray
    sin_azimuth: np.ndarray

    @cached_property
    def magnitude(self) -> np.ndarray:
        """``|values|``, computed on first use (the CLEAN loop reads it several times)."""
        return np.abs(self.values)

    @cached_property
    def azimuth_rad(self) -> np.ndarray:
        return np.arcsin(self.sin_azimuth)

    @cached_property
    def _median_magnitude(self) -> float:
        return median(self.magnitude)

    def noise_floor(self) -> float:
        """Median magnitude (robust floor; objects occupy few cells)."""
        return self._median_magnitude


def ula_elements(channels: ChannelSet, element_spacing_m: float) -> np.ndarray:
    """Index into ``channels`` of one channel per unique virtual azimuth position, left
    to right (the order the azimuth taper is laid over).

    Positions are counted in pitches from the leftmost one, as
    :meth:`metamoran.radar.array.AntennaArray.virtual_grid_index` does: the MMWCAS
    virtual array is centred on the origin, so its positions are half-integer pitches,
    and rounding them directly (half to even) merged neighbours, keeping 68 of the 86
    elements, in channel order rather than left to right (fixed in session 8).
    """
    x = np.asarray(channels.virtual_x_m, dtype=np.float64) / element_spacing_m
    grid = np.rint(x - x.min()).astype(int)
    _, first = np.unique(grid, return_index=True)  # sorted by grid position
    return first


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
    accuracy is refined on the raw samples with the exact model. Loops that beamform
    many sample sets of one capture build :func:`heatmap_beamformer` once instead
    (same values: this function is that beamformer applied once).
    """
    beamformer = heatmap_beamformer(
        config, channels, element_spacing_m=element_spacing_m, range_pad=range_pad,
        n_angles=n_angles, max_sin_azimuth=max_sin_azimuth, window=window,
        n_samples=np.shape(samples)[-1],
    )
    return beamformer(samples)


@dataclass(frozen=True)
class HeatmapBeamformer:
    """The fixed part of :func:`range_azimuth_heatmap` for one capture geometry.

    Holds the ULA element indices, the range window (divided by its sum), the
    conjugated, window-normalised steering matrix and the axis labels, so that
    beamforming a new sample set is one windowed FFT and one matrix product.
    """

    elements: np.ndarray
    range_window: np.ndarray
    range_window_sum: float
    steering_conj: np.ndarray
    n_fft: int
    range_m: np.ndarray
    sin_azimuth: np.ndarray

    def __call__(self, samples: np.ndarray) -> Heatmap:
        """Heatmap of ``samples`` (n_channels, n_samples): :func:`range_azimuth_heatmap`."""
        data = samples[self.elements]
        if data.shape[-1] != self.range_window.size:
            raise ValueError(f"samples have {data.shape[-1]} samples per channel, the "
                             f"beamformer was built for {self.range_window.size}")
        spectrum = np.fft.fft(data * self.range_window, n=self.n_fft, axis=-1)
        spectrum /= self.range_window_sum
        values = self.steering_conj @ spectrum  # (U, R)
        return Heatmap(values.T, self.range_m, self.sin_azimuth)


def azimuth_window(n_elements: int) -> np.ndarray:
    """Hann taper of the heatmap's ``n_elements`` ULA, without Hann's zero end points
    (``np.hanning(n + 2)[1:-1]``: every element keeps some weight)."""
    return np.hanning(n_elements + 2)[1:-1]


def heatmap_beamformer(
    config: RadarConfig,
    channels: ChannelSet,
    *,
    element_spacing_m: float,
    range_pad: int = 2,
    n_angles: int = 512,
    max_sin_azimuth: float = 0.97,
    window: bool = True,
    n_samples: int | None = None,
) -> HeatmapBeamformer:
    """Precompute :func:`range_azimuth_heatmap` for one geometry (same parameters).

    ``n_samples`` (default ``config.n_samples``) is the length of the sample sets the
    beamformer will be given.

    Returns
    -------
    HeatmapBeamformer
        ``beamformer(samples)`` equals ``range_azimuth_heatmap(samples, ...)`` with the
        same arguments (it is what that function calls).
    """
    elements = ula_elements(channels, element_spacing_m)
    x_m = channels.virtual_x_m[elements]
    n = int(config.n_samples if n_samples is None else n_samples)
    range_window = np.hanning(n) if window else np.ones(n)
    angle_window = azimuth_window(len(elements)) if window else np.ones(len(elements))
    n_fft = range_pad * n
    sin_az = np.linspace(-max_sin_azimuth, max_sin_azimuth, n_angles)
    wavenumber = 2 * np.pi * config.center_freq_hz / SPEED_OF_LIGHT_M_PER_S
    steering = np.exp(-1j * wavenumber * np.outer(sin_az, x_m)) * angle_window
    steering /= angle_window.sum()
    # a plane wave from u adds phase -k x u to element x (delay shorter for x u > 0)
    # complex baseband: bins 0..n_fft-1 cover ranges 0..c fs / (2 S)
    range_m = np.arange(n_fft) * SPEED_OF_LIGHT_M_PER_S * config.sample_rate_hz / (
        2 * abs(config.slope_hz_per_s) * n_fft
    )
    return HeatmapBeamformer(elements, range_window, float(range_window.sum()),
                             np.conj(steering), n_fft, range_m, sin_az)
