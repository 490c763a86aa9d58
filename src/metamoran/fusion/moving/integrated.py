"""The Doppler-integrating detector: movers whose return spreads over Doppler (walkers).

A walking person's limbs spread its return over about ``2 gait_half_width_mps`` of
radial velocity (van Dorp and Groen, IEE Proc. Radar Sonar Navig. 150(5), 2003), so
the normalised beam powers are summed over a circular Doppler window (Richards,
*Fundamentals of Radar Signal Processing*, Sec. 6.3, non-coherent integration); its
detections are measured on the integrated map and kept when no coherent detection
explains them.
"""

from __future__ import annotations

import math

import numpy as np

from ...radar.array import AntennaArray
from ...radar.cfar import parabolic_offset
from ...radar.config import RadarConfig
from ...radar.processing import range_bin_to_m
from .angles import _beam_azimuth_rad, _beam_width_sin, _log_power, _resolve_alias
from .coherent import _sidelobe_envelope
from .record import MovingDetection
from .spectrum import _doppler_row


def _gait_window_bins(config: RadarConfig, n_doppler: int, half_width_mps: float) -> int:
    """Doppler bins spanned by ``+-half_width_mps``, at most the whole axis less zero."""
    if half_width_mps <= 0:
        raise ValueError(f"gait_half_width_mps must be > 0, got {half_width_mps}")
    bins = int(round(2.0 * half_width_mps / config.velocity_resolution_mps)) + 1
    return int(min(max(bins, 1), max(n_doppler - 1, 1)))


def _detect_integrated(
    powers: np.ndarray,
    allowed: np.ndarray,
    spectrum: np.ndarray,
    config: RadarConfig,
    array: AntennaArray,
    *,
    window_bins: int,
    tau: float,
    resolve_ambiguity: bool,
) -> list[MovingDetection]:
    """Doppler-integrated detections: per range bin the best (window, beam) sum over ``tau``.

    ``powers`` are the normalised (doppler, range, beam) maxima over the aliasing
    integers; excluded Doppler rows count zero (so a window across them integrates
    fewer noise terms and stays under the false-alarm bound).
    """
    n_doppler, n_range, n_fft = powers.shape
    open_rows = allowed.any(axis=1)
    if window_bins >= n_doppler - 1:
        sums = _open_row_sum(powers, open_rows)[None]  # one window: the whole axis
        starts = np.zeros(1, dtype=int)
    else:
        masked = powers * open_rows[:, None, None]
        padded = np.concatenate([masked, masked[: window_bins - 1]], axis=0)
        cumulative = np.cumsum(padded, axis=0, dtype=np.float64)
        cumulative = np.concatenate([np.zeros((1, n_range, n_fft)), cumulative], axis=0)
        sums = (cumulative[window_bins:] - cumulative[:-window_bins])[:n_doppler]
        starts = np.arange(n_doppler)
    best_window = sums.max(axis=2)  # (window, range)
    per_range = best_window.max(axis=0)
    noise_mean = window_bins * _harmonic_number(len(config.tx_order))
    found = []
    for range_bin in _range_peaks(per_range, allowed.any(axis=0), tau):
        w = int(np.argmax(best_window[:, range_bin]))
        beam = int(np.argmax(sums[w, range_bin]))
        rows = (starts[w] + np.arange(window_bins)) % n_doppler
        doppler_bin = int(rows[np.argmax(powers[rows, range_bin, beam] * open_rows[rows])])
        found.append(
            _measure_integrated(
                _doppler_row(spectrum, doppler_bin), doppler_bin, range_bin, beam,
                sums[w], per_range, config, array,
                snr=float(per_range[range_bin]) - noise_mean,
                resolve_ambiguity=resolve_ambiguity,
            )
        )
    return found


def _range_peaks(per_range: np.ndarray, range_ok: np.ndarray, tau: float) -> np.ndarray:
    """Range bins of ``per_range`` over ``tau``, open and not below either neighbour,
    strongest first."""
    left = np.concatenate([[-np.inf], per_range[:-1]])
    right = np.concatenate([per_range[1:], [-np.inf]])
    candidates = np.nonzero((per_range > tau) & range_ok & (per_range >= left)
                            & (per_range >= right))[0]
    return candidates[np.argsort(-per_range[candidates])]


def _map_range_m(per_range: np.ndarray, range_bin: int, velocity_mps: float,
                 config: RadarConfig) -> float:
    """Range of peak ``range_bin`` of an integrated map's ``per_range`` profile: a
    parabola through the log values of it and its neighbours, corrected for the
    range-Doppler coupling of the beat frequency (``R_measured - v f0 / S``)."""
    logs = _log_power(per_range)
    frac_range = 0.0
    if 0 < range_bin < per_range.size - 1:
        frac_range = float(parabolic_offset(logs[range_bin - 1], logs[range_bin],
                                            logs[range_bin + 1]))
    beat_range_m = float(range_bin_to_m(range_bin + frac_range, config, config.n_samples))
    return beat_range_m - velocity_mps * config.adc_start_freq_hz / config.slope_hz_per_s


