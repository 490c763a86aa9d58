"""Moving objects to 320 m: Doppler detection with TDM-MIMO ambiguity resolution.

Static clutter (buildings, poles, parked cars) has zero radial velocity. Removing the
mean over the loops of a frame deletes it exactly, after which a 2-D range-Doppler
CFAR finds moving reflectors far weaker than the clutter (paper Sec. 4.3, "moving
objects", and Sec. 8.2, "Extremely Long Ranges": a car to 305 m, a stop sign to 298 m
and a person to 229 m, about 20 dB below the static clutter).

With 12 TDM chirps per loop the Doppler sampling period is the loop period and the
unambiguous radial velocity is only ``lambda / (4 T_loop)`` (about 1.35 m/s for
``PRESETS["range-320m"]``): every real car aliases. The true velocity is
``v = v_measured + 2 m v_max`` for an unknown integer ``m``. The TDM phase that a target
adds between the TX slots of one loop, ``4 pi v slot T_chirp / lambda``, depends on
``m`` (by ``2 pi m slot / n_slots``), so a wrong ``m`` leaves a phase error that
differs between TX. Virtual channels at the *same* position but fed by *different*
TX must have equal phase once the correction is right (REFERENCE.md §1: "Duplicated
positions can be used for Doppler-induced phase correction"). :func:`detect_moving`
tests every ``m`` and keeps the one with the most coherent duplicates, then corrects
the phases and estimates azimuth and elevation.

References
----------
Paper Sec. 4.3 (Doppler processing of moving objects, camera cueing) and Sec. 8.2.
TI, "MIMO Radar" (SWRA554), Sec. 3.2: TDM-MIMO Doppler-induced phase and its
compensation before angle estimation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import fft as sp_fft

from ..radar.array import AntennaArray
from ..radar.cfar import CfarResult, cfar_2d, find_peaks, parabolic_offset
from ..radar.config import RadarConfig
from ..radar.processing import (
    compensate_tdm_doppler,
    doppler_fft,
    doppler_velocities_mps,
    range_bin_to_m,
    range_fft,
    remove_static_clutter,
    tx_slot_delays_s,
)
from ..types import Capture

__all__ = [
    "MovingDetection",
    "detect_moving",
    "detection_map",
    "CAMERA_USEFUL_RANGE_M",
    "pan_tilt_rad",
    "moving_to_json",
    "moving_objects",
    "SweepCapture",
    "RangeSweep",
    "sweep_detection_range",
]

CAMERA_USEFUL_RANGE_M = 80.0
"""Range beyond which the camera's vision priors are not trusted, metres.

