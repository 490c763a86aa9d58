"""CFAR peaks of the heatmap as radar-frame points, without the Hann window's range and
azimuth sidelobes (Harris 1978) and above the ground-clutter floor (Theil-Sen fit of
peak power against log-range).
"""

from __future__ import annotations

import numpy as np

from ...radar.array import AntennaArray
from ...radar.cfar import cfar_2d, find_peaks
from ...radar.config import RadarConfig


def _cfar_points(
    power: np.ndarray,
    range_m: np.ndarray,
    azimuth_rad: np.ndarray,
    config: RadarConfig,
    *,
    pfa: float,
    guard_cells: tuple[int, int],
    training_cells: tuple[int, int],
    min_range_m: float,
    max_range_m: float | None,
) -> tuple[np.ndarray, np.ndarray]:
    """Sub-bin CFAR peaks as (n, 3) radar-frame points and their powers."""
    cfar = cfar_2d(power, method="ca", guard_cells=guard_cells, training_cells=training_cells,
                   pfa=pfa, boundary=("reflect", "reflect"))
    peaks = find_peaks(power, cfar, boundary=("reflect", "reflect"))
    if not peaks:
        return np.zeros((0, 3)), np.zeros(0)
    position = np.array([p.position for p in peaks])
    ranges = np.interp(position[:, 0], np.arange(len(range_m)), range_m)
    azimuths = np.interp(position[:, 1], np.arange(len(azimuth_rad)), azimuth_rad)
    upper = config.max_range_m if max_range_m is None else max_range_m
    keep = (ranges >= min_range_m) & (ranges <= upper)
    ranges, azimuths = ranges[keep], azimuths[keep]
    points = np.stack(
        [ranges * np.sin(azimuths), ranges * np.cos(azimuths), np.zeros_like(ranges)], axis=1
    )
    return points, np.array([p.power for p in peaks])[keep]


HANN_FIRST_SIDELOBE_DB = -31.5
"""Peak level of a Hann window's first sidelobe (F. J. Harris, "On the use of windows
for harmonic analysis with the DFT", Proc. IEEE 66(1), 1978, Table I), at 2.5 bins;
the sidelobes then fall 18 dB per octave."""


def _hann_sidelobe_envelope(offset_bins: np.ndarray) -> np.ndarray:
    """Power bound of Hann sidelobes ``offset_bins`` (natural bins) from a peak, +6 dB.

    1 inside the main lobe (|offset| <= 2), else ``4 * 10^(-3.15) * (2.5 / |offset|)^6``.
    """
    offset = np.abs(offset_bins)
    level = 4.0 * 10.0 ** (HANN_FIRST_SIDELOBE_DB / 10.0) * (2.5 / np.maximum(offset, 2.5)) ** 6
    return np.where(offset <= 2.0, 1.0, np.minimum(level, 1.0))


def _reject_sidelobes(
    points_m: np.ndarray, powers: np.ndarray, config: RadarConfig, array: AntennaArray
) -> np.ndarray:
    """Mask of peaks that no stronger peak's range or azimuth sidelobes explain.

    Offsets are measured in natural bins: range bins (``range_resolution_m``) and
    ULA beams (``delta sin(az) * n_ula * spacing / lambda``); the bound is the product
    of :func:`_hann_sidelobe_envelope` along both (separable windows).
    """
    ranges = np.linalg.norm(points_m, axis=1)
    sines = points_m[:, 0] / np.maximum(ranges, 1e-9)
    n_ula = len(array.azimuth_ula()[0])
    beam_scale = n_ula * array.element_spacing_m / config.wavelength_m
    order = np.argsort(-powers)
    keep = np.zeros(len(powers), dtype=bool)
    kept: list[int] = []
    for i in order:
        if kept:
            k = np.array(kept)
            bound = powers[k] * _hann_sidelobe_envelope(
                (ranges[i] - ranges[k]) / config.range_resolution_m
            ) * _hann_sidelobe_envelope((sines[i] - sines[k]) * beam_scale)
            if np.any(powers[i] < bound):
                continue
        keep[i] = True
        kept.append(i)
    return keep


def _above_clutter_floor(
    points_m: np.ndarray, powers: np.ndarray, *, margin_sigmas: float, min_points: int
) -> np.ndarray:
    """Peaks above the ground-clutter floor fitted to all peaks against log-range.

    A constant-gamma ground (sigma0 = gamma sin(psi)) gives peaks whose power falls
    as a power law of range; objects are a few peaks far above it. The floor is the
    Theil-Sen line of peak power (dB) against log10(range) over all peaks (robust to
    the object's peaks, a minority) plus ``margin_sigmas`` robust standard deviations
    (1.4826 MAD) of the residuals. Returns a boolean mask of the peaks above it.
    """
    from scipy.stats import theilslopes

    if len(powers) < min_points:
        return np.ones(len(powers), dtype=bool)
    log_range = np.log10(np.linalg.norm(points_m, axis=1))
    power_db = 10.0 * np.log10(powers)
    slope, intercept, _, _ = theilslopes(power_db, log_range)
    residual = power_db - (intercept + slope * log_range)
    centre = np.median(residual)
    sigma = 1.4826 * np.median(np.abs(residual - centre))
    return residual > centre + margin_sigmas * sigma