def _open_row_sum(powers: np.ndarray, open_rows: np.ndarray) -> np.ndarray:
    """``(powers * open_rows[:, None, None]).sum(axis=0)`` without the masked copy.

    NumPy reduces a leading axis row by row in order (its pairwise summation is along
    the contiguous axis only), and adding a zeroed row is exact, so accumulating the
    open rows in order gives the same float32 sums (tested) in one pass.
    """
    rows = np.flatnonzero(open_rows)
    if rows.size == 0:
        return np.zeros(powers.shape[1:], dtype=powers.dtype)
    total = powers[rows[0]].copy()
    for row in rows[1:]:
        total += powers[row]
    return total


def _n_windows(window_bins: int, n_doppler: int) -> int:
    """Distinct Doppler windows tested: one when the window spans the whole axis."""
    return 1 if window_bins >= n_doppler - 1 else n_doppler


def _harmonic_number(n: int) -> float:
    """``sum_{i=1..n} 1/i``: the mean of the largest of ``n`` independent Exp(1)."""
    return float(sum(1.0 / i for i in range(1, n + 1)))


def _measure_integrated(
    doppler_row: np.ndarray,
    doppler_bin: int,
    range_bin: int,
    beam: int,
    window_sums: np.ndarray,
    per_range: np.ndarray,
    config: RadarConfig,
    array: AntennaArray,
    *,
    snr: float,
    resolve_ambiguity: bool,
) -> MovingDetection:
    """Range and azimuth of an integrated peak (parabolic in the integrated map)."""
    # beam of the FFT over positions spaced element_spacing_m (see _estimate_angles)
    azimuth_rad = _beam_azimuth_rad(window_sums[range_bin].astype(float), beam, config, array)
    n_loops = config.n_loops
    measured_velocity_mps = (doppler_bin - n_loops // 2) * config.velocity_resolution_mps
    alias = 0
    if resolve_ambiguity:
        alias = _resolve_alias(doppler_row[:, :, range_bin], measured_velocity_mps, config, array)
    velocity_mps = measured_velocity_mps + 2 * alias * config.max_velocity_mps
    range_m = _map_range_m(per_range, range_bin, velocity_mps, config)
    return MovingDetection(
        range_m=float(range_m),
        azimuth_rad=azimuth_rad,
        elevation_rad=0.0,
        velocity_mps=float(velocity_mps),
        snr_db=float(10.0 * np.log10(max(snr, 1e-3))),
        doppler_integrated=True,
    )


def _unexplained(
    integrated: list[MovingDetection],
    coherent: list[MovingDetection],
    config: RadarConfig,
    array: AntennaArray,
    n_range: int,
    *,
    reach_m: tuple[float, ...] = (0.0,),
) -> list[MovingDetection]:
    """Integrated detections that no coherent detection explains.

    One is explained when a coherent detection lies within 2 range bins and 2 beam
    widths, or when its energy is below what a coherent detection's range sidelobes
    can leave there: a point target's power summed over all Doppler bins is at most
    ``1 / 0.405`` times its peak cell (a rectangular window's half-bin scalloping), times
    the range sidelobe bound :func:`_sidelobe_envelope`. ``reach_m`` (the
    frame-integrating detector: per integrated frame, how far a mover may have gone
    since the first) widens both: in frame ``f`` the coherent detection may lie up to
    ``reach_m[f]`` nearer or farther (its velocity is aliased, so its path is not known),
    and the sidelobe bounds of the frames add up.
    """
    range_bin_m = float(range_bin_to_m(1.0, config, n_range) - range_bin_to_m(0.0, config, n_range))
    sin_tol = 2.0 * _beam_width_sin(config, array)
    kept = []
    for det in integrated:
        energy = 10.0 ** (det.snr_db / 10.0)
        explained = False
        for other in coherent:
            gap_m = abs(det.range_m - other.range_m)
            offsets = [max(gap_m - reach, 0.0) / range_bin_m for reach in reach_m]
            near = min(offsets) <= 2.0 and (
                abs(math.sin(det.azimuth_rad) - math.sin(other.azimuth_rad)) <= sin_tol
            )
            bound = 10.0 ** (other.snr_db / 10.0) / 0.405 * sum(
                _sidelobe_envelope(d) for d in offsets)
            if near or energy < bound:
                explained = True
                break
        if not explained:
            kept.append(det)
    return kept
