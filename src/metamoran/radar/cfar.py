"""2-D CFAR detection (cell-averaging and ordered-statistic) and sub-bin peak finding.

The input is a *power* map (e.g. range-Doppler power summed over channels). Axis 0 is
usually Doppler (circular: pass ``boundary=("wrap", ...)``) and axis 1 range.

References
----------
Paper Sec. 5.3 (Doppler processing to detect moving objects 20 dB below clutter);
M. A. Richards, *Fundamentals of Radar Signal Processing*, Ch. 7 (CA-CFAR threshold
``alpha = N (P_fa^(-1/N) - 1)``); H. Rohling, "Radar CFAR thresholding in clutter and
multiple target situations", IEEE Trans. AES 19(4), 1983 (OS-CFAR).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
import scipy.fft
import scipy.ndimage
import scipy.optimize
import scipy.special
import scipy.stats

__all__ = [
    "CfarResult",
    "Peak",
    "cfar_2d",
    "ca_threshold_factor",
    "os_threshold_factor",
    "max_exponential_sum_threshold",
    "find_peaks",
    "parabolic_offset",
]

_BOUNDARY_MODES = {"wrap": "wrap", "reflect": "symmetric", "edge": "edge"}


@dataclass(frozen=True)
class CfarResult:
    """Outcome of :func:`cfar_2d`, all arrays shaped like the power map.

    Attributes
    ----------
    detections : ndarray of bool
        Cells whose power exceeds the threshold.
    noise_power : ndarray, float
        Local noise estimate (training-cell mean for CA, the ranked cell for OS).
    threshold_power : ndarray, float
        ``alpha * noise_power``.
    alpha : float
        Threshold factor set by the false-alarm probability (for a full training ring;
        with a ``valid`` mask CA cells with fewer training cells use their own).
    """

    detections: np.ndarray
    noise_power: np.ndarray
    threshold_power: np.ndarray
    alpha: float


@dataclass(frozen=True)
class Peak:
    """A local maximum among CFAR detections, with sub-bin position.

    ``index`` is the integer cell, ``position`` the interpolated fractional cell
    (``index + offset``, not wrapped), ``power`` and ``noise_power`` the map and noise
    values at ``index``, ``snr_db = 10 log10(power / noise_power)``.
    """

    index: tuple[int, int]
    position: tuple[float, float]
    power: float
    noise_power: float
    snr_db: float


def ca_threshold_factor(pfa: float, n_training: int, *, n_integrated: int = 1) -> float:
    """CA-CFAR factor ``alpha``: ``P(X > alpha * mean(training)) = pfa`` in noise.

    Parameters
    ----------
    pfa : float
        False-alarm probability per cell, in (0, 1).
    n_training : int
        Number of training cells averaged.
    n_integrated : int, optional
        Number of independent exponential (square-law) looks summed in each cell, e.g.
        the channels of a non-coherent integration; default 1.

    Returns
    -------
    float
        With ``M = n_integrated`` the cell is Gamma(M) and the training mean
        Gamma(N M) / N, so the ratio is F(2M, 2NM) distributed and
        ``alpha = F.isf(pfa, 2M, 2NM)``. For ``M = 1`` this is Richards' closed form
        ``N (pfa^(-1/N) - 1)``.

    Notes
    -----
    Assumes independent training cells; windowed FFTs correlate neighbouring bins a
    little, so the achieved false-alarm rate is somewhat above ``pfa``.
    """
    _check_pfa(pfa)
    if n_training < 1 or n_integrated < 1:
        raise ValueError("n_training and n_integrated must be >= 1")
    if n_integrated == 1:
        return float(n_training * (pfa ** (-1.0 / n_training) - 1.0))
    return float(scipy.stats.f.isf(pfa, 2 * n_integrated, 2 * n_training * n_integrated))


def max_exponential_sum_threshold(
    pfa: float, *, n_integrated: int = 1, n_max: int = 1, step: float = 0.005
) -> float:
    """Threshold ``tau`` with ``P(Y_1 + ... + Y_K > tau) <= pfa``, ``Y = max of L Exp(1)``.

    The statistic of a detector that keeps, in each of ``K = n_integrated`` independent
    cells (e.g. Doppler bins), the largest of ``L = n_max`` independent square-law
    hypotheses (e.g. Doppler-aliasing integers) normalised by the noise power, and sums
    the ``K`` cells non-coherently. For ``L = 1`` the sum is Gamma(K) (chi-square with
    ``2K`` degrees of freedom, halved).

    Parameters
    ----------
    pfa : float
        False-alarm probability of one test, in (0, 1).
    n_integrated : int
        Number of cells summed, ``K >= 1``.
    n_max : int
        Number of hypotheses maximised over in each cell, ``L >= 1``.
    step : float
        Grid step of the numerical convolution (units of the noise power); the result
        is rounded up by at most ``K * step``, so the false-alarm bound still holds.

    Returns
    -------
    float
        ``tau`` in units of the per-hypothesis noise power.

    Notes
    -----
    For ``K = 1`` the exact value ``-log(1 - (1 - pfa)^(1/L))`` is returned. Otherwise
    the distribution of ``Y`` (CDF ``(1 - e^-y)^L``) is discretised on bins of width
    ``step`` up to ``log L + 40`` (the mass beyond is below ``e^-40``), its ``K``-fold
    convolution is taken by FFT and ``tau`` is the upper edge of the first bin whose
    survival is at most ``pfa`` (rounded up by ``K`` bins: each summand lies at most one
    bin above its bin's lower edge). Positive correlation between the ``L`` hypotheses
    only lowers the true false-alarm rate.

    References
    ----------
    Richards, *Fundamentals of Radar Signal Processing*, Sec. 6.3 (non-coherent
    integration of square-law samples; Gamma / chi-square statistics).
    """
    _check_pfa(pfa)
    if n_integrated < 1 or n_max < 1:
        raise ValueError("n_integrated and n_max must be >= 1")
    if step <= 0:
        raise ValueError(f"step must be > 0, got {step}")
    if n_integrated == 1:
        return float(-np.log(-np.expm1(np.log1p(-pfa) / n_max)))
    return _max_exponential_sum_threshold(float(pfa), int(n_integrated), int(n_max), float(step))


@functools.lru_cache(maxsize=256)
def _max_exponential_sum_threshold(pfa: float, n_integrated: int, n_max: int, step: float) -> float:
    """The numerical convolution of :func:`max_exponential_sum_threshold` (``K > 1``).

    A pure function of its arguments, cached: the moving-object detector asks for the
    same few thresholds on every frame (one per frame shape), and each costs a
    ``K x 8500``-point FFT convolution (about 45 ms at ``K = 63``).
    """
    edges = np.arange(0.0, np.log(n_max) + 40.0 + step, step)
    cdf = (-np.expm1(-edges)) ** n_max
    pmf = np.diff(cdf)
    n_out = n_integrated * pmf.size
    n_fft = scipy.fft.next_fast_len(n_out, real=True)
    summed = scipy.fft.irfft(scipy.fft.rfft(pmf, n_fft) ** n_integrated, n_fft)[:n_out]
    survival = np.cumsum(np.clip(summed, 0.0, None)[::-1])[::-1]
    first = int(np.argmax(survival <= pfa)) if np.any(survival <= pfa) else n_out
    return float((first + n_integrated) * step)


def os_threshold_factor(
    pfa: float, n_training: int, rank: int, *, n_integrated: int = 1
) -> float:
    """OS-CFAR factor ``alpha``: ``P(X > alpha * Z_(rank)) = pfa`` in noise.

    Parameters
    ----------
    pfa : float
        False-alarm probability per cell.
    n_training : int
        Number of training cells ``N``.
    rank : int
        1-based rank ``k`` of the ordered training cell used as noise estimate.
    n_integrated : int, optional
        Independent exponential looks summed per cell (``M``); default 1.

    Returns
    -------
    float
        For ``M = 1`` the root of Rohling's ``prod_{i<k} (N - i) / (N - i + alpha) = pfa``;
        otherwise of ``E_u[Q(M, alpha F^-1(u))] = pfa`` with ``u ~ Beta(k, N - k + 1)``
        (the CDF of the k-th order statistic), evaluated by Gauss-Jacobi quadrature.
    """
    _check_pfa(pfa)
    if not 1 <= rank <= n_training:
        raise ValueError(f"rank must be in 1..{n_training}, got {rank}")

    def log_pfa(alpha: float) -> float:
        if n_integrated == 1:
            i = np.arange(rank)
            return float(np.sum(np.log(n_training - i) - np.log(n_training - i + alpha)))
        nodes, weights = scipy.special.roots_jacobi(64, n_training - rank, rank - 1)
        u = 0.5 * (nodes + 1.0)  # Beta(k, N-k+1) on (0, 1)
        z = scipy.special.gammaincinv(n_integrated, u)
        q = scipy.special.gammaincc(n_integrated, alpha * z)
        return float(np.log(np.sum(weights * q) / np.sum(weights)))

    target = np.log(pfa)
    hi = 1.0
    while log_pfa(hi) > target:
        hi *= 2.0
    return float(scipy.optimize.brentq(lambda a: log_pfa(a) - target, 1e-9, hi, xtol=1e-10))


def cfar_2d(
    power: np.ndarray,
    *,
    method: str = "ca",
    guard_cells: tuple[int, int] = (2, 2),
    training_cells: tuple[int, int] = (4, 8),
    pfa: float = 1e-6,
    n_integrated: int = 1,
    rank_fraction: float = 0.75,
    boundary: tuple[str, str] = ("wrap", "reflect"),
    valid: np.ndarray | None = None,
) -> CfarResult:
    """Two-dimensional CFAR on a power map.

    Parameters
    ----------
    power : ndarray, shape (n0, n1)
        Non-negative power (square-law) map.
    method : {"ca", "os"}
        Cell-averaging (mean of the training cells) or ordered-statistic (the
        ``rank_fraction``-quantile of the training cells; robust to nearby targets).
    guard_cells : (int, int)
        Guard half-widths along axes 0 and 1 (cells around the cell under test that
        are excluded, so a target's main lobe does not raise its own noise estimate).
    training_cells : (int, int)
        Training half-widths beyond the guard band along axes 0 and 1. The training
        region is the rectangle of half-widths ``guard + training`` minus the guard
        rectangle.
    pfa : float
        Design false-alarm probability per cell.
    n_integrated : int
        Independent exponential looks summed into each cell (e.g. channels
        integrated non-coherently); sets the noise statistics of the threshold.
    rank_fraction : float
        OS-CFAR rank as a fraction of the training cells; default 0.75.
    boundary : (str, str)
        Edge handling per axis: ``"wrap"`` (circular, e.g. Doppler), ``"reflect"`` or
        ``"edge"``.
    valid : ndarray of bool, optional
        Cells that may be detected and used as training cells (default all), e.g. the
        zero-Doppler bins emptied by static clutter removal are excluded. CA averages
        the valid training cells only (``alpha`` then follows each cell's count); OS
        ranks invalid cells last (a slightly higher quantile: conservative).

    Returns
    -------
    CfarResult

    Notes
    -----
    CA sums come from a summed-area table of the padded map: ``O(n)`` whatever the
    window size, equal to the literal sum over the training ring. OS uses
    :func:`scipy.ndimage.rank_filter` with the ring as footprint.
    """
    power = np.asarray(power, dtype=float)
    if power.ndim != 2:
        raise ValueError(f"power must be 2-D, got shape {power.shape}")
    guard = tuple(int(g) for g in guard_cells)
    train = tuple(int(t) for t in training_cells)
    if len(guard) != 2 or len(train) != 2 or min(guard) < 0 or min(train) < 0:
        raise ValueError("guard_cells and training_cells must be two non-negative integers")
    if train == (0, 0):
        raise ValueError("training_cells must not both be 0")
    outer = (guard[0] + train[0], guard[1] + train[1])
    n_outer = (2 * outer[0] + 1) * (2 * outer[1] + 1)
    n_guard = (2 * guard[0] + 1) * (2 * guard[1] + 1)
    n_training = n_outer - n_guard
    valid = np.ones(power.shape, bool) if valid is None else np.asarray(valid, dtype=bool)
    if valid.shape != power.shape:
        raise ValueError(f"valid must have shape {power.shape}, got {valid.shape}")
    if method == "ca" and valid.all():
        ring_sum = _ring_sum(_pad(power, outer, boundary), power.shape, outer, guard)
        noise = np.maximum(ring_sum, 0.0) / n_training
        alpha = ca_threshold_factor(pfa, n_training, n_integrated=n_integrated)
        alpha_map = np.full(power.shape, alpha)
    elif method == "ca":
        masked = _pad(np.where(valid, power, 0.0), outer, boundary)
        ring_sum = _ring_sum(masked, power.shape, outer, guard)
        ring_count = np.rint(
            _ring_sum(_pad(valid.astype(float), outer, boundary), power.shape, outer, guard)
        ).astype(int)
        noise = np.where(ring_count > 0, np.maximum(ring_sum, 0.0) / np.maximum(ring_count, 1),
                         np.inf)
        alpha_of_count = {
            int(n): ca_threshold_factor(pfa, int(n), n_integrated=n_integrated)
            for n in np.unique(ring_count[ring_count > 0])
        }
        alpha_map = np.full(power.shape, np.inf)
        for n, value in alpha_of_count.items():
            alpha_map[ring_count == n] = value
        alpha = alpha_of_count.get(n_training, max(alpha_of_count.values(), default=np.inf))
    elif method == "os":
        padded = _pad(np.where(valid, power, np.inf), outer, boundary)
        if not 0.0 < rank_fraction <= 1.0:
            raise ValueError(f"rank_fraction must be in (0, 1], got {rank_fraction}")
        footprint = np.ones((2 * outer[0] + 1, 2 * outer[1] + 1), dtype=bool)
        footprint[train[0]: train[0] + 2 * guard[0] + 1,
                  train[1]: train[1] + 2 * guard[1] + 1] = False
        rank = max(1, int(round(rank_fraction * n_training)))
        ranked = scipy.ndimage.rank_filter(padded, rank - 1, footprint=footprint, mode="constant")
        noise = ranked[outer[0]: outer[0] + power.shape[0], outer[1]: outer[1] + power.shape[1]]
        alpha = os_threshold_factor(pfa, n_training, rank, n_integrated=n_integrated)
        alpha_map = np.full(power.shape, alpha)
    else:
        raise ValueError(f"method must be 'ca' or 'os', got {method!r}")
    threshold = alpha_map * noise
    return CfarResult(
        detections=valid & (power > threshold), noise_power=noise, threshold_power=threshold,
        alpha=alpha,
    )


def parabolic_offset(left: np.ndarray, centre: np.ndarray, right: np.ndarray) -> np.ndarray:
    """Vertex offset in (-0.5, 0.5) of the parabola through three log-power samples.

    ``0.5 (l - r) / (l - 2 c + r)`` on ``log`` values (Gaussian interpolation: exact
    for a Gaussian main lobe, a few hundredths of a bin for Hann-windowed FFT peaks);
    0 where the three points are not a strict maximum.
    """
    left, centre, right = (np.asarray(v, dtype=float) for v in (left, centre, right))
    curvature = left - 2.0 * centre + right
    with np.errstate(divide="ignore", invalid="ignore"):
        offset = np.where(curvature < 0, 0.5 * (left - right) / curvature, 0.0)
    return np.clip(offset, -0.5, 0.5)


def find_peaks(
    power: np.ndarray,
    cfar: CfarResult,
    *,
    boundary: tuple[str, str] = ("wrap", "reflect"),
) -> list[Peak]:
    """Local maxima (3 x 3 neighbourhood) among CFAR detections, sub-bin interpolated.

    Parameters
    ----------
    power : ndarray, shape (n0, n1)
        The map that was thresholded.
    cfar : CfarResult
        Its CFAR outcome.
    boundary : (str, str)
        Per axis, ``"wrap"`` for circular axes (neighbours wrap around, e.g. Doppler);
        otherwise the first and last cells get no interpolation.

    Returns
    -------
    list of Peak
        Sorted by decreasing power. Offsets come from :func:`parabolic_offset` on
        ``log(power)`` along each axis separately.
    """
    power = np.asarray(power, dtype=float)
    modes = tuple("wrap" if b == "wrap" else "nearest" for b in boundary)
    neighbourhood_max = scipy.ndimage.maximum_filter(power, size=3, mode=modes)
    is_peak = cfar.detections & (power >= neighbourhood_max)
    i0, i1 = np.nonzero(is_peak)
    if i0.size == 0:
        return []
    log_power = np.log(np.maximum(power, np.finfo(float).tiny))
    offsets = [
        _axis_offsets(log_power, (i0, i1), axis, boundary[axis] == "wrap") for axis in (0, 1)
    ]
    peaks = []
    for k in np.argsort(-power[i0, i1], kind="stable"):
        noise = float(cfar.noise_power[i0[k], i1[k]])
        value = float(power[i0[k], i1[k]])
        peaks.append(
            Peak(
                index=(int(i0[k]), int(i1[k])),
                position=(i0[k] + float(offsets[0][k]), i1[k] + float(offsets[1][k])),
                power=value,
                noise_power=noise,
                snr_db=float(10.0 * np.log10(value / noise)) if noise > 0 else float("inf"),
            )
        )
    return peaks


def _axis_offsets(
    log_power: np.ndarray, index: tuple[np.ndarray, np.ndarray], axis: int, wrap: bool
) -> np.ndarray:
    n = log_power.shape[axis]
    centre = np.asarray(index[axis])
    lo, hi = centre - 1, centre + 1
    inside = np.ones(centre.shape, dtype=bool)
    if wrap:
        lo, hi = lo % n, hi % n
    else:
        inside = (lo >= 0) & (hi < n)
        lo, hi = np.clip(lo, 0, n - 1), np.clip(hi, 0, n - 1)

    def at(k: np.ndarray) -> np.ndarray:
        idx = list(index)
        idx[axis] = k
        return log_power[tuple(idx)]

    offset = parabolic_offset(at(lo), at(centre), at(hi))
    return np.where(inside, offset, 0.0)


def _check_pfa(pfa: float) -> None:
    if not 0.0 < pfa < 1.0:
        raise ValueError(f"pfa must be in (0, 1), got {pfa}")


def _pad(power: np.ndarray, outer: tuple[int, int], boundary: tuple[str, str]) -> np.ndarray:
    if len(boundary) != 2 or any(b not in _BOUNDARY_MODES for b in boundary):
        raise ValueError(f"boundary must be two of {sorted(_BOUNDARY_MODES)}, got {boundary}")
    for axis in (0, 1):
        if boundary[axis] == "wrap":
            continue
        if outer[axis] > power.shape[axis]:
            raise ValueError(
                f"CFAR window half-width {outer[axis]} exceeds axis {axis} size "
                f"{power.shape[axis]}"
            )
    padded = power
    for axis in (0, 1):
        widths = [(0, 0), (0, 0)]
        widths[axis] = (outer[axis], outer[axis])
        padded = np.pad(padded, widths, mode=_BOUNDARY_MODES[boundary[axis]])
    return padded


def _ring_sum(
    padded: np.ndarray, shape: tuple[int, int], outer: tuple[int, int], guard: tuple[int, int]
) -> np.ndarray:
    """Sum over the training ring (outer box minus guard box) of every original cell."""
    table = _summed_area(padded)
    return _box_sum(table, shape, outer, outer) - _box_sum(table, shape, outer, guard)


def _summed_area(padded: np.ndarray) -> np.ndarray:
    table = np.zeros((padded.shape[0] + 1, padded.shape[1] + 1))
    np.cumsum(np.cumsum(padded, axis=0), axis=1, out=table[1:, 1:])
    return table


def _box_sum(
    table: np.ndarray, shape: tuple[int, int], outer: tuple[int, int], half: tuple[int, int]
) -> np.ndarray:
    """Sum over the box of half-widths ``half`` centred on every original cell."""
    r0 = np.arange(shape[0]) + outer[0] - half[0]
    r1 = np.arange(shape[0]) + outer[0] + half[0] + 1
    c0 = np.arange(shape[1]) + outer[1] - half[1]
    c1 = np.arange(shape[1]) + outer[1] + half[1] + 1
    return (
        table[np.ix_(r1, c1)] - table[np.ix_(r0, c1)] - table[np.ix_(r1, c0)]
        + table[np.ix_(r0, c0)]
    )
