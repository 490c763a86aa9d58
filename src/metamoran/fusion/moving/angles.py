"""Doppler-alias resolution and angle estimation of one detection.

The aliasing integer ``m`` is the one whose TDM correction makes the duplicated virtual
positions, fed by different TX, coherent (REFERENCE.md §1; TI SWRA554 Sec. 3.2); then
azimuth from an FFT over the virtual ULA with parabolic refinement and elevation from a
search over all virtual channels (paper Sec. 5.3).
"""

from __future__ import annotations

import math

import numpy as np
from scipy import fft as sp_fft

from ...radar.array import AntennaArray
from ...radar.cfar import parabolic_offset
from ...radar.config import RadarConfig
from .beams import _tdm_correction


def _log_power(values: np.ndarray) -> np.ndarray:
    return np.log(np.maximum(values, np.finfo(float).tiny))


def _duplicate_groups(array: AntennaArray) -> list[tuple[np.ndarray, np.ndarray]]:
    """Virtual positions shared by channels of different TX: (tx, rx) index arrays."""
    grid = array.virtual_grid_index
    keys = grid[..., 0] * 10_000 + grid[..., 1]
    groups = []
    for key in np.unique(keys):
        tx, rx = np.nonzero(keys == key)
        if len(np.unique(tx)) > 1:
            groups.append((tx, rx))
    return groups


def _resolve_alias(
    channels: np.ndarray, measured_velocity_mps: float, config: RadarConfig, array: AntennaArray
) -> int:
    """Aliasing integer m whose TDM correction makes the virtual array coherent.

    For each candidate ``m`` in ``-n_slots/2 .. n_slots/2 - 1`` the channels are
    corrected, the elevation-0 channels summed per virtual position (so duplicated
    positions fed by different TX add coherently only under the right ``m``) and the
    score is the largest azimuth beam power of that array. A wrong ``m`` leaves a
    phase error linear in the TX slot: the duplicates disagree and the TX and RX
    halves of the array point to different angles, so the beam peak drops.
    Returns 0 when the array has no duplicated positions (nothing to test against).
    """
    if not _duplicate_groups(array):
        return 0
    candidates, spectra = _alias_beam_spectra(channels, measured_velocity_mps, config, array)
    return int(candidates[int(np.argmax(spectra.max(axis=1)))])


def _resolve_alias_and_azimuth(
    frame_channels: list[np.ndarray],
    measured_velocities_mps: list[float],
    config: RadarConfig,
    array: AntennaArray,
    *,
    resolve_ambiguity: bool,
) -> tuple[int, float]:
    """Aliasing integer and azimuth of a detection seen over several frames.

    The :func:`_resolve_alias` beam spectra of each frame (its channels corrected with
    its own measured velocity plus ``2 m v_max``) are summed over the frames, and the
    ``(m, beam)`` of the largest sum taken (``m`` = 0 without ``resolve_ambiguity``);
    the azimuth is that beam, parabolically refined. One frame's weak cell often
    picks a wrong ``m``, whose residual TDM phase moves the beam to another azimuth;
    the frames together pick it more reliably.
    """
    spectra = None
    for channels, velocity in zip(frame_channels, measured_velocities_mps, strict=True):
        candidates, frame = _alias_beam_spectra(channels, velocity, config, array)
        spectra = frame if spectra is None else spectra + frame
    if resolve_ambiguity and _duplicate_groups(array):
        row = int(np.argmax(spectra.max(axis=1)))
    else:
        row = int(np.flatnonzero(candidates == 0)[0])
    spectrum = spectra[row]
    return int(candidates[row]), _beam_azimuth_rad(spectrum, int(np.argmax(spectrum)),
                                                   config, array)


