"""The peaks a cycle picks: local maxima of the residual's heatmap inside the region and
over the threshold, strongest first and a minimum separation apart.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from ..heatmap import Heatmap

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
    (``test_select_peaks_in_region_equals_literal``). With per-row levels, rows whose
    level is +inf or NaN on every region column are left out as well: there the
    quotient is 0 or NaN (``inf / inf``), never above 1 (a known reflector's threshold
    is finite only on its few depth rows).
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
    rows = None
    if level.shape[0] != 1:  # per-row levels: rows at +inf (or NaN) hold no candidate
        live = np.isfinite(level).any(axis=1)
        if not live.all():
            rows = np.flatnonzero(live)
    if rows is None:
        candidate = magnitude[:, columns] / level > 1
        r_idx, column_idx = np.nonzero(candidate)
    else:
        candidate = magnitude[np.ix_(rows, columns)] / level[rows] > 1
        r_idx, column_idx = np.nonzero(candidate)
        r_idx = rows[r_idx]  # increasing: the same row-major order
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