Source: REFERENCE.md §3: the metric monocular depth models (AdaBins, Depth Anything V2
outdoor) are trained to 80 m and no public model reports error beyond 80 m; objects
detected farther out get a pan/tilt cue for a zoom camera instead (paper Sec. 4.3).
"""


@dataclass(frozen=True)
class MovingDetection:
    """One moving reflector found by :func:`detect_moving`.

    Attributes
    ----------
    range_m : float
        Range from the radar origin (sub-bin interpolated, corrected for the
        range-Doppler coupling of the beat frequency).
    azimuth_rad, elevation_rad : float
        Direction in the radar frame (azimuth = atan2(x, y), positive right).
    velocity_mps : float
        Radial velocity after Doppler-ambiguity resolution (positive moving away).
    snr_db : float
        Signal-to-noise ratio after range, Doppler and angle processing (coherent over
        all virtual channels), against the CFAR noise estimate.
    """

    range_m: float
    azimuth_rad: float
    elevation_rad: float
    velocity_mps: float
    snr_db: float

    @property
    def position_m(self) -> np.ndarray:
        """(3,) position in the radar frame."""
        return _direction(self.azimuth_rad, self.elevation_rad) * self.range_m


def detect_moving(
    cube: np.ndarray,
    config: RadarConfig,
    array: AntennaArray,
    *,
    threshold_db: float = 5.0,
    guard_cells: tuple[int, int] = (2, 2),
    training_cells: tuple[int, int] = (4, 8),
    min_range_m: float = 1.0,
    zero_doppler_guard_bins: int = 0,
    max_detections: int = 32,
    resolve_ambiguity: bool = True,
    azimuth_oversample: int = 8,
    range_window: str | None = "boxcar",
    doppler_window: str | None = "boxcar",
) -> list[MovingDetection]:
    """Detect moving reflectors in one frame and estimate their range, angle and speed.

    Parameters
    ----------
    cube : ndarray, complex, shape (loops, tx, rx, samples)
        One frame, TX in TX-id order (``Capture.radar_cube()``).
    config : RadarConfig
        Chirp and TDM schedule of the frame.
    array : AntennaArray
        Antenna positions (TX-id and RX device order, as the cube).
    threshold_db : float
        Threshold over the CA-CFAR noise estimate of the coherent range-Doppler
        detection map (the largest azimuth beam over all aliasing hypotheses, see
        Notes). Noise-only frames of ``PRESETS["range-320m"]`` peak 3.8-4.3 dB over
        it (4 frames, 32k cells each), hence 5 dB.
    guard_cells, training_cells : tuple of int
        CFAR guard and training half-widths in (Doppler, range) bins.
    min_range_m : float
        Detections nearer than this are dropped (DC leakage, TX-RX coupling).
    zero_doppler_guard_bins : int
        Doppler bins either side of the zero-velocity bin left out of detection
        (the zero bin itself is always left out: with the rectangular Doppler window
        it is exactly zero after static-clutter removal). Default 0: a mover whose
        aliased velocity is within a bin of zero (a TDM blind speed, e.g. 5.2 m/s
        with ``PRESETS["range-120m"]``) is still seen in the neighbouring bin. Use 1
        on real captures with wind-blown clutter residue.
    max_detections : int
        At most this many detections, strongest first.
    resolve_ambiguity : bool
        Resolve the Doppler aliasing integer from the duplicated virtual positions
        (default). ``False`` keeps the measured (aliased) velocity, i.e. ``m = 0``.
    azimuth_oversample : int
        Zero-padding factor of the azimuth FFT over the virtual ULA before the
        parabolic refinement.
    range_window, doppler_window : str or None
        Windows of the range and Doppler FFTs (:func:`metamoran.radar.processing.window_weights`).
        Rectangular by default: static clutter is removed before the FFTs, so their
        sidelobes only matter around the movers themselves (handled by
        :func:`_reject_sidelobes`), and a Hann window would cost 1.76 dB of SNR in each.

    Returns
    -------
    list of MovingDetection
        Strongest first.

    Notes
    -----
    Steps: Hann-windowed range FFT, static-clutter removal (the mean over loops,
    which removes exactly what does not change within the frame) and Hann-windowed
    Doppler FFT (:mod:`metamoran.radar.processing`); a coherent detection map, for
    each (Doppler, range) cell the largest azimuth-beam power over the aliasing
    integers (TDM phase corrected per hypothesis, elevation-0 channels summed per
    virtual position, FFT over positions; about 5 dB more sensitive than summing
    channel powers at the same false-alarm rate); CA-CFAR and local maxima with
    sub-bin interpolation (:mod:`metamoran.radar.cfar`); per detection, the aliasing
    integer (:func:`_resolve_alias`), the TDM correction
    (:func:`metamoran.radar.processing.compensate_tdm_doppler`) and FFT beamforming
    over the azimuth ULA followed by an elevation search over all channels. The range
    is corrected for the Doppler shift of the beat frequency,
    ``R = c (f_beat - 2 v / lambda) / (2 S)``, i.e. ``R_measured - v f0 / S``.

    References
    ----------
    Paper Sec. 4.3 and Sec. 8.2; REFERENCE.md §1 (duplicated virtual positions).
    """
    cube = _check_cube(cube, config, array)
    spectrum = doppler_fft(
        remove_static_clutter(range_fft(cube, window=range_window), axis=0),
        window=doppler_window,
        axis=0,
    )
    power_map = _beam_max_power(spectrum, config, array)  # (doppler, range)
    cfar = _threshold(
        power_map,
        config,
        threshold_db=threshold_db,
        guard_cells=guard_cells,
        training_cells=training_cells,
        min_range_m=min_range_m,
        zero_doppler_guard_bins=zero_doppler_guard_bins,
    )
    noise_per_channel = _channel_noise_power(spectrum)
    detections = []
    peaks = _reject_sidelobes(find_peaks(power_map, cfar), power_map.shape[0])
    for peak in peaks[:max_detections]:
        doppler_bin, range_bin = peak.index
        detections.append(
            _measure_detection(
                spectrum[doppler_bin],
                peak.position,
                noise_per_channel[range_bin],
                config,
                array,
                resolve_ambiguity=resolve_ambiguity,
                azimuth_oversample=azimuth_oversample,
            )
        )
    detections.sort(key=lambda det: -det.snr_db)
    return detections


def detection_map(
    cube: np.ndarray,
    config: RadarConfig,
    array: AntennaArray,
    *,
    range_window: str | None = "boxcar",
    doppler_window: str | None = "boxcar",
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The coherent range-Doppler map that :func:`detect_moving` thresholds.

    Returns
    -------
    power : ndarray (n_loops, n_samples)
        Largest azimuth-beam power over the aliasing integers per (Doppler, range) cell,
        after static-clutter removal (see :func:`_beam_max_power`).
    velocity_mps : ndarray (n_loops,)
        Measured (aliased) velocity of each row.
    range_m : ndarray (n_samples,)
        Range of each column (before the range-Doppler coupling correction).
    """
    cube = _check_cube(cube, config, array)
    spectrum = doppler_fft(
        remove_static_clutter(range_fft(cube, window=range_window), axis=0),
        window=doppler_window,
        axis=0,
    )
    range_m = range_bin_to_m(np.arange(config.n_samples), config, config.n_samples)
    return (
        _beam_max_power(spectrum, config, array),
        doppler_velocities_mps(config, config.n_loops),
        range_m,
    )


