"""Is a P(d) peak the object's, or a return that spreads past the object's span?

An object's reflection arrives from inside its mask's azimuth span, so on the
range-azimuth heatmap its energy at its depth falls off outside the span as the
array's beam pattern does. A wall, a fence, a cart standing beside the object or the
residue of a cancelled reflector is as strong (or stronger) in the columns just past
the span as inside it. :func:`peak_concentration_db` measures that, and
:func:`without_spread_peaks` sets aside the P(d) peaks that are not concentrated in
the span (paper Sec. 5.2: the object's reflection is what lies inside its span; the
rest is clutter to be cancelled).

The least concentration the pipeline asks for is ``-one_bin_level_db(n)``, about
6.2 dB: what a point reflector at the very edge of the span keeps over the first flank
column, one Rayleigh bin away, with the heatmap's Hann weighting. It is derived from
the beam, not fitted. The pipeline measures it on the heatmap of the samples its
matched filter sees (after the clutter and in-span cancellations), where the walls and
poles outside the guard band are already removed and what remains beside the span is
what those steps could not take away.

References
----------
Paper Sec. 5.2 (clutter outside the object's angles) and Sec. 7.1 (occluders);
notes/fusion-accuracy.md, Session 10 (development and held-out measurements).
"""

from __future__ import annotations

import numpy as np

from .geometry import AngularSpan
from .heatmap import Heatmap, azimuth_window
from .occlusion import candidate_peaks, peak_lobe

__all__ = ["FLANK_RAD", "one_bin_level_db", "peak_concentration_db", "without_spread_peaks"]


FLANK_RAD = np.radians(4.0)
"""Width of the azimuth band either side of the span whose strength a peak is compared
with, radians. Chosen, not fitted: twice the 2 deg guard band that
:func:`metamoran.fusion.clutter.cancel_clutter` leaves around each span, so the band
holds what that guard protected and the residue just beyond it."""


def one_bin_level_db(n_elements: int) -> float:
    """Level of the heatmap's azimuth beam one Rayleigh bin off its peak, dB (< 0).

    The heatmap weights its ``n_elements`` ULA with
    :func:`metamoran.fusion.heatmap.azimuth_window`, the taper used here; one bin is
    ``lambda / (n d)`` in sin(azimuth), the first null of an unweighted array. -6.17 dB
    for the 86-element MMWCAS array.
    """
    weights = azimuth_window(n_elements)
    phase = np.exp(2j * np.pi * np.arange(n_elements) / n_elements)
    return float(20 * np.log10(abs(np.sum(weights * phase)) / np.sum(weights)))


def peak_concentration_db(
    heatmap: Heatmap,
    span: AngularSpan,
    depth_m: float,
    *,
    half_width_m: float,
    bin_sin: float,
    flank_rad: float = FLANK_RAD,
) -> float:
    """Strongest heatmap magnitude inside ``span`` over the strongest in its flanks, dB.

    Parameters
    ----------
    heatmap : Heatmap
        Range-azimuth magnitude, Hann-weighted in azimuth (:func:`range_azimuth_heatmap`).
    span : AngularSpan
        The object's azimuth span.
    depth_m : float
        The range at which to compare.
    half_width_m : float
        Range rows within this distance of ``depth_m`` are compared (one range
        resolution).
    bin_sin : float
        One azimuth bin in sin(azimuth), ``lambda / (n d)``: the flanks start one bin
        outside the span (inside it an object at the span's edge still has its main
        lobe) and end ``flank_rad`` farther.
    flank_rad : float
        Width of each flank, radians (:data:`FLANK_RAD`).

    Returns
    -------
    float
        ``+inf`` when no range row, span column or flank column exists.

    Notes
    -----
    A point reflector at the span's edge gives ``-one_bin_level_db`` (about 6 dB); any
    reflector confined to the span gives at least that, unless something else in the
    flanks is as strong at the same range.
    """
    rows = np.abs(heatmap.range_m - depth_m) <= half_width_m
    u = heatmap.sin_azimuth
    low, high = np.sin(span.azimuth_min_rad), np.sin(span.azimuth_max_rad)
    inside = (u >= low) & (u <= high)
    outer_low = np.sin(span.azimuth_min_rad - flank_rad) - bin_sin
    outer_high = np.sin(span.azimuth_max_rad + flank_rad) + bin_sin
    flank = ((u >= outer_low) & (u < low - bin_sin)) | ((u > high + bin_sin) & (u <= outer_high))
    if not (rows.any() and inside.any() and flank.any()):
        return np.inf
    magnitude = heatmap.magnitude[rows]
    return float(20 * np.log10(magnitude[:, inside].max() / magnitude[:, flank].max()))


def without_spread_peaks(
    depths_m: np.ndarray,
    power: np.ndarray,
    heatmap: Heatmap,
    span: AngularSpan,
    *,
    half_width_m: float,
    bin_sin: float,
    min_concentration_db: float,
    relative_level: float = 0.1,
) -> tuple[np.ndarray, list[tuple[float, float]]]:
    """P(d) with the peaks that spread past the span set to 0, and those peaks.

    The candidates are :func:`metamoran.fusion.occlusion.candidate_peaks` at
    ``relative_level`` (the peaks the foreground/background rule chooses among). A
    candidate whose :func:`peak_concentration_db` is below ``min_concentration_db`` has
    its lobe (down the monotone flanks of P(d) to the next valley on either side) set to
    0. Nothing changes when no candidate is concentrated (the object cannot then be
    told from its surroundings) or none spreads.

    Returns
    -------
    power : ndarray
    spread : list of (depth_m, concentration_db)
        The candidates set aside.

    Notes
    -----
    One pass: weaker peaks that become candidates once the spread ones are set aside
    are not tested in turn. Testing them until every candidate is concentrated was
    tried on the development seeds 41-42 and set more right depths aside (12 objects
    better, 6 worse, against 10 and 3 for one pass; notes/fusion-accuracy.md,
    Session 10).
    """
    if not np.any(power > 0):
        return power, []
    peaks = candidate_peaks(depths_m, power, relative_level=relative_level)
    tested = [(float(depth), peak_concentration_db(heatmap, span, float(depth),
                                                   half_width_m=half_width_m, bin_sin=bin_sin))
              for depth in peaks]
    spread = [(depth, level) for depth, level in tested if level < min_concentration_db]
    if not spread or len(spread) == len(tested):
        return power, []
    out = power.copy()
    for depth, _ in spread:
        index = int(np.argmin(np.abs(depths_m - depth)))
        low, high = peak_lobe(power, index, index)
        out[low : high + 1] = 0.0
    return out, spread
