"""The CLEAN loop: :func:`cancel_clutter` (clutter outside the objects' spans, down to the
expected strength of an object's reflection) on :func:`cancel_peaks` (each cycle:
beamform the residual, pick, refine, fit and subtract the strongest peaks), Sec. 5.2.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from ...radar.config import RadarConfig
from ..geometry import AngularSpan
from ..heatmap import Heatmap, heatmap_beamformer
from ..template import ChannelSet, range_twiddles, round_trip_delays_s, unit_tones
from .components import (
    _HEATMAP_ANGLES,
    _SPECTRUM_PAD,
    CleanComponent,
    CleanResult,
    point_on_plane,
)
from .refine import _cycle_spectrum, _refine_peaks
from .selection import _select_peaks_in_region


def cancel_clutter(
    samples: np.ndarray,
    config: RadarConfig,
    channels: ChannelSet,
    *,
    element_spacing_m: float,
    protected_spans: Sequence[AngularSpan],
    guard_rad: float = np.radians(2.0),
    expected_magnitude: float | None = None,
    stop_margin_db: float = 6.0,
    min_snr_db: float = 12.0,
    loop_gain: float = 0.7,
    max_cycles: int = 60,
    max_components: int = 600,
) -> CleanResult:
    """Cancel strong reflectors outside the angles of interest.

    Parameters
    ----------
    samples : ndarray, shape (n_channels, n_samples)
        Loop-averaged IF samples.
    config : RadarConfig
    channels : ChannelSet
    element_spacing_m : float
        ULA pitch, for the heatmap.
    protected_spans : sequence of AngularSpan
        Spans of the objects of interest; peaks within them (plus ``guard_rad``) are
        never removed here.
    guard_rad : float, optional
        Margin around each span (the main lobe half-width of the windowed beam is
        about 2 degrees on the 86-element array).
    expected_magnitude : float, optional
        Expected heatmap peak of the object (e.g. from the weak-reflection bound).
        Default: the current strongest peak inside the spans, re-measured each cycle
        (it falls as the leakage into the spans is removed).
    stop_margin_db : float, optional
        Cancel while the strongest outside peak exceeds the expected magnitude minus
        this margin.
    min_snr_db : float, optional
        Never cancel peaks less than this above the heatmap's median (noise).
    loop_gain : float, optional
        Fraction of each fitted component subtracted per cycle (0 < gain <= 1).
    max_cycles, max_components : int, optional
        Work bounds.

    Returns
    -------
    CleanResult
    """

    def threshold(heatmap: Heatmap, outside: np.ndarray) -> np.ndarray:
        magnitude = heatmap.magnitude
        inside_max = float(magnitude[:, ~outside].max()) if np.any(~outside) else 0.0
        level = expected_magnitude if expected_magnitude is not None else inside_max
        # one level for every cell: a 0-d array broadcasts (no (R, U) copy per cycle)
        return np.asarray(_level_above_floor(heatmap, level * 10 ** (-stop_margin_db / 20),
                                             10 ** (min_snr_db / 20)))

    def region(heatmap: Heatmap) -> np.ndarray:
        azimuth = heatmap.azimuth_rad
        inside = np.zeros(azimuth.shape, bool)
        for span in protected_spans:
            inside |= span.widened(guard_rad).contains(azimuth)
        return ~inside

    return cancel_peaks(
        samples, config, channels, element_spacing_m=element_spacing_m,
        region=region, threshold=threshold, loop_gain=loop_gain,
        max_cycles=max_cycles, max_components=max_components,
    )


def _level_above_floor(heatmap: Heatmap, level: float, snr: float) -> float:
    """``max(level, heatmap.noise_floor() * snr)``, the median skipped when it cannot win.

    When more than half of the magnitudes are below ``t = level / snr (1 - 1e-9)``, the
    median's order statistics are both below ``t``, so ``median * snr <= level`` and the
    maximum is ``level`` itself: one comparison pass instead of a partition of the
    heatmap (most early CLEAN cycles, where a strong reflector sets the level). Otherwise
    the median is computed as before. The same value in every case (a NaN median
    loses to ``level`` in ``max`` either way; ``test_level_above_floor_equals_max``).
    """
    magnitude = heatmap.magnitude
    below = level / snr * (1.0 - 1e-9)
    if below > 0 and np.count_nonzero(magnitude < below) > magnitude.size // 2:
        return level
    return max(level, heatmap.noise_floor() * snr)


def cancel_peaks(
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
    """The CLEAN engine: cancel peaks of ``region`` above ``threshold``.

    Parameters
    ----------
    samples, config, channels, element_spacing_m
        As :func:`cancel_clutter`.
    region : callable
        ``region(heatmap) -> (U,) bool``: the azimuth cells where peaks may be removed.
    threshold : callable
        ``threshold(heatmap, region) -> (R, U)``: magnitudes above which a peak is removed
        (any array broadcastable to ``(R, U)``, e.g. ``(R, 1)`` or a scalar, is used
        as is: it divides the magnitudes by broadcasting).
    loop_gain : float, optional
    max_cycles, max_components : int, optional
    peaks_per_cycle : int, optional
        Peaks removed per beamforming cycle, taken only within
        ``cycle_dynamic_range_db`` of the cycle's strongest (the windowed beam's
        sidelobes are -31 dB, so these are real reflectors, not sidelobes) and mutually
        separated by several cells.
    cycle_dynamic_range_db : float, optional

    Returns
    -------
    CleanResult

    Notes
    -----
    The same algorithm, step for step, as :func:`cancel_peaks_literal` (the direct
    transcription: every cycle re-beamforms and re-FFTs the residual, every peak is
    refined and synthesised on its own); it gives the same components and residual to
    float tolerance (``test_fast_clean_equals_literal``). What differs is only how each
    step is computed:

    * the beamformer's steering matrix and windows are built once per call
      (:func:`metamoran.fusion.heatmap.heatmap_beamformer`), the heatmap's magnitude
      and median once per cycle;
    * the threshold quotient is formed on the region's columns only and local maxima
      are tested only at the cells above threshold in the region
      (:func:`_select_peaks_in_region`, equal to the full ``maximum_filter`` test);
    * the refinement of all of a cycle's peaks reads the same cycle-start spectrum in
      the literal loop, so it runs as one vectorised computation over the peaks
      (:func:`_refine_peaks`);
    * that spectrum is only read within a few bins of each peak's start
      (:func:`_refinement_reach_bins`): when those bands hold few distinct bins, only
      they are computed of each channel's 32x padded DFT
      (:func:`metamoran.fusion.template.range_spectrum_bands`, one small matrix
      product per peak instead of a 144 x 16384 FFT, its twiddle table computed once
      per call; any bin outside the bands is computed exactly on demand), otherwise
      cut out of the full FFT (no transposed copy), so that the look-ups stay in cache;
    * templates use :func:`metamoran.fusion.template.unit_tones` (2 sqrt(N)
      exponentials per channel instead of N, written C-contiguous so that
      ``np.vdot`` and the in-place scaling need no copy), the cycle's delays in one
      call;
    * in :func:`cancel_clutter` the heatmap's median is skipped when it cannot exceed
      the level (:func:`_level_above_floor`).

    Measured against the previous version of this function on the 20 CLEAN calls of
    12 seed-1 depth scenes: every component, stop reason and residual identical to
    the bit (notes/fusion.md, Session 4).
    """
    if not 0 < loop_gain <= 1:
        raise ValueError(f"loop_gain must be in (0, 1], got {loop_gain}")
    residual = np.array(samples, dtype=np.complex128, copy=True)
    result = CleanResult(residual)
    beamformer = heatmap_beamformer(config, channels, element_spacing_m=element_spacing_m,
                                    n_angles=_HEATMAP_ANGLES, n_samples=residual.shape[-1])
    twiddle = range_twiddles(_SPECTRUM_PAD * residual.shape[-1])  # every cycle's table
    for cycle in range(max_cycles):
        heatmap = beamformer(residual)
        cells = region(heatmap)
        peaks = _select_peaks_in_region(heatmap, np.maximum(threshold(heatmap, cells), 1e-30),
                                        cells, peaks_per_cycle, cycle_dynamic_range_db)
        if not peaks:
            result.stop_reason = "below threshold"
            result.n_cycles = cycle
            break
        r_idx, u_idx = np.array(peaks).T
        start_range_m, start_sin = heatmap.range_m[r_idx], heatmap.sin_azimuth[u_idx]
        range_step_m = heatmap.range_m[1] - heatmap.range_m[0]
        sin_step = heatmap.sin_azimuth[1] - heatmap.sin_azimuth[0]
        spectrum = _cycle_spectrum(residual, config, channels, start_range_m, start_sin,
                                   range_step_m, sin_step, twiddle=twiddle)
        ranges_m, sin_az = _refine_peaks(
            spectrum, config, channels, range_m=start_range_m, sin_azimuth=start_sin,
            range_step_m=range_step_m, sin_step=sin_step,
        )
        delays = round_trip_delays_s(point_on_plane(ranges_m, sin_az), channels)  # (P, C)
        for range_m, sin_u, delay_s in zip(ranges_m.tolist(), sin_az.tolist(), delays,
                                           strict=True):
            template = unit_tones(delay_s, config)  # (C, N), cache-sized
            amplitude = np.vdot(template, residual) / template.size
            template *= loop_gain * amplitude  # in place: the same products, no copy
            residual -= template
            result.components.append(CleanComponent(range_m, sin_u, loop_gain * amplitude))
        if len(result.components) >= max_components:
            result.stop_reason = "max components"
            result.n_cycles = cycle + 1
            break
    else:
        result.stop_reason = "max cycles"
        result.n_cycles = max_cycles
    result.residual = residual
    return result