# --- step helpers -----------------------------------------------------------------------


def _check_cube(cube: np.ndarray, config: RadarConfig, array: AntennaArray) -> np.ndarray:
    cube = np.asarray(cube)
    expected = (config.n_loops, array.n_tx, array.n_rx, config.n_samples)
    if cube.ndim != 4 or cube.shape != expected:
        raise ValueError(f"radar cube shape: expected {expected}, found {cube.shape}")
    if len(config.tx_order) != array.n_tx:
        raise ValueError(
            f"tx_order has {len(config.tx_order)} slots for {array.n_tx} TX "
            "(one chirp per TX per loop expected)"
        )
    return cube.astype(np.complex64, copy=False)


def _beam_max_power(
    spectrum: np.ndarray,
    config: RadarConfig,
    array: AntennaArray,
    *,
    elevated_rows: bool = True,
) -> np.ndarray:
    """Coherent detection statistic: max over aliasing integers and azimuth beams.

    For each Doppler bin and each aliasing integer ``m`` the TDM phase is corrected,
    the elevation-0 channels are placed at their virtual positions, those that share
    a position summed (duplicates add coherently only under the right ``m``), and an
    FFT over the uniform array forms azimuth beams. The map holds, per (Doppler,
    range) cell, the largest beam power over ``m`` and azimuth. This equals
    beamforming every cell with all elevation-0 channels for every ``m`` and keeping
    the best, done with one FFT per ``m``; it is coherent over 144 channels, where a
    sum of channel powers gains only about their square root. With ``elevated_rows``
    the channels of the TX above the azimuth row (TX1-3, 1-6 half-wavelengths up) join
    at their azimuth positions as if the target were at elevation 0 (192 channels,
    +1.25 dB): at long range targets are within a degree of the horizon, where the
    highest row's phase error is under 0.35 rad.
    """
    grid = array.virtual_grid_index
    row0 = [t for t in range(array.n_tx) if np.all(grid[t, :, 1] == 0)]
    tx_rows = list(range(array.n_tx)) if elevated_rows else row0
    positions = grid[..., 0] - min(grid[t, :, 0].min() for t in row0)
    if positions[tx_rows].min() < 0:
        raise ValueError("elevated virtual channels lie outside the azimuth row")
    n_fft = int(2 ** math.ceil(math.log2(positions[tx_rows].max() + 1)))
    n_doppler, _, _, n_range = spectrum.shape
    measured_mps = (np.arange(n_doppler) - n_doppler // 2) * config.velocity_resolution_mps
    channels = np.ascontiguousarray(np.moveaxis(spectrum[:, tx_rows], 0, 2))  # (tx, rx, d, r)
    n_slots = len(config.tx_order)
    best = np.zeros((n_doppler, n_range), dtype=np.float32)
    ula = np.zeros((n_fft, n_doppler, n_range), dtype=np.complex64)
    for alias in range(-(n_slots // 2), n_slots - n_slots // 2):
        velocity = measured_mps + 2 * alias * config.max_velocity_mps
        correction = np.stack([_tdm_correction(v, config) for v in velocity]).astype(np.complex64)
        ula[:] = 0
        for row, t in enumerate(tx_rows):
            weight = correction[:, t][:, None]
            for r in range(array.n_rx):
                ula[positions[t, r]] += channels[row, r] * weight
        beams = sp_fft.fft(ula, axis=0)
        np.maximum(best, (beams.real**2 + beams.imag**2).max(axis=0), out=best)
    return best


def _channel_noise_power(spectrum: np.ndarray) -> np.ndarray:
    """(range,) noise power per channel and cell: median over Doppler and channels.

    Moving targets fill a few Doppler cells; the median over all Doppler bins and
    channels of ``|X|^2`` is ``ln 2`` times the mean of complex Gaussian noise.
    """
    power = np.abs(spectrum) ** 2
    return np.median(power.reshape(-1, power.shape[-1]), axis=0) / math.log(2.0)


def _threshold(
    power_map: np.ndarray,
    config: RadarConfig,
    *,
    threshold_db: float,
    guard_cells: tuple[int, int],
    training_cells: tuple[int, int],
    min_range_m: float,
    zero_doppler_guard_bins: int,
) -> CfarResult:
    """CA-CFAR noise of the beam-max map, a fixed threshold over it, cells allowed.

    The CA noise estimate comes from :func:`metamoran.radar.cfar.cfar_2d` (Doppler
    wraps around); its ``pfa``-derived factor assumes exponential cells, which the
    max over ~1500 beams is not, so the threshold is ``threshold_db`` over the noise
    estimate instead (measured: noise-only frames peak at 3.8-4.3 dB, see notes).
    """
    ca = cfar_2d(
        power_map,
        method="ca",
        guard_cells=guard_cells,
        training_cells=training_cells,
        boundary=("wrap", "reflect"),
    )
    threshold = ca.noise_power * 10.0 ** (threshold_db / 10.0)
    n_doppler, _ = power_map.shape
    allowed = np.ones(power_map.shape, dtype=bool)
    allowed[:, : int(math.ceil(min_range_m / config.range_resolution_m))] = False
    centre = n_doppler // 2
    allowed[max(centre - zero_doppler_guard_bins, 0) : centre + zero_doppler_guard_bins + 1] = False
    allowed[centre] = False
    return CfarResult(
        detections=(power_map > threshold) & allowed,
        noise_power=ca.noise_power,
        threshold_power=threshold,
        alpha=10.0 ** (threshold_db / 10.0),
    )


def _sidelobe_envelope(offset_bins: float) -> float:
    """Power bound of a rectangular window's sidelobes ``offset_bins`` from the peak.

    ``sinc^2`` sidelobe k peaks near ``k + 0.5`` bins at ``1 / (pi (k + 0.5))^2``; the
    bound ``2 / (pi (|offset| - 0.5))^2`` lies above it with a 3 dB margin (and above
    any tapered window's sidelobes); inside the main lobe (|offset| <= 1) it is 1.
    """
    offset = abs(offset_bins)
    if offset <= 1.0:
        return 1.0
    return min(1.0, 2.0 / (np.pi * (offset - 0.5)) ** 2)


def _reject_sidelobes(peaks: list, n_doppler: int) -> list:
    """Drop peaks that a stronger peak's range and Doppler sidelobes can explain.

    A peak is kept unless some stronger kept peak ``p`` has
    ``power < power_p * envelope(d_doppler) * envelope(d_range)``
    (:func:`_sidelobe_envelope`; Doppler offsets wrap around). Real movers weaker than
    a nearby mover's sidelobes are lost too: the price of the untapered FFTs.
    """
    kept = []
    for peak in peaks:  # strongest first
        explained = False
        for strong in kept:
            d_doppler = (peak.position[0] - strong.position[0] + n_doppler / 2) % n_doppler
            d_doppler -= n_doppler / 2
            d_range = peak.position[1] - strong.position[1]
            bound = strong.power * _sidelobe_envelope(d_doppler) * _sidelobe_envelope(d_range)
            if peak.power < bound:
                explained = True
                break
        if not explained:
            kept.append(peak)
    return kept


def _log_power(values: np.ndarray) -> np.ndarray:
    return np.log(np.maximum(values, np.finfo(float).tiny))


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


def _tdm_correction(velocity_mps: float, config: RadarConfig) -> np.ndarray:
    """(n_tx,) factors removing the Doppler phase each TX's chirp slot accumulates."""
    delays_s = tx_slot_delays_s(config, len(config.tx_order))
    phase = 4.0 * np.pi * velocity_mps * delays_s / config.wavelength_m
    return np.exp(-1j * phase)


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
    grid = array.virtual_grid_index
    tx, rx = np.nonzero(grid[..., 1] == 0)
    positions = grid[tx, rx, 0] - grid[tx, rx, 0].min()
    n_fft = 4 * int(2 ** math.ceil(math.log2(positions.max() + 1)))
    n_slots = len(config.tx_order)
    candidates = np.arange(-(n_slots // 2), n_slots - n_slots // 2)
    scores = []
    for alias in candidates:
        velocity = measured_velocity_mps + 2 * alias * config.max_velocity_mps
        corrected = (channels * _tdm_correction(velocity, config)[:, None])[tx, rx]
        ula = np.zeros(n_fft, dtype=complex)
        np.add.at(ula, positions, corrected)
        scores.append(np.max(np.abs(sp_fft.fft(ula)) ** 2))
    return int(candidates[int(np.argmax(scores))])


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
    # Phase along the ULA is -2 pi n spacing sin(az) / lambda; the FFT's kernel
    # exp(-j 2 pi k n / N) matches it at k = -N spacing sin(az) / lambda.
    spectrum = np.abs(sp_fft.fft(ula, n_fft)) ** 2
    peak = int(np.argmax(spectrum))
    logs = _log_power(spectrum)
    frac = parabolic_offset(logs[peak - 1], logs[peak], logs[(peak + 1) % n_fft])
    k = (peak + frac + n_fft / 2) % n_fft - n_fft / 2
    sin_az = np.clip(-k * config.wavelength_m / (n_fft * array.element_spacing_m), -1.0, 1.0)
    azimuth_rad = float(np.arcsin(sin_az))
    elevation_rad, power = _search_elevation(channels, azimuth_rad, config, array)
    return azimuth_rad, elevation_rad, power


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


# --- camera cue and result.json ---------------------------------------------------------


def pan_tilt_rad(
    detection: MovingDetection, *, camera_position_m: np.ndarray | None = None
) -> tuple[float, float]:
    """Pan and tilt that point a camera at ``camera_position_m`` to the detection.

    Parameters
    ----------
    detection : MovingDetection
    camera_position_m : array-like (3,), optional
        Camera centre in the radar frame (``Extrinsics.translation_m``); the origin
        when absent.

    Returns
    -------
    pan_rad, tilt_rad : float
        Pan = atan2(x, y) and tilt = atan2(z, hypot(x, y)) of the camera-to-target
        vector in the radar frame's axes (pan positive right, tilt positive up).

    References
    ----------
    Paper Sec. 4.3: Doppler detections cue a pan/tilt/zoom camera.
    """
    offset = detection.position_m
    if camera_position_m is not None:
        offset = offset - np.asarray(camera_position_m, dtype=float)
    return (
        float(math.atan2(offset[0], offset[1])),
        float(math.atan2(offset[2], math.hypot(offset[0], offset[1]))),
    )


def moving_to_json(
    detections: list[MovingDetection],
    *,
    camera_useful_range_m: float = CAMERA_USEFUL_RANGE_M,
    camera_position_m: np.ndarray | None = None,
) -> list[dict]:
    """The ``moving`` list of ``result.json`` (CAPTURE_FORMAT.md, extended compatibly).

    Each entry has the contract's keys ``range_m``, ``azimuth_deg``, ``velocity_mps``,
    ``snr_db`` and the optional ``elevation_deg``; detections beyond
    ``camera_useful_range_m`` also carry ``pan_deg`` and ``tilt_deg`` (see
    :func:`pan_tilt_rad`) to point a zoom camera.
    """
    entries = []
    for det in detections:
        entry = {
            "range_m": round(det.range_m, 3),
            "azimuth_deg": round(math.degrees(det.azimuth_rad), 3),
            "velocity_mps": round(det.velocity_mps, 3),
            "snr_db": round(det.snr_db, 2),
            "elevation_deg": round(math.degrees(det.elevation_rad), 3),
        }
        if det.range_m > camera_useful_range_m:
            pan_rad, tilt_rad = pan_tilt_rad(det, camera_position_m=camera_position_m)
            entry["pan_deg"] = round(math.degrees(pan_rad), 3)
            entry["tilt_deg"] = round(math.degrees(tilt_rad), 3)
        entries.append(entry)
    return entries


def moving_objects(
    capture: Capture,
    *,
    cube: np.ndarray | None = None,
    objects: list | None = None,
    camera_useful_range_m: float = CAMERA_USEFUL_RANGE_M,
    **detect_options: object,
) -> list[dict]:
    """Pipeline hook: the ``moving`` list of ``result.json`` for one capture.

    Parameters
    ----------
    capture : Capture
        The capture (its config, array and extrinsics are used).
    cube : ndarray, optional
        The (calibrated) frame; ``capture.radar_cube()`` when absent.
    objects : list of ObjectResult, optional
        The camera objects of a fusion run. Those without a depth (status
        ``not_found``) whose azimuth span overlaps a moving detection get the
        detection's range as depth, status ``ok`` and a note
        (:func:`metamoran.fusion.association.apply_doppler_depths`); changed in place.
    camera_useful_range_m : float
        Detections beyond this range carry a pan/tilt cue (:func:`moving_to_json`).
    **detect_options
        Passed to :func:`detect_moving`.

    Returns
    -------
    list of dict
        :func:`moving_to_json` of :func:`detect_moving`.
    """
    cube = capture.radar_cube() if cube is None else cube
    detections = detect_moving(cube, capture.config, capture.array, **detect_options)
    if objects:
        from .association import apply_doppler_depths

        apply_doppler_depths(objects, detections)
    camera_position_m = None
    if capture.extrinsics is not None:
        camera_position_m = capture.extrinsics.translation_m
    return moving_to_json(
        detections,
        camera_useful_range_m=camera_useful_range_m,
        camera_position_m=camera_position_m,
    )


# --- detection range against distance (the paper's Fig. "dop_longrange") -----------------


@dataclass(frozen=True)
class SweepCapture:
    """One simulated frame of a range sweep and the truth of its moving target.

    ``truth_range_m`` is the target's depth (its nearest scatterer, the paper's d*),
    ``truth_azimuth_rad`` the azimuth of its centroid and ``truth_azimuth_span_rad``
    the (min, max) azimuth of its scatterers.
    """

    cube: np.ndarray
    config: RadarConfig
    array: AntennaArray
    truth_range_m: float
    truth_azimuth_rad: float
    truth_velocity_mps: float
    truth_azimuth_span_rad: tuple[float, float] | None = None


@dataclass(frozen=True)
class RangeSweep:
    """Detection of one class of target against range, over seeds.

    Arrays are (n_ranges, n_seeds); ``snr_db`` and ``range_error_m`` (detected range
    minus true depth) are NaN where the target was missed.
    """

    label: str
    range_m: np.ndarray
    seeds: tuple[int, ...]
    detected: np.ndarray
    snr_db: np.ndarray
    range_error_m: np.ndarray

    @property
    def detection_rate(self) -> np.ndarray:
        """(n_ranges,) fraction of seeds in which the target was detected."""
        return self.detected.mean(axis=1)

    @property
    def max_detection_range_m(self) -> float:
        """Farthest swept range up to which every swept range has a detection rate of
        at least one half (NaN when the nearest one already fails)."""
        reached = float("nan")
        for range_m, rate in zip(self.range_m, self.detection_rate, strict=True):
            if rate < 0.5:
                break
            reached = float(range_m)
        return reached

    def median_snr_db(self) -> np.ndarray:
        """(n_ranges,) median SNR over the seeds where detected (NaN if none)."""
        return _nan_median(self.snr_db)

    def median_abs_range_error_m(self) -> np.ndarray:
        """(n_ranges,) median |range error| over the seeds where detected."""
        return _nan_median(np.abs(self.range_error_m))

    def to_dict(self) -> dict:
        return {
            "label": self.label,
            "range_m": [float(r) for r in self.range_m],
            "seeds": list(self.seeds),
            "detection_rate": [float(r) for r in self.detection_rate],
            "median_snr_db": [_json_float(v) for v in self.median_snr_db()],
            "median_abs_range_error_m": [_json_float(v) for v in self.median_abs_range_error_m()],
            "max_detection_range_m": _json_float(self.max_detection_range_m),
        }


def _nan_median(values: np.ndarray) -> np.ndarray:
    out = np.full(values.shape[0], np.nan)
    for i, row in enumerate(values):
        finite = row[np.isfinite(row)]
        if finite.size:
            out[i] = float(np.median(finite))
    return out


def _json_float(value: float) -> float | None:
    return round(float(value), 3) if np.isfinite(value) else None


def sweep_detection_range(
    ranges_m: np.ndarray,
    *,
    labels: tuple[str, ...] = ("car", "stop sign", "person"),
    seeds: tuple[int, ...] = (0,),
    simulate=None,
    scenario: str = "long-range-moving",
    match_range_m: float = 3.0,
    match_azimuth_deg: float = 1.5,
    **detect_options: object,
) -> dict[str, RangeSweep]:
    """Detect a moving target of each class at each range: SNR and range error curves.

    Parameters
    ----------
    ranges_m : array-like
        Target distances, ascending.
    labels : tuple of str
        Target classes.
    seeds : tuple of int
        Scene seeds (placement, clutter, heading, speed, scatterer phases, noise).
    simulate : callable, optional
        ``simulate(label, range_m, seed) -> SweepCapture``. Default: the simulator's
        ``scenario`` scene (:func:`metamoran.sim.scenarios.make_scene` with that label
        and distance; its own radar preset, ``PRESETS["range-320m"]`` beyond ~100 m)
        rendered by :func:`metamoran.sim.radar_signal.simulate_scene`.
    scenario : str
        Scenario of the default ``simulate``.
    match_range_m, match_azimuth_deg : float
        A detection is the target's when within these of its true depth and of its
        azimuth span (a car's strongest scatterer may lie a few metres behind its
        nearest point).
    **detect_options
        Passed to :func:`detect_moving`.

    Returns
    -------
    dict
        ``{label: RangeSweep}``.

    References
    ----------
    Paper Sec. 8.2 and Fig. "dop_longrange": received signal strength and depth error
    against range for a moving car, person and stop sign to 320 m.
    """
    ranges_m = np.asarray(ranges_m, dtype=float)
    if ranges_m.ndim != 1 or np.any(np.diff(ranges_m) <= 0):
        raise ValueError("ranges_m must be a 1-D ascending sequence")
    simulate = _scenario_simulator(scenario) if simulate is None else simulate
    sweeps = {}
    for label in labels:
        shape = (len(ranges_m), len(seeds))
        detected = np.zeros(shape, dtype=bool)
        snr_db = np.full(shape, np.nan)
        error_m = np.full(shape, np.nan)
        for i, range_m in enumerate(ranges_m):
            for j, seed in enumerate(seeds):
                frame = simulate(label, float(range_m), int(seed))
                det = _match_target(
                    detect_moving(frame.cube, frame.config, frame.array, **detect_options),
                    frame,
                    match_range_m=match_range_m,
                    match_azimuth_rad=math.radians(match_azimuth_deg),
                )
                if det is not None:
                    detected[i, j] = True
                    snr_db[i, j] = det.snr_db
                    error_m[i, j] = det.range_m - frame.truth_range_m
        sweeps[label] = RangeSweep(label, ranges_m, tuple(seeds), detected, snr_db, error_m)
    return sweeps


def _match_target(
    detections: list[MovingDetection],
    frame: SweepCapture,
    *,
    match_range_m: float,
    match_azimuth_rad: float,
) -> MovingDetection | None:
    low, high = frame.truth_azimuth_span_rad or (frame.truth_azimuth_rad,) * 2
    close = [
        det for det in detections
        if abs(det.range_m - frame.truth_range_m) <= match_range_m
        and low - match_azimuth_rad <= det.azimuth_rad <= high + match_azimuth_rad
    ]
    return max(close, key=lambda det: det.snr_db) if close else None


def _scenario_simulator(scenario: str):
    """``simulate(label, range_m, seed)`` on the simulator's scenario scenes."""
    from ..radar.array import mmwcas_array
    from ..sim.radar_signal import simulate_scene
    from ..sim.scenarios import make_scene, scene_config

    array = mmwcas_array()

    def simulate(label: str, range_m: float, seed: int) -> SweepCapture:
        scene = make_scene(scenario, seed=seed, label=label, distance_m=range_m)
        config = scene_config(scene)
        target = next(o for o in scene.objects if o.instance_id == scene.meta["target_id"])
        positions_m = np.asarray(target.scatterers.positions_m)
        centroid_m = positions_m.mean(axis=0)
        line_of_sight = centroid_m / np.linalg.norm(centroid_m)
        cube = simulate_scene(scene, config=config, array=array, n_frames=1, seed=seed)[0]
        azimuths = np.arctan2(positions_m[:, 0], positions_m[:, 1])
        return SweepCapture(
            cube=cube,
            config=config,
            array=array,
            truth_range_m=float(np.linalg.norm(positions_m, axis=1).min()),
            truth_azimuth_rad=float(math.atan2(centroid_m[0], centroid_m[1])),
            truth_velocity_mps=float(np.dot(target.velocity_mps, line_of_sight)),
            truth_azimuth_span_rad=(float(azimuths.min()), float(azimuths.max())),
        )

    return simulate
