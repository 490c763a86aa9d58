"""Class consistency of P(d) peaks: keep the depths whose received strength fits the class.

A peak of P(d) inside an object's span is a candidate for d*. Its received strength
(the windowed heatmap inside the span at that range, after clutter cancellation) is
compared with the object class's weak-reflection bound at that depth
(:mod:`metamoran.fusion.weak`, ``intercept - 40 dB/decade log10(d)``, i.e. 1/R^2
amplitude): a candidate above the bound is not the object (Sec. 5.3), and a candidate
far below it is too weak to be a whole object of that class at that depth (a person at
17 m returns ~19 dB more than a person at 51 m; a 17 m return 27 dB below the person
bound is clutter, not a person). The surviving candidates gate P(d) before the
foreground / background rule of :func:`metamoran.fusion.occlusion.choose_peak`.

References
----------
Paper Sec. 5.3 ("from historic data, we can determine a received-signal-strength upper
bound based on the object type and each distance") and Sec. 9.1 (peak value vs distance).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .geometry import AngularSpan
from .heatmap import Heatmap
from .occlusion import candidate_peaks
from .weak import ClassBound

__all__ = ["ClassConsistency", "class_consistent_power"]

BAND_BELOW_BOUND_DB = 20.0
"""Weakest strength, below the class bound, still credited to a fully visible object.

The bound is the 0.99 quantile of the class's LOS peak strengths plus a 6 dB margin
(shipped table, ``weak_reflection_bounds.json``), so LOS objects lie a few dB to ~15 dB
under it (RCS spread with aspect: ~10 dB for a car or a person). Measured on the
simulated development captures (seeds 1 and 11, notes/fusion-accuracy.md): the true
peaks of the 10 objects whose masks were not cut lay 4.7-17.1 dB under the bound; the
clutter peaks that won before lay 22-28 dB under it. Objects whose mask is cut by an
occluder get no lower limit (part of them is hidden from the radar too)."""


@dataclass(frozen=True)
class ClassConsistency:
    """Candidates of P(d) and their strength relative to the class bound.

    ``depths_m`` (K,) candidate depths, ``power`` (K,) P(d) there, ``relative_db`` (K,)
    heatmap strength minus the bound at that depth, ``consistent`` (K,) within
    ``[-band_db, 0]``.
    """

    depths_m: np.ndarray
    power: np.ndarray
    relative_db: np.ndarray
    consistent: np.ndarray


def class_consistent_power(
    depths_m: np.ndarray,
    power: np.ndarray,
    heatmap: Heatmap,
    span: AngularSpan,
    bound: ClassBound,
    *,
    band_db: float = BAND_BELOW_BOUND_DB,
    relative_level: float = 0.1,
    half_width_m: float | None = None,
) -> tuple[np.ndarray, ClassConsistency]:
    """P(d) with the class-inconsistent candidate peaks removed.

    Parameters
    ----------
    depths_m, power : ndarray, shape (D,)
        P(d) of :func:`metamoran.fusion.matched_filter.matched_filter`.
    heatmap : Heatmap
        Windowed range-azimuth heatmap of the same (clutter-cancelled) samples, in the
        bound's units (:func:`metamoran.fusion.heatmap.range_azimuth_heatmap`).
    span : AngularSpan
        The object's azimuth span.
    bound : ClassBound
        The object class's upper bound.
    band_db : float, optional
        Candidates more than this far below the bound are inconsistent; ``np.inf``:
        only the upper bound applies (an object partly hidden by an occluder).
    relative_level : float, optional
        Candidates are the local maxima of P(d) within this fraction of its maximum
        (:func:`metamoran.fusion.occlusion.candidate_peaks`).
    half_width_m : float, optional
        The heatmap strength of a candidate is the span's maximum within this distance
        of it (default: one heatmap range bin); a consistent candidate keeps P(d)
        within this distance. The pipeline passes the radar's range resolution.

    Returns
    -------
    gated_power : ndarray, shape (D,)
        ``power`` where it is within ``half_width_m`` of a consistent candidate, 0
        elsewhere; ``power`` itself when no candidate is consistent (nothing is known
        to be better, so the gate does not decide).
    consistency : ClassConsistency

    Notes
    -----
    Equivalent to scoring every candidate by the likelihood of its received strength
    under the class's strength model at its depth, with a flat likelihood between
    ``bound - band_db`` and the bound and zero outside, then taking the strongest P(d)
    peak among the non-zero ones.
    """
    candidates = candidate_peaks(depths_m, power, relative_level=relative_level)
    columns = span.contains(heatmap.azimuth_rad)
    if half_width_m is None:
        half_width_m = float(heatmap.range_m[1] - heatmap.range_m[0])
    if candidates.size == 0 or not np.any(columns):
        empty = np.zeros(0)
        return power, ClassConsistency(empty, empty, empty, np.zeros(0, bool))
    in_span = heatmap.magnitude[:, columns]
    strength = np.array([_strength(in_span, heatmap.range_m, d, half_width_m)
                         for d in candidates])
    relative_db = 20 * np.log10(np.maximum(strength, 1e-30) / bound.magnitude(candidates))
    consistent = (relative_db <= 0.0) & (relative_db >= -band_db)
    at = power[np.searchsorted(depths_m, candidates).clip(0, depths_m.size - 1)]
    result = ClassConsistency(candidates, at, relative_db, consistent)
    if not np.any(consistent):
        return power, result
    near = np.zeros(depths_m.shape, bool)
    for depth in candidates[consistent]:
        near |= np.abs(depths_m - depth) <= half_width_m
    return np.where(near, power, 0.0), result


def _strength(in_span: np.ndarray, range_m: np.ndarray, depth_m: float, half_m: float) -> float:
    """Largest in-span magnitude within ``half_m`` of ``depth_m`` (the nearest row if none)."""
    distance = np.abs(range_m - depth_m)
    rows = distance <= half_m
    if not np.any(rows):
        rows = distance == distance.min()
    return float(in_span[rows].max())
