""":func:`cancel_peaks_literal`, :func:`cancel_peaks` as first written (each cycle
beamforms the residual from scratch, takes the full padded range spectrum and refines
and synthesises every peak on its own): the reference its fast path must equal
(tests/test_fusion_clutter.py, benchmarks/bench_clutter.py).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from scipy import ndimage

from ...radar.config import RadarConfig
from ..heatmap import Heatmap, range_azimuth_heatmap
from ..template import (
    ChannelSet,
    carrier_phase_rad,
    range_spectrum,
    round_trip_delays_s,
    synthesize_template,
)
from .components import _HEATMAP_ANGLES, _SPECTRUM_PAD, CleanComponent, CleanResult, point_on_plane
from .selection import _LOCAL_MAX_SIZE


def cancel_peaks_literal(
    samples: np.ndarray,
    config: RadarConfig,
    channels: ChannelSet,
    *,
    element_spacing_m: float,
    region: Callable[[Heatmap], np.ndarray],
    threshold: Callable[[Heatmap, np.ndarray], np.ndarray],
    loop_gain: float = 0.7,
    max_cycles: int = 60,
    max_components: int = 600,
    peaks_per_cycle: int = 16,
    cycle_dynamic_range_db: float = 20.0,
) -> CleanResult:
    """:func:`cancel_peaks` as first written: the reference its fast path must equal.

    Each cycle beamforms the residual from scratch, computes the full 32x padded range
    spectrum of every channel (bin-major copy), finds local maxima with a 5 x 5
    ``maximum_filter`` over the whole heatmap, and refines and synthesises every peak on
    its own (:func:`_refine_peak`, a complex exponential per template sample). Kept for
    the equality test and the ``clutter_cancellation`` benchmark; parameters and
    returns as :func:`cancel_peaks`.
    """
    if not 0 < loop_gain <= 1:
        raise ValueError(f"loop_gain must be in (0, 1], got {loop_gain}")
    residual = np.array(samples, dtype=np.complex128, copy=True)
    result = CleanResult(residual)
    for cycle in range(max_cycles):
        heatmap = range_azimuth_heatmap(
            residual, config, channels, element_spacing_m=element_spacing_m,
            n_angles=_HEATMAP_ANGLES,
        )
        cells = region(heatmap)
        excess = heatmap.magnitude / np.maximum(threshold(heatmap, cells), 1e-30)
        peaks = _select_peaks_literal(heatmap, excess, cells, peaks_per_cycle,
                                      cycle_dynamic_range_db)
        if not peaks:
            result.stop_reason = "below threshold"
            result.n_cycles = cycle
            break
        spectrum = range_spectrum(residual, config, pad=_SPECTRUM_PAD)
        for r_idx, u_idx in peaks:
            range_m, sin_az = _refine_peak(
                residual, spectrum, config, channels,
                range_m=heatmap.range_m[r_idx], sin_azimuth=heatmap.sin_azimuth[u_idx],
                range_step_m=heatmap.range_m[1] - heatmap.range_m[0],
                sin_step=heatmap.sin_azimuth[1] - heatmap.sin_azimuth[0],
            )
            template = _literal_template(point_on_plane(range_m, sin_az), config, channels)
            amplitude = np.vdot(template, residual) / template.size
            residual -= loop_gain * amplitude * template
            result.components.append(CleanComponent(range_m, sin_az, loop_gain * amplitude))
        if len(result.components) >= max_components:
            result.stop_reason = "max components"
            result.n_cycles = cycle + 1
            break
    else:
        result.stop_reason = "max cycles"
        result.n_cycles = max_cycles
    result.residual = residual
    return result


def _literal_template(point_m: np.ndarray, config: RadarConfig,
                      channels: ChannelSet) -> np.ndarray:
    """Eq. 1 exact form of one point, one complex exponential per sample."""
    delays = round_trip_delays_s(point_m, channels)  # (C,)
    n = np.arange(config.n_samples)
    beat = config.slope_hz_per_s * delays / config.sample_rate_hz
    turns = (carrier_phase_rad(delays, config) / (2 * np.pi))[:, None] + beat[:, None] * n
    turns -= np.floor(turns)
    return np.exp(2j * np.pi * turns)


def _select_peaks_literal(
    heatmap: Heatmap, excess: np.ndarray, cells: np.ndarray, k: int, dynamic_range_db: float
) -> list[tuple[int, int]]:
    magnitude = heatmap.magnitude
    local_max = magnitude == ndimage.maximum_filter(
        magnitude, size=(_LOCAL_MAX_SIZE, _LOCAL_MAX_SIZE), mode="nearest")
    eligible = local_max & (excess > 1) & cells[None, :]
    r_idx, u_idx = np.nonzero(eligible)
    return _strongest_separated(magnitude, r_idx, u_idx, k, dynamic_range_db)


def _strongest_separated(
    magnitude: np.ndarray, r_idx: np.ndarray, u_idx: np.ndarray, k: int,
    dynamic_range_db: float,
) -> list[tuple[int, int]]:
    """Up to ``k`` of the given cells, strongest first, within the dynamic range of the
    strongest and mutually more than 4 range or 8 azimuth cells apart."""
    if r_idx.size == 0:
        return []
    order = np.argsort(magnitude[r_idx, u_idx])[::-1]
    strongest = magnitude[r_idx[order[0]], u_idx[order[0]]]
    chosen: list[tuple[int, int]] = []
    for i in order:
        if magnitude[r_idx[i], u_idx[i]] < strongest * 10 ** (-dynamic_range_db / 20):
            break
        if all(abs(r_idx[i] - r) > 4 or abs(u_idx[i] - u) > 8 for r, u in chosen):
            chosen.append((int(r_idx[i]), int(u_idx[i])))
        if len(chosen) >= k:
            break
    return chosen


def _refine_peak(
    samples: np.ndarray,
    spectrum,
    config: RadarConfig,
    channels: ChannelSet,
    *,
    range_m: float,
    sin_azimuth: float,
    range_step_m: float,
    sin_step: float,
    coarse_rounds: int = 6,
    exact_rounds: int = 0,
) -> tuple[float, float]:
    """Maximise |<m(r, u), h>| by successive 3 x 3 parabolic steps.

    The coarse rounds read the 32x padded range spectrum (cheap back-projection, see
    :mod:`metamoran.fusion.matched_filter`; linear interpolation at 1/32 bin errs by
    ~0.1 % in magnitude, symmetric about the peak); optional exact rounds synthesise
    the full templates (74k exponentials each, so off by default).
    """
    r, u = float(range_m), float(sin_azimuth)
    dr, du = float(range_step_m), float(sin_step)
    offsets = np.array([-1.0, 0.0, 1.0])
    for round_index in range(coarse_rounds + exact_rounds):
        rr, uu = np.meshgrid(r + offsets * dr, np.clip(u + offsets * du, -0.999, 0.999),
                             indexing="ij")
        points = point_on_plane(rr.ravel(), uu.ravel())
        if round_index < coarse_rounds:
            delays = round_trip_delays_s(points, channels)
            values = spectrum.at_delay(delays) * np.exp(-1j * carrier_phase_rad(delays, config))
            score = np.abs(values.sum(axis=-1)).reshape(3, 3)
        else:
            score = np.array(
                [abs(np.vdot(synthesize_template(p[None], config, channels), samples))
                 for p in points]
            ).reshape(3, 3)
        r += dr * _parabola_vertex(score[:, 1])
        u += du * _parabola_vertex(score[1, :])
        dr *= 0.4
        du *= 0.4
    return r, float(np.clip(u, -0.999, 0.999))


def _parabola_vertex(values: np.ndarray) -> float:
    """Offset in [-1, 1] of the vertex of the parabola through values at -1, 0, 1."""
    left, centre, right = values
    curvature = left - 2 * centre + right
    if curvature >= 0:  # not a maximum: step toward the larger side
        return float(np.sign(right - left))
    return float(np.clip(0.5 * (left - right) / curvature, -1.0, 1.0))
