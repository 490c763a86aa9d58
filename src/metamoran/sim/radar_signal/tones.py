"""Sums of complex tones, the numerical core of the simulator.

``_sum_tones`` evaluates s[c, n] = sum_k a[k, c] exp(j (omega[k, c] n + beta n^2)) for
thousands of tones on hundreds of channels to 1e-6 of the summed magnitudes: a type-1
NUFFT (finufft) for static tones, a per-scatterer reference tone times a series in the
residual phase (or its low-rank Chebyshev form) for drifting ones. ``_unit_phasor`` is
exp(j phase) in complex64.
"""

from __future__ import annotations

import numpy as np

_TAYLOR_TOLERANCE = 1e-6
"""Error allowed in :func:`_sum_tones` relative to the summed magnitudes of the tones
(-120 dB of each tone): series truncation, interpolation and the NUFFT's kernel error."""

_MAX_TAYLOR_ARGUMENT_RAD = 0.75
"""Largest residual phase spread |delta omega + 2 gamma n| x half block length in the
drifting path of :func:`_sum_tones`; longer sample blocks are split (the series then
needs ~10 terms for 1e-6)."""



_NUFFT_EPSILON = 1e-7
"""Accuracy requested from finufft in the static path of :func:`_sum_tones`, a tenth of
``_TAYLOR_TOLERANCE``. A type-1 output is the sum over the points of the spreading
kernel's approximation of each exp(j m x_k), so its error is at most that approximation
error times sum_k |a_k|; finufft sizes the exponential-of-semicircle kernel so that the
error is about eps (Barnett, Magland & af Klinteberg, SIAM J. Sci. Comput. 41 (2019)
C479). Measured on a depth-los car (11,085 tones x 192 channels): 8e-8 of sum_k |a_k|;
eps = 1e-6 gave 7.7e-7, too close to the tolerance."""


def _sum_tones(
    amplitude: np.ndarray, omega: np.ndarray, n_samples: int,
    chirp_rate: np.ndarray | None = None, *, max_chunk: int = 1024,
) -> np.ndarray:
    """s[c, n] = sum_k amplitude[k, c] exp(j (omega[k, c] n + beta[k] n^2)), n = 0..N-1.

    Parameters
    ----------
    amplitude : ndarray of complex, shape (K, C)
    omega : ndarray, shape (K, C)
        Beat frequency in radians per sample (any real value; only omega mod 2 pi
        matters).
    n_samples : int
        N >= 1.
    chirp_rate : ndarray, shape (K,) or (K, C), optional
        beta, radians per sample^2: the beat-frequency drift of a moving scatterer within
        a chirp (2 pi S dtau/dt / fs^2), one value per scatterer or one per tone (then
        s[c, n] = sum_k amplitude exp(j (omega n + beta[k, c] n^2))).
    max_chunk : int
        Most scatterers summed per chunk of the drifting path (each chunk with as many
        series orders as its own spread needs).

    Returns
    -------
    ndarray of complex64, shape (C, n_samples)

    Raises
    ------
    ValueError
        Shapes that do not match, ``n_samples`` < 1, ``max_chunk`` < 1, non-finite
        ``omega`` or ``chirp_rate``.

    Notes
    -----
    Equivalent to the literal sum (K x C x N complex exponentials) to within
    ``_TAYLOR_TOLERANCE`` (1e-6) of sum_k |amplitude[k, c]| on every sample:

    - without ``chirp_rate`` (static tones) it is, per channel c, a type-1 non-uniform
      FFT: s[c, n] = sum_k a_k exp(j x_k n) with x_k = omega[k, c] reduced to
      [-pi, pi] (exp(j omega n) is 2 pi periodic in omega for integer n), evaluated by
      finufft for the 2N modes -N .. N-1 of which n = 0 .. N-1 are kept (no phase shift
      of the strengths needed), to about ``_NUFFT_EPSILON`` of sum_k |a_k|. No
      expansion in the channel spread of omega is involved, so its accuracy and cost do
      not depend on the spread.
    - with ``chirp_rate`` it is :func:`_drifting_tone_sum`: a per-scatterer reference
      tone exp(j omega_k n) times a series in the residual phase of each tone, as one
      matrix product per sample block, or, where the chunk's reference frequencies lie
      in a narrow band, a low-rank (Chebyshev-interpolated) form of the same product;
      its Notes give the expansions and their error bounds.

    References
    ----------
    Barnett, Magland & af Klinteberg, "A parallel non-uniform fast Fourier transform
    library based on an 'exponential of semicircle' kernel", SIAM J. Sci. Comput. 41
    (2019) C479 (finufft).
    """
    amplitude = np.asarray(amplitude)
    omega = np.asarray(omega, float)
    if amplitude.ndim != 2 or omega.shape != amplitude.shape:
        raise ValueError(f"amplitude and omega must be (K, C) arrays of one shape, got "
                         f"{amplitude.shape} and {omega.shape}")
    if int(n_samples) != n_samples or n_samples < 1:
        raise ValueError(f"n_samples must be a positive integer, got {n_samples}")
    if max_chunk < 1:
        raise ValueError(f"max_chunk must be >= 1, got {max_chunk}")
    if not np.all(np.isfinite(omega)):
        raise ValueError("omega must be finite")
    n_samples = int(n_samples)
    if chirp_rate is None:
        return _static_tone_sum(amplitude, omega, n_samples)
    drift = np.asarray(chirp_rate, float)
    if drift.shape == (amplitude.shape[0],):
        drift = np.repeat(drift[:, None], amplitude.shape[1], axis=1)
    if drift.shape != amplitude.shape:
        raise ValueError(f"chirp_rate must be (K,) or (K, C) = {amplitude.shape}, got "
                         f"{drift.shape}")
    if not np.all(np.isfinite(drift)):
        raise ValueError("chirp_rate must be finite")
    return _drifting_tone_sum(amplitude, omega, drift, n_samples, max_chunk=max_chunk)


