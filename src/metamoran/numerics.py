"""Exact, faster replacements for NumPy reductions on the pipeline's hot paths.

``np.median`` partitions its input at three indices (the two middle order statistics and
the last element, for its NaN check). For an even length ``n`` one partition at
``n/2 - 1`` and the minimum of the upper part give both middle order statistics, and a
NaN anywhere still reaches the result through that minimum, so :func:`row_medians` and
:func:`median` return exactly ``np.median``'s values (tested bit for bit, ties and NaN
included) in about a seventh of the time on the heatmap and detection-map sizes.
"""

from __future__ import annotations

import numpy as np


def row_medians(samples: np.ndarray, *, overwrite: bool = False) -> np.ndarray:
    """``np.median(samples, axis=1)`` of a 2-D array, bit for bit.

    Parameters
    ----------
    samples : ndarray, shape (rows, n)
        Real values.
    overwrite : bool
        Partition ``samples`` in place (its order is destroyed) instead of a copy.

    Returns
    -------
    ndarray, shape (rows,)
        In ``samples``' precision, as ``np.median`` returns it.

    Notes
    -----
    For even ``n`` the median is the mean of the order statistics ``n/2 - 1`` and
    ``n/2``; ``partition(n/2 - 1)`` places the first and leaves the second as the
    minimum of the upper part, and the mean is taken in the input's precision, as NumPy
    does. Odd ``n`` (one order statistic, where a NaN would not reach the result through
    the partition) is left to ``np.median``.
    """
    samples = np.asarray(samples)
    if samples.ndim != 2:
        raise ValueError(f"samples must be 2-D (rows, n), got shape {samples.shape}")
    n = samples.shape[1]
    if n % 2 or n < 2:
        return np.median(samples, axis=1, overwrite_input=overwrite)
    work = samples if overwrite else samples.copy()
    half = n // 2
    work.partition(half - 1, axis=1)
    lower = work[:, half - 1]
    upper = work[:, half:].min(axis=1)
    return (lower + upper) / work.dtype.type(2)


def median(values: np.ndarray) -> float:
    """``float(np.median(values))`` over all elements, bit for bit (see :func:`row_medians`).

    Notes
    -----
    The elements are read in their memory order (``ravel(order="K")``: a transposed
    heatmap is not copied into C order first); the order statistics, hence the
    median, do not depend on that order. Large even-sized inputs take
    :func:`_median_by_band`, the same two order statistics selected from a narrow band
    of values around a sampled estimate instead of partitioning every element; a zero
    median (where the sign of a zero could depend on the order) and every case the band
    does not settle are computed as before (C order, :func:`row_medians`).
    """
    values = np.asarray(values)
    if values.size == 0:
        raise ValueError("median of an empty array")
    flat = values.ravel(order="K")
    if flat.size >= _BAND_MIN_SIZE and flat.size % 2 == 0 and flat.dtype.kind == "f":
        found = _median_by_band(flat)
        if found is not None and found != 0:
            return float(found)
    return float(row_medians(values.reshape(1, -1))[0])


_BAND_MIN_SIZE = 1 << 16
"""Smallest input :func:`median` selects from a band (below it one partition is cheap)."""

_BAND_SAMPLES = 2048
"""About this many evenly strided elements estimate where the median lies. The stride
is odd, so that on a (1024, U) heatmap read in memory order the sample does not keep
returning to the same few range bins (a stride of 128 sampled 8 of the 1024 ranges and
missed the middle on 7 % of the CLEAN heatmaps; an odd one visits every range bin)."""

_BAND_HALF_WIDTH = 128
"""Sample ranks either side of the sample's middle that bound the band (~12.5 % of the
elements): 5.7 standard deviations of the middle's rank for a random sample
(sqrt(2048) / 2 = 22.6), so a miss (then :func:`median` partitions every element) is
rare; the sample of a heatmap is strided, not random, hence the wide margin."""


def _median_by_band(flat: np.ndarray):
    """The median of the 1-D even-sized real ``flat`` from a band of its values, or None.

    The band ``[lo, hi]`` is cut at sample ranks ``middle -+ _BAND_HALF_WIDTH`` of a
    strided sample. With ``below`` elements ``< lo``, the order statistics ``n/2 - 1``
    and ``n/2`` of ``flat`` are those ``n/2 - 1 - below`` and one more of the band's
    elements whenever both fall inside it; they are selected there exactly as
    :func:`row_medians` selects them (one partition, then the minimum of the upper
    part) and averaged in the input's precision. None when they do not both fall in the
    band, or when some elements compare neither below, inside nor above (NaN: the median
    is then NaN, left to the full computation).
    """
    n = flat.size
    half = n // 2
    step = max(1, n // _BAND_SAMPLES) | 1  # odd: not in step with a power-of-two axis
    sample = np.sort(flat[::step])
    middle = sample.size // 2
    lo = sample[max(middle - _BAND_HALF_WIDTH, 0)]
    hi = sample[min(middle + _BAND_HALF_WIDTH, sample.size - 1)]
    if not lo <= hi:  # NaN among the bounds
        return None
    below = int(np.count_nonzero(flat < lo))
    above = int(np.count_nonzero(flat > hi))
    if below > half - 1 or above > half - 1:
        return None
    inside = (flat >= lo) & (flat <= hi)
    band = flat[inside]
    if below + band.size + above != n:  # NaN elements
        return None
    k = half - 1 - below
    band.partition(k)
    lower = band[k]
    upper = band[k + 1 :].min()
    return (lower + upper) / flat.dtype.type(2)
