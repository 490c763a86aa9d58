"""The frame-integrating detector: weak movers summed non-coherently over frames.

A mover too weak for one frame can still be found in several: per frame, per range bin
and azimuth beam, the largest normalised beam power over every open Doppler row and
aliasing integer is kept, and those maxima are summed over consecutive frames
(Richards, *Fundamentals of Radar Signal Processing*, Sec. 6.3, non-coherent
integration). Taking the maximum over Doppler *before* the sum makes the statistic
indifferent to a mover's Doppler changing between frames: a walker's torso speed swings
by about +-0.2 m/s at ~1.8 Hz (van Dorp and Groen, IEE Proc. Radar Sonar Navig. 150(5),
2003), several 0.04 m/s Doppler bins in one 0.1 s frame period, so a per-cell sum over
frames would assume a steadiness real walkers do not have. Range is not compensated:
the statistic is for slow movers (a 1.4 m/s walker moves 0.14 m per 0.1 s frame, a
fifth of a 70 cm range bin); fast movers are strong enough for one frame, and a
frame-integrated detection where they can have gone by a later frame is set aside as
theirs (:data:`MAX_MOVER_SPEED_MPS`, :func:`metamoran.fusion.moving.integrated._unexplained`).

References
----------
Paper Sec. 10.2 (moving objects to 305 m; "given enough signal integration" the long-range
errors should fall); Richards, *Fundamentals of Radar Signal Processing*, Sec. 6.3.
"""

from __future__ import annotations

import numpy as np

from ...radar.array import AntennaArray
from ...radar.cfar import max_exponential_sum_threshold
from ...radar.config import RadarConfig
from .angles import _resolve_alias_and_azimuth
from .integrated import _harmonic_number, _map_range_m, _range_peaks
from .record import MovingDetection
from .spectrum import _doppler_row

MAX_MOVER_SPEED_MPS = 50.0
"""Fastest radial speed a mover is taken to have, m/s (180 km/h, above the 130-140 km/h
of the fastest posted road speed limits: a chosen bound, not a measurement). A
single-frame detection's velocity is aliased (unambiguous to about +-15 m/s with 12 TDM
slots, ``PRESETS["range-320m"]``), so where it went between frames is known only to
within this speed: 5 m in one 0.1 s frame period."""


def _frame_maxima(powers: np.ndarray, open_rows: np.ndarray) -> np.ndarray:
    """(range, beam) largest of ``powers`` (doppler, range, beam) over the open rows.

    Equal to ``powers[open_rows].max(axis=0)`` without the copy of the open rows.
    """
    rows = np.flatnonzero(open_rows)
    if rows.size == 0:
        return np.zeros(powers.shape[1:], dtype=powers.dtype)
    best = powers[rows[0]].copy()
    for row in rows[1:]:
        np.maximum(best, powers[row], out=best)
    return best


def _frame_noise_mean(n_frames: int, n_hypotheses: int) -> float:
    """Mean of the statistic under noise: ``n_frames`` maxima of ``n_hypotheses`` Exp(1)."""
    return n_frames * _harmonic_number(n_hypotheses)


def _frame_integrated_threshold(pfa: float, *, n_frames: int, n_hypotheses: int) -> float:
    """Threshold of the statistic, in units of one beam's noise power: the sum over
    ``n_frames`` frames of each frame's largest of ``n_hypotheses`` independent Exp(1)
    (open Doppler rows times aliasing integers) exceeds it with probability ``pfa``
    (:func:`metamoran.radar.cfar.max_exponential_sum_threshold`)."""
    return max_exponential_sum_threshold(pfa, n_integrated=n_frames, n_max=n_hypotheses)


def _detect_frame_integrated(
    frame_powers: list[np.ndarray],
    spectra: list[np.ndarray],
    allowed: np.ndarray,
    config: RadarConfig,
    array: AntennaArray,
    *,
    tau: float,
    n_alias: int,
    resolve_ambiguity: bool,
) -> list[MovingDetection]:
    """Frame-integrated detections: per range bin the best beam of the summed maxima.

    ``frame_powers`` are each frame's normalised (doppler, range, beam) maxima over the
    aliasing integers (fftshifted along Doppler) and ``spectra`` the frames'
    range-Doppler spectra (FFT order), the processed frame first. A range bin is
    detected when its best beam's sum exceeds ``tau`` and is a local maximum along
    range. Its range comes from the summed map (parabolic), moved back from the frames'
    mean time to the first frame's (``velocity * (F - 1) / 2 * frame_period``). The
    summed map's beams are maxima over the aliasing integers, whose wrong ones put a
    target's power at other azimuths, so the aliasing integer and the azimuth are
    chosen together over the frames
    (:func:`metamoran.fusion.moving.angles._resolve_alias_and_azimuth`), each frame at
    its strongest Doppler bin; the velocity is that of the frame contributing most.
    Elevation is not estimated (0: one frame's weak cell does not fix it). The SNR is
    the summed maxima less their noise mean.
    """
    open_rows = allowed.any(axis=1)
    maxima = [_frame_maxima(powers, open_rows) for powers in frame_powers]
    total = np.sum(maxima, axis=0, dtype=np.float64)
    per_range = total.max(axis=1)
    noise_mean = _frame_noise_mean(len(maxima), n_alias * int(open_rows.sum()))
    rows = np.flatnonzero(open_rows)
    found = []
    for range_bin in _range_peaks(per_range, allowed.any(axis=0), tau):
        beam = int(np.argmax(total[range_bin]))
        doppler_bins = [int(rows[np.argmax(p[rows, range_bin, beam])]) for p in frame_powers]
        measured_mps = [(d - config.n_loops // 2) * config.velocity_resolution_mps
                        for d in doppler_bins]
        alias, azimuth_rad = _resolve_alias_and_azimuth(
            [_doppler_row(spectrum, d)[:, :, range_bin]
             for spectrum, d in zip(spectra, doppler_bins, strict=True)],
            measured_mps, config, array, resolve_ambiguity=resolve_ambiguity)
        strongest = int(np.argmax([m[range_bin, beam] for m in maxima]))
        velocity_mps = measured_mps[strongest] + 2 * alias * config.max_velocity_mps
        range_m = (_map_range_m(per_range, int(range_bin), velocity_mps, config)
                   - velocity_mps * (len(maxima) - 1) / 2 * config.frame_period_s)
        snr = float(per_range[range_bin]) - noise_mean
        found.append(MovingDetection(
            range_m=float(range_m), azimuth_rad=azimuth_rad, elevation_rad=0.0,
            velocity_mps=float(velocity_mps), snr_db=float(10.0 * np.log10(max(snr, 1e-3))),
            frames_integrated=len(maxima),
        ))
    return found