def _static_tone_sum(amplitude: np.ndarray, omega: np.ndarray, n_samples: int) -> np.ndarray:
    """The static path of :func:`_sum_tones`: one finufft type-1 transform per channel.

    finufft's type 1 gives f[m] = sum_k c_k exp(+j m x_k) for the modes m = -M/2 ..
    M/2 - 1 (modeord 0); with M = 2N, the modes m = 0 .. N-1 (entries N .. 2N-1) are
    the samples n = m, so the strengths are the amplitudes themselves. The points are
    omega reduced to [-pi, pi] in float64 (exp(j omega n) is unchanged for integer n).
    Points differ per channel, so each channel has its own ``setpts``; one plan serves
    all channels (``spread_sort=0``: the fine grid of 4N points fits in cache, and the
    sort cost more than it saved, 0.065 s against 0.117 s of ``setpts`` on the depth-los
    car).
    """
    import finufft

    n_tones, n_channels = amplitude.shape
    out = np.zeros((n_channels, n_samples), np.complex64)
    if n_tones == 0:
        return out
    points = np.ascontiguousarray(omega.T)
    points -= (2.0 * np.pi) * np.rint(points / (2.0 * np.pi))
    strength = np.ascontiguousarray(amplitude.T, dtype=np.complex128)
    plan = finufft.Plan(1, (2 * n_samples,), eps=_NUFFT_EPSILON, isign=1, nthreads=1,
                        spread_sort=0)
    modes = np.empty(2 * n_samples, np.complex128)
    for channel in range(n_channels):
        plan.setpts(points[channel])
        plan.execute(strength[channel], out=modes)
        out[channel] = modes[n_samples:]
    return out


