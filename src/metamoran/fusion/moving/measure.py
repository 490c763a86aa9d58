"""Measurement of one coherent detection: velocity, angles, SNR and refined range.

The aliasing integer and TDM correction, the angles
(:mod:`metamoran.fusion.moving.angles`), the SNR over all virtual channels, and the
range from the exact DTFT of the beamformed fast-time samples, corrected for the
range-Doppler coupling of the beat frequency.
"""

from __future__ import annotations

import numpy as np
from scipy import fft as sp_fft

from ...radar.array import AntennaArray
from ...radar.config import RadarConfig
from ...radar.processing import compensate_tdm_doppler, doppler_velocities_mps, range_bin_to_m
from .angles import _direction, _estimate_angles, _resolve_alias
from .record import MovingDetection


def _measure_detection(
    doppler_row: np.ndarray,
    position: tuple[float, float],
    noise_per_channel: float,
    config: RadarConfig,
    array: AntennaArray,
    *,
    resolve_ambiguity: bool,
    azimuth_oversample: int,
) -> MovingDetection:
    """Velocity (aliasing resolved), TDM correction, angles, SNR and range of a peak.

    ``doppler_row`` is the Doppler spectrum's row of the peak, (tx, rx, range).
    """
    doppler_position, range_position = position
    channels = doppler_row[:, :, int(round(range_position)) % doppler_row.shape[-1]]
    n_loops = config.n_loops
    velocity_step_mps = float(np.diff(doppler_velocities_mps(config, n_loops)[:2])[0])
    measured_velocity_mps = (doppler_position - n_loops // 2) * velocity_step_mps
    alias = 0
    if resolve_ambiguity:
        alias = _resolve_alias(channels, measured_velocity_mps, config, array)
    velocity_mps = measured_velocity_mps + 2 * alias * config.max_velocity_mps
    corrected = compensate_tdm_doppler(channels, config, velocity_mps, tx_axis=0)
    azimuth_rad, elevation_rad, beam_power = _estimate_angles(
        corrected, config, array, oversample=azimuth_oversample
    )
    snr = beam_power / (channels.size * noise_per_channel) - 1.0
    range_position = _refine_range_bin(
        compensate_tdm_doppler(doppler_row, config, velocity_mps, tx_axis=0),
        int(round(range_position)), azimuth_rad, elevation_rad, config, array,
    )
    beat_range_m = float(range_bin_to_m(range_position, config, config.n_samples))
    range_m = beat_range_m - velocity_mps * config.adc_start_freq_hz / config.slope_hz_per_s
    return MovingDetection(
        range_m=float(range_m),
        azimuth_rad=float(azimuth_rad),
        elevation_rad=float(elevation_rad),
        velocity_mps=float(velocity_mps),
        snr_db=float(10.0 * np.log10(max(snr, 1e-3))),
    )


def _refine_range_bin(
    corrected_row: np.ndarray,
    range_bin: int,
    azimuth_rad: float,
    elevation_rad: float,
    config: RadarConfig,
    array: AntennaArray,
    *,
    step_bins: float = 0.01,
) -> float:
    """Fractional range bin of the beamformed peak, from the exact DTFT.

    The TDM-corrected channels are beamformed towards (azimuth, elevation) over all
    range bins; the inverse FFT returns the beamformed fast-time samples, whose DTFT
    is evaluated every ``step_bins`` within one bin of ``range_bin`` and its maximum
    taken. This is the zero-padded FFT interpolation of the range peak (unbiased for
    any window, unlike a parabola through three bins of a rectangular-window sinc).
    """
    positions = array.virtual_positions_m
    direction = _direction(azimuth_rad, elevation_rad)
    matched = np.exp(2j * np.pi * (positions @ direction) / config.wavelength_m)
    profile = np.einsum("tr,trk->k", matched, corrected_row)
    samples = sp_fft.ifft(profile)
    n = samples.shape[0]
    offsets = np.arange(-1.0, 1.0 + step_bins / 2, step_bins)
    kernel = np.exp(-2j * np.pi * np.outer(range_bin + offsets, np.arange(n)) / n)
    return float(range_bin + offsets[int(np.argmax(np.abs(kernel @ samples)))])
