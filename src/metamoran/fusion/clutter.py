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

from ..radar.config import RadarConfig
from .geometry import AngularSpan
from .heatmap import Heatmap, range_azimuth_heatmap
from .template import (
    ChannelSet,
    carrier_phase_rad,
    range_spectrum,
    round_trip_delays_s,
    synthesize_template,
)

__all__ = ["CleanComponent", "CleanResult", "cancel_clutter", "cancel_peaks", "point_on_plane"]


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
    cos_az = np.sqrt(np.clip(1 - sin_azimuth**2, 0, None))
    return np.stack([range_m * sin_azimuth, range_m * cos_az, np.zeros_like(range_m)], -1)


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
        floor = heatmap.noise_floor() * 10 ** (min_snr_db / 20)
        return np.full(magnitude.shape, max(level * 10 ** (-stop_margin_db / 20), floor))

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
        ``threshold(heatmap, region) -> (R, U)``: magnitudes above which a peak is removed.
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
    """
    if not 0 < loop_gain <= 1:
        raise ValueError(f"loop_gain must be in (0, 1], got {loop_gain}")
    residual = np.array(samples, dtype=np.complex128, copy=True)
    result = CleanResult(residual)
    for cycle in range(max_cycles):
        heatmap = range_azimuth_heatmap(
            residual, config, channels, element_spacing_m=element_spacing_m, n_angles=256
        )
        cells = region(heatmap)
        excess = heatmap.magnitude / np.maximum(threshold(heatmap, cells), 1e-30)
        peaks = _select_peaks(heatmap, excess, cells, peaks_per_cycle, cycle_dynamic_range_db)
        if not peaks:
            result.stop_reason = "below threshold"
            result.n_cycles = cycle
            break
        spectrum = range_spectrum(residual, config, pad=32)
        for r_idx, u_idx in peaks:
            range_m, sin_az = _refine_peak(
                residual, spectrum, config, channels,
                range_m=heatmap.range_m[r_idx], sin_azimuth=heatmap.sin_azimuth[u_idx],
                range_step_m=heatmap.range_m[1] - heatmap.range_m[0],
                sin_step=heatmap.sin_azimuth[1] - heatmap.sin_azimuth[0],
            )
            template = synthesize_template(point_on_plane(range_m, sin_az)[None], config, channels)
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


def _select_peaks(
    heatmap: Heatmap, excess: np.ndarray, cells: np.ndarray, k: int, dynamic_range_db: float
) -> list[tuple[int, int]]:
    magnitude = heatmap.magnitude
    local_max = magnitude == ndimage.maximum_filter(magnitude, size=(5, 5), mode="nearest")
    eligible = local_max & (excess > 1) & cells[None, :]
    r_idx, u_idx = np.nonzero(eligible)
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