def _drifting_tone_sum(
    amplitude: np.ndarray, omega: np.ndarray, drift: np.ndarray, n_samples: int, *,
    max_chunk: int,
) -> np.ndarray:
    """The path of :func:`_sum_tones` with a per-tone chirp rate ``drift`` (K, C).

    Notes
    -----
    The scatterers are taken in chunks, in order of channel spread where that can lower
    a chunk's block count or series order (:func:`_sorting_pays`). In a chunk each
    scatterer's reference omega_k is the midrange of its omega over the rows, delta =
    omega - omega_k, and gamma = the whole chirp rate of the tone (the basis holds pure
    tones). The samples are cut into blocks of centre n_b and half-length M, short
    enough that |delta + 2 gamma n| M stays below ``_MAX_TAYLOR_ARGUMENT_RAD``; in a
    block (n = n_b + M x, |x| <= 1) the residual phase is phi_b + a x + b x^2
    (phi_b = delta n_b + gamma n_b^2, a = (delta + 2 gamma n_b) M, b = gamma M^2), and
    exp(j (a x + b x^2)) = sum_p C_p x^p with C_0 = 1, C_1 = j a,
    (p + 1) C_(p+1) = j a C_p + 2 j b C_(p-1) (from f' = j (a + 2 b x) f). So

        s[c, n_b + M x] = sum_p x^p sum_k T_p[k, c] exp(j omega_k n),
        T_p = A exp(j phi_b) C_p,

    cut where the majorant recurrence on max |a|, max |b| (:func:`_series_order`)
    falls below the tolerance. :func:`_drifting_block` evaluates one block either as
    one matrix product with E[k, n] = exp(j omega_k n) or in the low-rank form, which
    ever needs fewer multiplications.
    """
    n_tones, n_rows = amplitude.shape
    out = np.zeros((n_rows, n_samples), np.complex64)
    if n_tones == 0:
        return out
    n = np.arange(n_samples, dtype=float)
    highest, lowest = omega.max(axis=1), omega.min(axis=1)
    spread = highest - lowest
    chunk = int(np.clip(2_000_000 // max(n_rows, 1), 1, max_chunk))
    if n_tones > chunk and _sorting_pays(spread, drift, n_samples):
        spread_order = np.argsort(spread, kind="stable")
        amplitude, omega, drift = (amplitude[spread_order], omega[spread_order],
                                   drift[spread_order])
        highest, lowest = highest[spread_order], lowest[spread_order]
        spread = spread[spread_order]
    for start in range(0, n_tones, chunk):
        pick = slice(start, start + chunk)
        reference = 0.5 * (highest[pick] + lowest[pick])
        delta = omega[pick] - reference[:, None]
        gamma = drift[pick]
        max_delta = 0.5 * float(spread[pick].max())  # = max |delta| about the midrange
        max_gamma = max(float(gamma.max()), -float(gamma.min()))
        max_rate = max_delta + 2.0 * max_gamma * n_samples
        n_blocks = 1
        while max_rate * 0.5 * (n_samples / n_blocks) > _MAX_TAYLOR_ARGUMENT_RAD:
            n_blocks *= 2
        n_blocks = min(n_blocks, n_samples)
        edges = np.linspace(0, n_samples, n_blocks + 1).round().astype(int)
        for lo, hi in zip(edges[:-1], edges[1:], strict=True):
            out[:, lo:hi] += _drifting_block(amplitude[pick], reference, delta, gamma,
                                             n[lo:hi], max_delta=max_delta,
                                             max_gamma=max_gamma)
    return out


def _sorting_pays(spread: np.ndarray, drift: np.ndarray, n_samples: int) -> bool:
    """Whether chunks taken in order of channel ``spread`` can need fewer sample blocks
    or series orders than chunks in the given order (else the sort's copies are waste):
    the widest and the narrowest scatterer, with the largest drift, in one block."""
    drift_rate = 2.0 * float(np.abs(drift).max()) * n_samples
    if (0.5 * float(spread.max()) + drift_rate) * 0.5 * n_samples > _MAX_TAYLOR_ARGUMENT_RAD:
        return True  # the widest need several blocks (the rule of _drifting_tone_sum)
    half = 0.5 * (n_samples - 1)
    widest = (0.5 * float(spread.max()) + drift_rate) * half
    narrowest = (0.5 * float(spread.min()) + drift_rate) * half
    b_max = 0.5 * drift_rate / n_samples * half**2
    return _series_order(widest, b_max) > _series_order(narrowest, b_max)


def _drifting_block(amp, reference, delta, gamma, samples, *, max_delta, max_gamma):
    """One sample block ``samples`` of :func:`_drifting_tone_sum` (see its Notes):
    sum_p x^p [T_p^T @ E], as the cheaper of two equal products.

    Notes
    -----
    The series order comes from the bounds max |a| <= (max |delta| + 2 max |gamma|
    |n_b|) M and max |b| = max |gamma| M^2 (``max_delta``, ``max_gamma`` of the chunk).

    Direct: the orders are one matrix product [T_0 .. T_P]^T @ [E x^0; ..; E x^P]
    (x^p scales the columns of E, so (T_p^T @ E) x^p = T_p^T @ (E x^p)), rows x (P+1) K
    x B multiplications for B samples.

    Low rank: with m = n - n_b in [-M, M] and the chunk's reference frequencies in
    [w_c - h, w_c + h], exp(j omega_k m) = sum_j L_j(omega_k) exp(j w_j m) + err_k(m),
    w_j = w_c + h t_j at the r Chebyshev points t_j = cos((2 j + 1) pi / (2 r)) and L_j
    the Lagrange basis on them (barycentric formula, :func:`_chebyshev_lagrange`). For
    f(t) = exp(j theta t) on [-1, 1], theta = M h (the worst m), interpolation at the
    Chebyshev points errs by at most ||f^(r)|| / (2^(r-1) r!) = 2 (theta / 2)^r / r! in
    the real and in the imaginary part, so |err| <= sqrt(2) 2 (theta / 2)^r / r!.
    Then E = L' V + err with L'[k, j] = L_j(omega_k) exp(j omega_k n_b) and V[j, m] =
    exp(j w_j m), and the block is sum_p (T_p^T @ L') @ (V x^p): (P+1) rows r (K + B)
    multiplications. As |T_p| <= |A| c_p (the majorant) and sum_p c_p <= exp(max|a| +
    max|b|), the interpolation adds at most |A| exp(max|a| + max|b|) |err| to each
    tone; r is the smallest with that below half the tolerance, and this path cuts
    the series at the other half, so its total stays below ``_TAYLOR_TOLERANCE`` of
    each tone.
    """
    lo, hi = float(samples[0]), float(samples[-1])
    centre = 0.5 * (lo + hi)
    half_span = max(0.5 * (hi - lo), 1e-9)
    x = (samples - centre) / half_span
    a_max = (max_delta + 2.0 * max_gamma * abs(centre)) * half_span
    b_max = max_gamma * half_span**2
    n_tones, n_rows = amp.shape
    n_block = len(samples)
    direct_order = _series_order(a_max, b_max)
    half_band = 0.5 * float(reference.max() - reference.min())
    low_rank_order = _series_order(a_max, b_max, tolerance=0.5 * _TAYLOR_TOLERANCE)
    rank = _interpolation_rank(half_band * half_span,
                               tolerance=0.5 * _TAYLOR_TOLERANCE / np.exp(a_max + b_max))
    direct_cost = (direct_order + 1) * n_tones * n_rows * n_block
    low_rank_cost = (low_rank_order + 1) * n_rows * rank * (n_tones + n_block)
    low_rank = low_rank_cost < direct_cost
    order = low_rank_order if low_rank else direct_order
    terms = _series_terms(amp, delta, gamma, centre=centre, half_span=half_span,
                          order=order)
    powers = (x[None, :] ** np.arange(order + 1)[:, None]).astype(np.float32)
    if not low_rank:
        basis = _unit_phasor(reference[:, None] * samples[None, :])
        stacked = (basis[None] * powers[:, None, :]).reshape(-1, n_block)
        return terms.reshape(-1, n_rows).T @ stacked
    band_centre = 0.5 * float(reference.max() + reference.min())
    nodes = np.cos(np.pi * (2.0 * np.arange(rank) + 1.0) / (2.0 * rank))
    position = (reference - band_centre) / half_band if half_band > 0 else np.zeros(n_tones)
    left = (_chebyshev_lagrange(position, nodes) * _unit_phasor(reference * centre)[:, None]
            ).astype(np.complex64)
    right = _unit_phasor((band_centre + half_band * nodes)[:, None]
                         * (samples - centre)[None, :])
    reduced = np.matmul(left.T, terms)  # (P+1, r, rows): T_p^T @ L', transposed
    stacked = (right[None] * powers[:, None, :]).reshape(-1, n_block)
    return reduced.reshape(-1, n_rows).T @ stacked


def _series_terms(amp, delta, gamma, *, centre, half_span, order):
    """T_p = amp exp(j phi_b) C_p, p = 0 .. ``order`` (P+1, K, rows) complex64, for the
    block of centre n_b = ``centre`` and half-length M = ``half_span``: phi_b = delta
    n_b + gamma n_b^2 and C_0 = 1, C_1 = j a, (p + 1) C_(p+1) = j a C_p + 2 j b
    C_(p-1), a = (delta + 2 gamma n_b) M, b = gamma M^2 (float64 phase, float32 a, b)."""
    n_tones, n_rows = amp.shape
    terms = np.empty((order + 1, n_tones, n_rows), np.complex64)
    phase = delta * centre
    if centre != 0.0:
        phase += gamma * centre**2
    np.multiply(amp, _unit_phasor(phase), out=terms[0])
    if order == 0:
        return terms
    slope = delta + (2.0 * centre) * gamma
    slope *= half_span
    ja = _times_j(slope)
    jb2 = _times_j(gamma * (2.0 * half_span**2)) if order > 1 else None
    for p in range(order):
        np.multiply(ja, terms[p], out=terms[p + 1])
        if p > 0:
            terms[p + 1] += jb2 * terms[p - 1]
        if p > 0:
            terms[p + 1] *= np.float32(1.0 / (p + 1))
    return terms


def _times_j(values: np.ndarray) -> np.ndarray:
    """j x ``values`` (real) as complex64, written into the imaginary parts directly."""
    out = np.zeros(values.shape, np.complex64)
    out.view(np.float32).reshape(values.shape + (2,))[..., 1] = values
    return out


def _series_order(a_max: float, b_max: float, *, tolerance: float = _TAYLOR_TOLERANCE) -> int:
    """Last order P of the series of exp(j (a x + b x^2)), |x| <= 1, for ``tolerance``:
    the first P whose next majorant coefficient c_(P+1) (c_0 = 1, c_1 = |a|,
    (p + 1) c_(p+1) = |a| c_p + 2 |b| c_(p-1)) is below it."""
    order, bound, previous = 0, a_max, 1.0
    while bound > tolerance:
        order += 1
        bound, previous = (a_max * bound + 2.0 * b_max * previous) / (order + 1), bound
    return order


def _interpolation_rank(theta: float, *, tolerance: float) -> int:
    """Fewest Chebyshev points r with sqrt(2) 2 (theta / 2)^r / r! <= ``tolerance``: the
    bound on interpolating exp(j theta t), |t| <= 1 (see :func:`_drifting_block`)."""
    rank, bound = 1, 2.0 * np.sqrt(2.0) * 0.5 * theta
    while bound > tolerance:
        rank += 1
        bound *= 0.5 * theta / rank
    return rank


def _chebyshev_lagrange(position: np.ndarray, nodes: np.ndarray) -> np.ndarray:
    """(K, r) Lagrange basis L_j(t_k) on the Chebyshev points ``nodes`` cos((2 j + 1)
    pi / (2 r)) at ``position`` t_k in [-1, 1], by the barycentric formula
    L_j(t) = (w_j / (t - t_j)) / sum_i (w_i / (t - t_i)), w_j = (-1)^j sin((2 j + 1) pi
    / (2 r)) (Berrut & Trefethen, SIAM Review 46 (2004) 501, eq. 5.3); a position on a
    node gets L_j = 1 there and 0 elsewhere."""
    rank = len(nodes)
    if rank == 1:
        return np.ones((len(position), 1))
    j = np.arange(rank)
    weights = (-1.0) ** j * np.sin(np.pi * (2.0 * j + 1.0) / (2.0 * rank))
    difference = position[:, None] - nodes[None, :]
    on_node = difference == 0.0
    difference[on_node] = 1.0
    ratio = weights[None, :] / difference
    basis = ratio / ratio.sum(axis=1, keepdims=True)
    hit = on_node.any(axis=1)
    basis[hit] = on_node[hit].astype(float)
    return basis



def _unit_phasor(phase_rad: np.ndarray) -> np.ndarray:
    """exp(j phase) as complex64: the phase reduced to [-pi, pi] in float64, cos and sin
    in float32 (absolute error < 3e-7, below complex64's own resolution of the sums)."""
    phase_rad = np.asarray(phase_rad, float)
    turns = np.divide(phase_rad, 2.0 * np.pi)
    np.rint(turns, out=turns)
    turns *= -2.0 * np.pi  # phase - 2 pi rint(...), the same float64 values, in place
    turns += phase_rad
    reduced = turns.astype(np.float32)
    out = np.empty(reduced.shape, np.complex64)
    parts = out.view(np.float32).reshape(reduced.shape + (2,))
    np.cos(reduced, out=parts[..., 0])
    np.sin(reduced, out=parts[..., 1])
    return out