def _alias_beam_spectra(
    channels: np.ndarray, measured_velocity_mps: float, config: RadarConfig, array: AntennaArray
) -> tuple[np.ndarray, np.ndarray]:
    """Candidate aliasing integers and, per candidate, the azimuth beam powers (4x
    oversampled FFT over the virtual positions) of the elevation-0 channels corrected
    for ``measured_velocity + 2 m v_max`` and summed per position."""
    grid = array.virtual_grid_index
    tx, rx = np.nonzero(grid[..., 1] == 0)
    positions = grid[tx, rx, 0] - grid[tx, rx, 0].min()
    n_fft = 4 * int(2 ** math.ceil(math.log2(positions.max() + 1)))
    n_slots = len(config.tx_order)
    candidates = np.arange(-(n_slots // 2), n_slots - n_slots // 2)
    spectra = np.empty((len(candidates), n_fft))
    for row, alias in enumerate(candidates):
        velocity = measured_velocity_mps + 2 * alias * config.max_velocity_mps
        corrected = (channels * _tdm_correction(velocity, config)[:, None])[tx, rx]
        ula = np.zeros(n_fft, dtype=complex)
        np.add.at(ula, positions, corrected)
        spectra[row] = np.abs(sp_fft.fft(ula)) ** 2
    return candidates, spectra


def _direction(azimuth_rad: float, elevation_rad: float) -> np.ndarray:
    return np.array(
        [
            math.sin(azimuth_rad) * math.cos(elevation_rad),
            math.cos(azimuth_rad) * math.cos(elevation_rad),
            math.sin(elevation_rad),
        ]
    )


def _estimate_angles(
    channels: np.ndarray, config: RadarConfig, array: AntennaArray, *, oversample: int
) -> tuple[float, float, float]:
    """Azimuth from an FFT over the virtual ULA, then elevation over all channels.

    Returns azimuth, elevation and the beamformed power ``|a^H x|^2`` over all
    channels at that direction (the matched filter of the far-field model, whose
    phase is ``-2 pi u . p_virtual / lambda``).
    """
    tx_index, rx_index = array.azimuth_ula()
    ula = channels[tx_index, rx_index]
    n_fft = int(2 ** math.ceil(math.log2(len(ula) * oversample)))
    spectrum = np.abs(sp_fft.fft(ula, n_fft)) ** 2
    azimuth_rad = _beam_azimuth_rad(spectrum, int(np.argmax(spectrum)), config, array)
    elevation_rad, power = _search_elevation(channels, azimuth_rad, config, array)
    return azimuth_rad, elevation_rad, power


def _beam_azimuth_rad(
    powers: np.ndarray, peak: int, config: RadarConfig, array: AntennaArray
) -> float:
    """Azimuth of beam ``peak`` of the FFT beam powers ``powers`` (n_fft,) over virtual
    positions spaced ``array.element_spacing_m``, refined by a parabola through the log
    powers of it and its two neighbours (wrapping around)."""
    n_fft = powers.size
    logs = _log_power(powers)
    frac = parabolic_offset(logs[peak - 1], logs[peak], logs[(peak + 1) % n_fft])
    k = (peak + frac + n_fft / 2) % n_fft - n_fft / 2
    # Phase along the ULA is -2 pi n spacing sin(az) / lambda; the FFT's kernel
    # exp(-j 2 pi k n / N) matches it at k = -N spacing sin(az) / lambda.
    sin_az = np.clip(-k * config.wavelength_m / (n_fft * array.element_spacing_m), -1.0, 1.0)
    return float(np.arcsin(sin_az))


def _beam_width_sin(config: RadarConfig, array: AntennaArray) -> float:
    """Azimuth beam width of the virtual ULA in sine of azimuth, ``lambda / D`` (``D``
    its aperture: positions times element spacing)."""
    return config.wavelength_m / (array.azimuth_ula()[0].size * array.element_spacing_m)


def _search_elevation(
    channels: np.ndarray, azimuth_rad: float, config: RadarConfig, array: AntennaArray
) -> tuple[float, float]:
    positions = array.virtual_positions_m.reshape(-1, 3)
    x = channels.reshape(-1)
    grid = np.deg2rad(np.arange(-30.0, 30.01, 0.5))
    directions = np.stack(
        [
            np.sin(azimuth_rad) * np.cos(grid),
            np.cos(azimuth_rad) * np.cos(grid),
            np.sin(grid),
        ],
        axis=-1,
    )
    matched = np.exp(2j * np.pi * (directions @ positions.T) / config.wavelength_m)
    powers = np.abs(matched @ x) ** 2
    best = int(np.argmax(powers))
    if 0 < best < len(grid) - 1:
        logs = _log_power(powers[best - 1 : best + 2])
        frac = parabolic_offset(*logs)
        step = grid[1] - grid[0]
        return float(grid[best] + frac * step), float(powers[best])
    return float(grid[best]), float(powers[best])
