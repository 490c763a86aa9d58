"""Clutter suppression by successive cancellation on the raw I/Q (CLEAN), Sec. 4.2.

Each cycle beamforms the residual, picks the strongest eligible peaks, refines each
below a range bin and a tenth of a degree on the raw samples with the exact
per-channel point model (Eq. 1), fits its complex amplitude by least squares and
subtracts ``loop_gain`` times the fitted template. Extended clutter (a facade is many
scatterers) is removed over many cycles; a loop gain below 1 keeps a slightly wrong
component from digging a hole.

The same engine removes reflectors *inside* an object's span that exceed the class's
received-strength bound (Sec. 4.3, :mod:`metamoran.fusion.weak`).

References
----------
Paper Sec. 4.2 ("alpha of the template is chosen to be equal to the peak value ...
subtracted from the received raw I/Q ... iterate ... until the magnitude of the peaks in
the angles-of-interest are comparable to the expected magnitude of an object
reflection"); Hogbom, "Aperture synthesis with a non-regular distribution of
interferometer baselines", A&A Suppl. 15 (1974) (CLEAN).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage

from ..constants import SPEED_OF_LIGHT_M_PER_S
from ..radar.config import RadarConfig
from .geometry import AngularSpan
from .heatmap import Heatmap, heatmap_beamformer, range_azimuth_heatmap
from .template import (
    BandedRangeSpectrum,
    ChannelSet,
    RangeSpectrum,
    bands_of_spectrum,
    carrier_phase_rad,
    range_spectrum,
    range_spectrum_band_bins,
    range_spectrum_bands,
    round_trip_delays_s,
    synthesize_template,
    unit_tones,
)

__all__ = [
    "CleanComponent",
    "CleanResult",
    "cancel_clutter",
    "cancel_peaks",
    "cancel_peaks_literal",
    "point_on_plane",
]

_HEATMAP_ANGLES = 256
"""sin(azimuth) cells of the heatmap each CLEAN cycle picks its peaks from."""

_SPECTRUM_PAD = 32
"""Zero-padding of the range spectrum the peak refinement reads (1/32 bin)."""


@dataclass(frozen=True)
class CleanComponent:
    """One cancelled point: range, sin(azimuth) (x / range), complex amplitude removed."""

    range_m: float
    sin_azimuth: float
    amplitude: complex


@dataclass
class CleanResult:
    """Residual samples after cancellation and what was removed."""

    residual: np.ndarray
    components: list[CleanComponent] = field(default_factory=list)
    n_cycles: int = 0
    stop_reason: str = ""


def point_on_plane(range_m: np.ndarray, sin_azimuth: np.ndarray) -> np.ndarray:
    """Radar-frame point at ``range_m`` with ``x = range * sin_azimuth``, z = 0.

    On the elevation-0 channels (all antennas at z = 0) a reflector's path lengths
    depend only on its range and x, so this point reproduces any elevation exactly.
    """
    range_m, sin_azimuth = np.broadcast_arrays(np.asarray(range_m, float), sin_azimuth)
    # the two products written straight into the (..., 3) result (no stacked copies);
    # the CLEAN refinement calls this on every round
    points = np.zeros(range_m.shape + (3,), np.result_type(range_m, sin_azimuth))
    np.multiply(range_m, sin_azimuth, out=points[..., 0])
    cos_az = np.sqrt(np.clip(1 - sin_azimuth**2, 0, None))
    np.multiply(range_m, cos_az, out=points[..., 1])
    return points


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
      product per peak instead of a 144 x 16384 FFT; any bin outside the bands is
      computed exactly on demand), otherwise cut out of the full FFT (no transposed
      copy), so that the look-ups stay in cache;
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
                                   range_step_m, sin_step)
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


_LOCAL_MAX_SIZE = 5
"""Side of the square neighbourhood (cells) a peak must be the maximum of."""

_DENSE_CANDIDATE_FRACTION = 1 / 16
"""Above this fraction of candidate cells the full maximum filter is cheaper."""


def _select_peaks_in_region(
    heatmap: Heatmap, level: np.ndarray, cells: np.ndarray, k: int, dynamic_range_db: float
) -> list[tuple[int, int]]:
    """Strongest separated local maxima above threshold in the region:
    :func:`_select_peaks_literal` with ``excess = magnitude / level`` formed only there.

    ``level`` is the (clipped) threshold, any array broadcastable to the heatmap. Cells
    outside the region are never candidates, so the quotient (elementwise, the same
    values) is computed on the region's columns only and the candidates mapped back to
    their columns, in the same row-major order, for :func:`_local_maxima_chosen`
    (``test_select_peaks_in_region_equals_literal``).
    """
    magnitude = heatmap.magnitude
    columns = np.flatnonzero(cells)
    if columns.size == 0:
        return []
    level = np.asarray(level)
    if level.ndim < 2:  # a scalar or one level per column
        level = level.reshape((1,) * (2 - level.ndim) + level.shape)
    if level.shape[1] != 1:  # per-column levels: the region's columns
        level = level[:, columns]
    candidate = magnitude[:, columns] / level > 1
    r_idx, column_idx = np.nonzero(candidate)
    if r_idx.size == 0:
        return []
    return _local_maxima_chosen(magnitude, r_idx, columns[column_idx], k, dynamic_range_db)


def _local_maxima_chosen(
    magnitude: np.ndarray, r_idx: np.ndarray, u_idx: np.ndarray, k: int,
    dynamic_range_db: float,
) -> list[tuple[int, int]]:
    """The candidates (row-major) that are 5 x 5 local maxima, then the strongest
    separated of them (:func:`_strongest_separated_fast`).

    Equal to the second half of :func:`_select_peaks_literal`: the local-maximum test
    (edges replicated, as ``maximum_filter(mode="nearest")``) is evaluated only at the
    candidates, which is all the literal version keeps of it (the full filter when the
    candidates are dense); the candidates keep their row-major order.
    """
    if r_idx.size > _DENSE_CANDIDATE_FRACTION * magnitude.size:
        local_max = magnitude == ndimage.maximum_filter(
            magnitude, size=(_LOCAL_MAX_SIZE, _LOCAL_MAX_SIZE), mode="nearest")
        keep = local_max[r_idx, u_idx]
    else:
        half = _LOCAL_MAX_SIZE // 2
        offsets = np.arange(-half, half + 1)
        rows = np.clip(r_idx[:, None] + offsets, 0, magnitude.shape[0] - 1)
        cols = np.clip(u_idx[:, None] + offsets, 0, magnitude.shape[1] - 1)
        neighbourhood = magnitude[rows[:, :, None], cols[:, None, :]]
        keep = magnitude[r_idx, u_idx] == neighbourhood.max(axis=(1, 2))
    return _strongest_separated_fast(magnitude, r_idx[keep], u_idx[keep], k,
                                     dynamic_range_db)


def _strongest_separated_fast(
    magnitude: np.ndarray, r_idx: np.ndarray, u_idx: np.ndarray, k: int,
    dynamic_range_db: float,
) -> list[tuple[int, int]]:
    """:func:`_strongest_separated` with the candidates cut at the dynamic range first
    and the separation test on Python ints.

    The literal loop walks the cells strongest first and stops at the first one below
    ``strongest * 10^(-dB/20)``; that prefix of the order is found in one comparison,
    then the same greedy separation test runs on plain integers (the same
    differences as on NumPy's int64 scalars, without their per-operation cost; the
    loop visits thousands of candidates in dense cycles). Same cells in the same
    order (``test_strongest_separated_fast_equals_literal``).
    """
    if r_idx.size == 0:
        return []
    values = magnitude[r_idx, u_idx]
    order = np.argsort(values)[::-1]
    below = values[order] < values[order[0]] * 10 ** (-dynamic_range_db / 20)
    if below.any():
        order = order[: int(np.argmax(below))]
    chosen: list[tuple[int, int]] = []
    for r_new, u_new in zip(r_idx[order].tolist(), u_idx[order].tolist(), strict=True):
        if all(abs(r_new - r) > 4 or abs(u_new - u) > 8 for r, u in chosen):
            chosen.append((r_new, u_new))
            if len(chosen) >= k:
                break
    return chosen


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


_BANDED_MAX_BINS_PER_SAMPLE = 1.0
"""Up to this many distinct band bins per sample (512 bins of the 16384 on the range-60m
configuration), computing the refinement's bands costs less than the full FFT
(measured, CPU time on the shared machine, 144 channels: one 70-bin band 4.9 ms, 16
bands of 1120 distinct bins 55 ms, the 144 x 16384 FFT 31 ms)."""


def _cycle_spectrum(
    residual: np.ndarray, config: RadarConfig, channels: ChannelSet,
    start_range_m: np.ndarray, start_sin: np.ndarray, range_step_m: float, sin_step: float,
) -> RangeSpectrum | BandedRangeSpectrum:
    """The bins of the 32x padded range spectrum the cycle's refinements can reach, one
    band per peak: computed directly when they are few distinct bins, else cut out of
    the full FFT (channel-major, no transposed copy; the look-ups then stay within a
    few kB). Both read the same DFT values as the full spectrum."""
    centre_delay_s = round_trip_delays_s(point_on_plane(start_range_m, start_sin), channels)
    half_width_bins = _refinement_reach_bins(config, channels, range_step_m, sin_step)
    n_samples = residual.shape[-1]
    _, bins = range_spectrum_band_bins(centre_delay_s, config, n_samples=n_samples,
                                       half_width_bins=half_width_bins, pad=_SPECTRUM_PAD)
    if np.unique(bins).size > _BANDED_MAX_BINS_PER_SAMPLE * n_samples:
        full = range_spectrum(residual, config, pad=_SPECTRUM_PAD, bin_major=False)
        return bands_of_spectrum(full, residual, centre_delay_s=centre_delay_s,
                                 half_width_bins=half_width_bins)
    return range_spectrum_bands(residual, config, pad=_SPECTRUM_PAD,
                                centre_delay_s=centre_delay_s,
                                half_width_bins=half_width_bins)


_REFINE_STEP_SHRINK = 0.4
"""Factor by which the 3 x 3 step of the peak refinement shrinks each round."""


def _refinement_reach_bins(
    config: RadarConfig, channels: ChannelSet, range_step_m: float, sin_step: float,
    *, max_sin_azimuth: float = 0.97, pad: int = _SPECTRUM_PAD,
) -> int:
    """Padded range bins a refinement can read either side of its start, per channel.

    The refinement's points stay within ``step / (1 - 0.4)`` of the start in range and
    in sin(azimuth) (geometric steps, vertex clipped to one step). A point at range r,
    azimuth u has bistatic path ``|p - tx| + |p - rx|``: it moves by at most 2 per metre
    of range and by at most ``(|tx| + |rx|) / sqrt(1 - u^2)`` per unit of u (the point
    moves ``r / sqrt(1 - u^2)`` along its arc, seen from antennas ``|a|`` off the
    origin). Delays beyond the band are still exact (computed directly), only slower.
    """
    reach = 1.0 / (1.0 - _REFINE_STEP_SHRINK)
    antenna_m = (np.linalg.norm(channels.tx_positions_m, axis=1).max()
                 + np.linalg.norm(channels.rx_positions_m, axis=1).max())
    path_m = (2.0 * abs(range_step_m) * reach
              + antenna_m * abs(sin_step) * reach / np.sqrt(1.0 - max_sin_azimuth**2))
    bins_per_s = abs(config.slope_hz_per_s) / config.sample_rate_hz * pad * config.n_samples
    return int(np.ceil(path_m / SPEED_OF_LIGHT_M_PER_S * bins_per_s)) + 2


def _refine_peaks(
    spectrum: RangeSpectrum | BandedRangeSpectrum,
    config: RadarConfig,
    channels: ChannelSet,
    *,
    range_m: np.ndarray,
    sin_azimuth: np.ndarray,
    range_step_m: float,
    sin_step: float,
    coarse_rounds: int = 6,
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`_refine_peak` (coarse rounds) of many peaks at once.

    Every peak takes the same successive parabolic steps on the same spectrum as in
    :func:`_refine_peak`, with the same arithmetic per peak; only the loop over peaks
    is vectorised (one delay computation and one spectrum look-up per round for all).
    ``spectrum`` is the full :class:`RangeSpectrum` or, read identically, a
    :class:`BandedRangeSpectrum` with one band per peak (group ``p`` for peak ``p``).

    Returns
    -------
    range_m, sin_azimuth : ndarray, shape (P,)

    Notes
    -----
    The grid points are built by one :func:`point_on_plane` call on the (P, 3, 3) grids
    (no flattening and reshaping) and the range and azimuth parabolas of all peaks go
    through one :func:`_parabola_vertices` call (elementwise, so the same values):
    per-call overhead only, the arithmetic of every point is unchanged (the same
    components to the bit on 12 seed-1 depth scenes).
    """
    r = np.array(range_m, dtype=np.float64)
    u = np.array(sin_azimuth, dtype=np.float64)
    dr, du = float(range_step_m), float(sin_step)
    offsets = np.array([-1.0, 0.0, 1.0])
    n_peaks = r.size
    for _ in range(coarse_rounds):
        rr = np.broadcast_to((r[:, None] + offsets * dr)[:, :, None], (n_peaks, 3, 3))
        uu = np.broadcast_to(np.clip(u[:, None] + offsets * du, -0.999, 0.999)[:, None, :],
                             (n_peaks, 3, 3))
        delays = round_trip_delays_s(point_on_plane(rr, uu), channels).reshape(
            n_peaks, 9, -1)  # (P, 9, C)
        values = spectrum.at_delay(delays) * np.exp(-1j * carrier_phase_rad(delays, config))
        score = np.abs(values.sum(axis=-1)).reshape(n_peaks, 3, 3)
        # both parabolas of every peak in one call: range rows, then azimuth rows
        vertex = _parabola_vertices(np.concatenate([score[:, :, 1], score[:, 1, :]]))
        r += dr * vertex[:n_peaks]
        u += du * vertex[n_peaks:]
        dr *= _REFINE_STEP_SHRINK
        du *= _REFINE_STEP_SHRINK
    return r, np.clip(u, -0.999, 0.999)


def _parabola_vertices(values: np.ndarray) -> np.ndarray:
    """:func:`_parabola_vertex` of each row of ``values`` (P, 3)."""
    left, centre, right = values.T
    curvature = left - 2 * centre + right
    with np.errstate(divide="ignore", invalid="ignore"):
        vertex = np.clip(0.5 * (left - right) / curvature, -1.0, 1.0)
    return np.where(curvature >= 0, np.sign(right - left), vertex)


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
