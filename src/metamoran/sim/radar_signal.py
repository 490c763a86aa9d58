"""Closed-form FMCW IF samples of the MMWCAS cascade for a set of point scatterers.

:func:`simulate_frames` turns a :class:`~metamoran.sim.scatterers.ScattererSet` into
radar cubes (frames, loops, tx, rx, samples), complex64, TX in TX-id order (as
:class:`metamoran.types.FrameSource` returns them), in ADC counts:

- the IF tone of every scatterer on every virtual channel from the EXACT bistatic path
  tau = (|p - tx| + |p - rx|) / c: s(t) = A exp(+j 2 pi (f0 tau + S tau t - S tau^2 / 2)),
  t from the ADC start, f0 = ``config.adc_start_freq_hz`` (REFERENCE.md §1);
- TDM timing: TX i's chirp of loop l starts at ``(l * n_slots + slot_of_tx[i]) *
  chirp_period_s`` after the frame start; moving scatterers are placed at their
  position at each chirp's ADC start and their range rate adds the Doppler shift
  f0 dtau/dt to the beat frequency within the chirp;
- amplitude from the radar equation per path (:mod:`metamoran.sim.link_budget`: TX
  power, element pattern towards the scatterer for the TX and the RX, lambda, RCS,
  1/(R_t R_r)), thermal noise kT0 F fs, receiver gain to counts, int16 quantisation
  with clipping;
- optional per-channel gain/phase/delay mismatch (what TI's calibration removes).

:func:`simulate_scene` adds the scene-level steps: gathering every object's scatterers
and attenuating those hidden behind another surface (radar occlusion).

References
----------
REFERENCE.md §1 (IF convention, TDM order, channel calibration); paper Sec. 3 (FMCW
primer), Sec. 8.3 (long range with Doppler).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..constants import SPEED_OF_LIGHT_M_PER_S
from ..radar.array import AntennaArray, mmwcas_array
from ..radar.config import IF_PASSBAND_FRACTION, RadarConfig
from .link_budget import (
    DEFAULT_LINK_BUDGET,
    LinkBudget,
    counts_per_sqrt_watt,
    element_gain_linear,
    noise_std_counts,
    radar_equation_amplitude_sqrt_w,
)
from .scatterers import ScattererSet, concat_scatterers

__all__ = [
    "ChannelMismatch",
    "random_channel_mismatch",
    "simulate_frames",
    "simulate_scene",
    "radar_occlusion_factor",
    "scene_scatterers",
    "quantize_int16",
    "OCCLUSION_LOSS_DB_BY_LABEL",
    "if_filter_gain",
]

_TAYLOR_TOLERANCE = 1e-6
"""Error allowed in :func:`_sum_tones` relative to the summed magnitudes of the tones
(-120 dB of each tone): series truncation, interpolation and the NUFFT's kernel error."""

_MAX_TAYLOR_ARGUMENT_RAD = 0.75
"""Largest residual phase spread |delta omega + 2 gamma n| x half block length in the
drifting path of :func:`_sum_tones`; longer sample blocks are split (the series then
needs ~10 terms for 1e-6)."""


@dataclass(frozen=True)
class ChannelMismatch:
    """Per-channel receive-chain errors of the cascade (rows TX-id, columns RX).

    Parameters
    ----------
    gain : ndarray of complex, shape (n_tx, n_rx)
        Complex amplitude factor (gain and phase) of each virtual channel.
    delay_s : ndarray, shape (n_tx, n_rx)
        Extra delay of each channel's path (LO/IF routing), which shifts its beat
        frequency by S * delay - the "frequency mismatch" TI's calibration measures as a
        range-bin offset.
    """

    gain: np.ndarray
    delay_s: np.ndarray


def random_channel_mismatch(
    rng: np.random.Generator,
    *,
    n_tx: int = 12,
    n_rx: int = 16,
    gain_std_db: float = 1.0,
    delay_std_s: float = 50e-12,
) -> ChannelMismatch:
    """Draw a plausible cascade mismatch: log-normal gain, uniform phase, small delays.

    Phases are uniform over 2 pi: the four AWR2243 share one LO distributed over board
    traces, so inter-chip phases are arbitrary until calibrated (TI cascade user guide).
    ``delay_std_s`` of 50 ps is ~1.5 cm of trace; gains vary ~1 dB between channels.
    """
    gain_db = rng.normal(0.0, gain_std_db, (n_tx, n_rx))
    phase = rng.uniform(0.0, 2.0 * np.pi, (n_tx, n_rx))
    gain = 10.0 ** (gain_db / 20.0) * np.exp(1j * phase)
    return ChannelMismatch(gain=gain, delay_s=rng.normal(0.0, delay_std_s, (n_tx, n_rx)))


def quantize_int16(cube: np.ndarray) -> np.ndarray:
    """Round I and Q to integers and clip to the int16 range, as the 16-bit ADC words.

    Returns complex64 holding the integer values the files store: the same numbers as
    :func:`metamoran.io.mmwcas.quantize_to_int16` (the writer's own rounding, half to
    even, clipping at full scale) gives as int16 (I, Q) pairs, converted back.

    Notes
    -----
    Works in place on a float32 view of a complex64 copy instead of going through
    float64 and int16 pairs: rounding a float32 value to the nearest integer (half to
    even) gives an integer a float32 holds exactly, and the clip bounds are exact in
    float32, so the values are identical (``tests/test_eval_simulation.py``); adding
    +0.0 turns the -0.0 that ``rint`` leaves for small negative values into +0.0, as
    the int16 round trip does. NaN or infinite samples raise ``ValueError`` as there.
    """
    out = np.array(cube, dtype=np.complex64, copy=True)
    parts = out.view(np.float32)
    if not np.all(np.isfinite(parts)):
        raise ValueError("samples must be finite to quantize them")
    np.rint(parts, out=parts)
    np.clip(parts, np.iinfo(np.int16).min, np.iinfo(np.int16).max, out=parts)
    parts += np.float32(0.0)
    return out



IF_STOPBAND_ATTENUATION_DB = 60.0
"""Attenuation of the AWR2243 decimation filter's stop band (beat frequencies >= fs),
datasheet-class value; without it a complex-sampled cube would alias targets beyond
the maximum range to low bins with full strength."""


def if_filter_gain(beat_freq_hz: np.ndarray, *, sample_rate_hz: float) -> np.ndarray:
    """Amplitude response of the receiver's IF chain at ``beat_freq_hz``.

    1 up to 0.9 fs, a raised-cosine (in dB) transition to -60 dB at fs, -60 dB beyond
    (and for negative beat frequencies, i.e. the image band). Models the anti-alias /
    decimation filter that defines the radar's maximum range. The formula is evaluated
    only outside the passband, where it differs from 1 (the moving synthesis asks for
    millions of beat frequencies, nearly all inside it).
    """
    f = np.asarray(beat_freq_hz, float) / sample_rate_hz
    edge = IF_PASSBAND_FRACTION
    gain = np.ones(f.shape)
    outside = (f >= edge) | (f < 0)  # inside the passband the formula below is exactly 1
    if not outside.any():
        return gain[()]
    f = f[outside]
    transition = np.clip((f - edge) / (1.0 - edge), 0.0, 1.0)
    attenuation_db = IF_STOPBAND_ATTENUATION_DB * 0.5 * (1.0 - np.cos(np.pi * transition))
    attenuation_db = np.where(f < 0, IF_STOPBAND_ATTENUATION_DB, attenuation_db)
    gain[outside] = 10.0 ** (-attenuation_db / 20.0)
    return gain[()]


# --- tone synthesis -----------------------------------------------------------------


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


# --- geometry of the channels -----------------------------------------------------------


def _slot_of_tx(config: RadarConfig, n_tx: int) -> np.ndarray:
    """Chirp slot of each TX in a loop (-1 for TX that do not transmit)."""
    slots = np.full(n_tx, -1, dtype=int)
    for slot, tx in enumerate(config.tx_order):
        if not 0 <= tx < n_tx:
            raise ValueError(f"tx_order names TX index {tx}, the array has {n_tx} TX")
        if slots[tx] < 0:
            slots[tx] = slot
    return slots


def _path_geometry(
    positions_m: np.ndarray, tx_m: np.ndarray, rx_m: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Ranges (K, T), (K, R) and unit vectors (K, T, 3), (K, R, 3) from the TX ``tx_m``
    (T, 3) and RX ``rx_m`` (R, 3) to scatterers at ``positions_m`` (K, 3)."""
    to_tx = positions_m[:, None, :] - tx_m[None, :, :]
    to_rx = positions_m[:, None, :] - rx_m[None, :, :]
    range_tx = np.linalg.norm(to_tx, axis=-1)
    range_rx = np.linalg.norm(to_rx, axis=-1)
    return range_tx, range_rx, to_tx / range_tx[..., None], to_rx / range_rx[..., None]


def _path_amplitude_sqrt_w(range_tx, range_rx, unit_tx, unit_rx, *, config, budget):
    """Radar-equation amplitude sqrt(P_r / sigma) (K, T, R) of every TX -> scatterer -> RX
    path, with the element gains towards the scatterer (:func:`_path_geometry`'s output)."""
    return radar_equation_amplitude_sqrt_w(
        wavelength_m=config.wavelength_m,
        range_tx_m=range_tx[:, :, None],
        range_rx_m=range_rx[:, None, :],
        gain_tx=element_gain_linear(unit_tx, budget)[:, :, None],
        gain_rx=element_gain_linear(unit_rx, budget)[:, None, :],
        budget=budget,
    )


def _channel_tones(
    positions_m: np.ndarray,
    velocities_mps: np.ndarray,
    sqrt_rcs_m: np.ndarray,
    tx_m: np.ndarray,
    rx_m: np.ndarray,
    *,
    config: RadarConfig,
    budget: LinkBudget,
    delay_offset_s: np.ndarray,
    gain: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Complex amplitude (counts), beat frequency (rad/sample) and chirp rate per channel.

    ``positions_m`` (K, 3) at the ADC start of the chirp; ``tx_m`` (T, 3), ``rx_m``
    (R, 3). Returns amplitude and omega (K, T, R) and the within-chirp drift of the beat
    frequency beta = 2 pi S dtau/dt / fs^2 (K,) (rad/sample^2, channel mean).
    """
    range_tx, range_rx, unit_tx, unit_rx = _path_geometry(positions_m, tx_m, rx_m)
    tau = (range_tx[:, :, None] + range_rx[:, None, :]) / SPEED_OF_LIGHT_M_PER_S
    tau = tau + delay_offset_s[None]
    range_rate_tx = np.einsum("kd,ktd->kt", velocities_mps, unit_tx)
    range_rate_rx = np.einsum("kd,krd->kr", velocities_mps, unit_rx)
    tau_rate = (range_rate_tx[:, :, None] + range_rate_rx[:, None, :]) / SPEED_OF_LIGHT_M_PER_S
    slope = config.slope_hz_per_s
    f0 = config.adc_start_freq_hz
    phase = 2.0 * np.pi * (f0 * tau - 0.5 * slope * tau**2)
    omega = 2.0 * np.pi * (slope * tau + f0 * tau_rate) / config.sample_rate_hz
    amplitude_sqrt_w = _path_amplitude_sqrt_w(range_tx, range_rx, unit_tx, unit_rx,
                                              config=config, budget=budget)
    scale = counts_per_sqrt_watt(config.rx_gain_db, budget)
    passband = if_filter_gain(omega * config.sample_rate_hz / (2.0 * np.pi),
                              sample_rate_hz=config.sample_rate_hz)
    amplitude = (scale * amplitude_sqrt_w * sqrt_rcs_m[:, None, None] * passband
                 * _unit_phasor(phase))
    chirp_rate = 2.0 * np.pi * slope * tau_rate.mean(axis=(1, 2)) / config.sample_rate_hz**2
    return amplitude * gain[None], omega, chirp_rate


def simulate_frames(
    scatterers: ScattererSet,
    *,
    config: RadarConfig,
    array: AntennaArray | None = None,
    n_frames: int = 2,
    rng: np.random.Generator | None = None,
    budget: LinkBudget = DEFAULT_LINK_BUDGET,
    mismatch: ChannelMismatch | None = None,
    noise: bool = True,
    quantize: bool = True,
    empty_leading_loops: tuple[int, ...] | None = None,
    keep_frames: tuple[int, ...] | None = None,
) -> np.ndarray:
    """ADC cubes of ``n_frames`` frames for scatterers seen by a radar at the origin.

    Parameters
    ----------
    scatterers : ScattererSet
        Scattering centres (positions at the start of frame 0, motion, sqrt-RCS).
    config : RadarConfig
        Chirp, timing and TDM order.
    array : AntennaArray, optional
        TX/RX positions; the MMWCAS array by default.
    n_frames : int
        Frames to simulate; frame f starts at ``f * config.frame_period_s``.
    rng : numpy.random.Generator, optional
        Noise source (a fresh default generator if omitted).
    budget : LinkBudget
        TX power, gains, noise figure, ADC scale.
    mismatch : ChannelMismatch, optional
        Per-channel gain/phase/delay errors (none: an ideally calibrated radar).
    noise : bool
        Add thermal noise kT0 F fs per complex sample.
    quantize : bool
        Round to int16 ADC words with clipping.
    empty_leading_loops : tuple of int, optional
        Per frame, how many leading loops the capture lost (left zero, no signal, no
        noise), e.g. ``(n_loops // 2, 0)`` for a TDA2 card's incomplete first frame;
        those chirps are not computed.
    keep_frames : tuple of int, optional
        Compute and return only these frames of the ``n_frames``-frame capture (in this
        order), e.g. ``(1,)`` for the one frame the pipeline processes. Each is
        bit-identical to the same frame of the full simulation: every frame has its
        own noise stream spawned from ``rng`` (see :func:`_add_noise`), so only the
        kept frames' noise is drawn. Default: all frames.

    Returns
    -------
    ndarray of complex64, shape (n_kept_frames, n_loops, n_tx, n_rx, n_samples)
        TX in TX-id order; TX absent from ``config.tx_order`` carry noise only.
        ``n_kept_frames`` is ``n_frames`` unless ``keep_frames`` is given.

    Notes
    -----
    Static scatterers (zero velocity) give the same chirp in every loop and frame, so
    their contribution is computed once per virtual channel and broadcast over loops
    (the loops then differ only by noise): exactly the per-chirp model for v = 0.
    Moving scatterers are evaluated per chirp at their position and velocity at that
    chirp's ADC start (uniform motion plus any sway, :meth:`ScattererSet.positions_at`:
    a walker's limbs accelerate through the capture), with tau(t) = tau + (dtau/dt) t
    inside the chirp: the Doppler term f0 dtau/dt in the beat frequency and the
    range-migration chirp S (dtau/dt) t^2 (0.1 rad over a 40 us chirp at 30 m/s), both
    per channel and chirp; only the S (dtau/dt)^2 t^2 / 2 and S tau dtau/dt terms
    (< 1e-6 rad) and a sway's acceleration within one chirp (a walker's leg, ~7 m/s^2,
    moves 6 nm off the linear path in a 40 us chirp) are dropped (REFERENCE.md IF
    model). The per-chirp sum is computed per rigid group of movers
    (``_moving_chirps``), equal to the literal one to < 1e-6 of the tones
    (tests/test_sim_radar_moving.py).
    Paper Sec. 3; REFERENCE.md §1.
    """
    if n_frames < 1:
        raise ValueError(f"n_frames must be >= 1, got {n_frames}")
    array = array if array is not None else mmwcas_array()
    rng = rng if rng is not None else np.random.default_rng()
    n_tx, n_rx, n_samples, n_loops = array.n_tx, array.n_rx, config.n_samples, config.n_loops
    slots = _slot_of_tx(config, n_tx)
    active = slots >= 0
    gain = np.ones((n_tx, n_rx), complex) if mismatch is None else np.asarray(mismatch.gain)
    delay = np.zeros((n_tx, n_rx)) if mismatch is None else np.asarray(mismatch.delay_s)
    visible = np.abs(scatterers.sqrt_rcs_m) > 0
    moving = visible & scatterers.moves
    static = visible & ~moving

    kept = _kept_frames(keep_frames, n_frames)

    cube = np.zeros((len(kept), n_loops, n_tx, n_rx, n_samples), np.complex64)
    static_chirp = _static_chirps(
        scatterers.select(static), array, config=config, budget=budget, gain=gain, delay=delay
    )
    static_chirp[~active] = 0
    cube += static_chirp[None, None]
    empty = tuple(empty_leading_loops or ()) + (0,) * n_frames
    if moving.any():
        for position, frame in enumerate(kept):
            first = int(empty[frame])
            cube[position, first:] += _moving_chirps(
                scatterers.select(moving), array, config=config, budget=budget,
                gain=gain, delay=delay, frame_start_s=frame * config.frame_period_s,
                slots=slots, first_loop=first,
            )
    if noise:
        _add_noise(cube, rng, noise_std_counts(config.sample_rate_hz, config.rx_gain_db, budget),
                   frames=kept, n_frames=n_frames)
    for position, frame in enumerate(kept):
        cube[position, : int(empty[frame])] = 0
    return quantize_int16(cube) if quantize else cube


def _kept_frames(keep_frames: tuple[int, ...] | None, n_frames: int) -> tuple[int, ...]:
    """The frame numbers :func:`simulate_frames` computes, checked."""
    if keep_frames is None:
        return tuple(range(n_frames))
    kept = tuple(int(f) for f in keep_frames)
    if not kept or len(set(kept)) != len(kept) or not all(0 <= f < n_frames for f in kept):
        raise ValueError(f"keep_frames must be distinct frames of 0..{n_frames - 1}, "
                         f"got {keep_frames}")
    return kept


def _static_chirps(
    scatterers: ScattererSet, array: AntennaArray, *, config: RadarConfig,
    budget: LinkBudget, gain: np.ndarray, delay: np.ndarray,
) -> np.ndarray:
    """One chirp per virtual channel (n_tx, n_rx, n_samples) for static scatterers."""
    n_tx, n_rx = array.n_tx, array.n_rx
    if len(scatterers) == 0:
        return np.zeros((n_tx, n_rx, config.n_samples), np.complex64)
    amplitude, omega, _ = _channel_tones(
        scatterers.positions_m, scatterers.velocities_mps, scatterers.sqrt_rcs_m,
        array.tx_positions_m, array.rx_positions_m,
        config=config, budget=budget, delay_offset_s=delay, gain=gain,
    )
    k = len(scatterers)
    chirps = _sum_tones(amplitude.reshape(k, -1), omega.reshape(k, -1), config.n_samples)
    return chirps.reshape(n_tx, n_rx, config.n_samples)


_AMPLITUDE_NODES = 8
"""Chebyshev nodes over a frame at which :func:`_moving_chirps` evaluates the smooth
amplitude terms (radar equation and element gains) of each moving path; between them a
degree-7 polynomial in time interpolates them (relative error < 1e-9 for the scenes'
motions, tests/test_sim_radar_moving.py)."""

_MOVING_CHUNK = 256
"""Scatterers per Taylor chunk in the moving synthesis: chunks of similar residual spread
need fewer orders, and 256 x 1024 x N products still run near the GEMM rate."""


_MIN_FACTORED_GROUP = 8
"""Smallest rigid group :func:`_moving_chirps` sums with its own row factoring; smaller
groups (a limb's few scatterers) are summed together directly: their few tones cost less
in extra Taylor orders and blocks than the per-row phasors of a group of their own."""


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


class _PathMotion:
    """Exact distance and range rate from fixed antennas to moving scatterers.

    For uniform motion p(t) = p + v t, |p(t) - a|^2 = q0 + 2 q1 t + q2 t^2 (q0 =
    |p - a|^2, q1 = (p - a) . v, q2 = |v|^2), so the distance at any time is one square
    root and its rate (q1 + q2 t) / |p(t) - a|: the same numbers as placing the
    scatterer and taking the norm (to float64 rounding, < 1e-13 m at 320 m), without the
    (K, L, A, 3) arrays. Swaying scatterers (:class:`ScattererSet`) are placed at each
    time (:meth:`ScattererSet.positions_at`) and their distance and rate
    ((p(t) - a) . v(t) / |p(t) - a|) taken literally.
    """

    def __init__(self, scatterers: ScattererSet, antennas_m: np.ndarray) -> None:
        swaying = scatterers.sways
        self._uniform = np.flatnonzero(~swaying)
        self._swaying = np.flatnonzero(swaying)
        self._swaying_set = scatterers.select(self._swaying)
        self._antennas_m = antennas_m
        positions_m = scatterers.positions_m[self._uniform]
        velocities_mps = scatterers.velocities_mps[self._uniform]
        offset = positions_m[:, None, :] - antennas_m[None, :, :]
        self.q0 = np.einsum("kad,kad->ka", offset, offset)
        self.q1 = np.einsum("kad,kd->ka", offset, velocities_mps)
        self.q2 = np.einsum("kd,kd->k", velocities_mps, velocities_mps)[:, None]

    def at(self, times_s: np.ndarray, columns: slice | np.ndarray = slice(None)
           ) -> tuple[np.ndarray, np.ndarray]:
        """Distance and range rate (K, L, A) at ``times_s`` (L,) to antennas ``columns``."""
        t = np.asarray(times_s, float)[None, :, None]
        q0, q1 = self.q0[:, None, columns], self.q1[:, None, columns]
        q2 = self.q2[:, None, :]
        uniform_distance = np.sqrt(q0 + t * (2.0 * q1 + q2 * t))
        if not len(self._swaying):
            return uniform_distance, (q1 + q2 * t) / uniform_distance
        shape = (len(self._uniform) + len(self._swaying),) + uniform_distance.shape[1:]
        distance, rate = np.empty(shape), np.empty(shape)
        distance[self._uniform] = uniform_distance
        rate[self._uniform] = (q1 + q2 * t) / uniform_distance
        offset = (self._swaying_set.positions_at(times_s)[:, :, None, :]
                  - self._antennas_m[columns][None, None])
        distance[self._swaying] = np.linalg.norm(offset, axis=-1)
        rate[self._swaying] = np.einsum(
            "klad,kld->kla", offset, self._swaying_set.velocities_at(times_s)
        ) / distance[self._swaying]
        return distance, rate


def _interpolation_matrix(times_s: np.ndarray, nodes_s: np.ndarray) -> np.ndarray:
    """(len(times), len(nodes)) weights of the polynomial through values at ``nodes_s``
    (Chebyshev basis on the nodes' span; times at most a few per cent outside it)."""
    lo, hi = nodes_s.min(), nodes_s.max()
    centre, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
    degree = len(nodes_s) - 1
    at_nodes = np.polynomial.chebyshev.chebvander((nodes_s - centre) / half, degree)
    at_times = np.polynomial.chebyshev.chebvander((times_s - centre) / half, degree)
    return np.linalg.solve(at_nodes.T, at_times.T).T


def _path_gain(scatterers, tx_m, rx_m, times_s, *, config, budget):
    """Radar-equation amplitude sqrt(P_r / sigma) (K, T, L, R) evaluated literally."""
    shape = (len(scatterers), len(tx_m), len(times_s), len(rx_m))
    out = np.empty(shape)
    positions_m = scatterers.positions_at(times_s)
    for i in range(len(times_s)):
        paths = _path_geometry(positions_m[:, i], tx_m, rx_m)
        out[:, :, i, :] = _path_amplitude_sqrt_w(*paths, config=config, budget=budget)
    return out


class _SmoothPathGain:
    """Radar-equation amplitude of every moving path at every chirp, interpolated in time.

    ``chirp_times_s`` (T, L) are the ADC starts of the chirps of the T transmitting TX
    (``tx_m``, (T, 3)); :meth:`for_tx` gives TX i's (K, L, R). The amplitude
    (1 / (R_t R_r) and the element gains towards the scatterer) is analytic in time over
    a frame while the scatterer stays in front of the board, so a degree-7 Chebyshev
    interpolant through ``_AMPLITUDE_NODES`` times over the frame matches the literal
    per-chirp value to < 1e-9 relative (tests/test_sim_radar_moving.py). Scatterers
    whose gain vanishes at a node (behind the board, where the pattern has a kink) are
    evaluated literally at every chirp instead.
    """

    def __init__(self, scatterers, tx_m, rx_m, chirp_times_s, *, config, budget):
        self._scatterers, self._tx_m, self._rx_m = scatterers, tx_m, rx_m
        self._times, self._config, self._budget = chirp_times_s, config, budget
        lo, hi = float(chirp_times_s.min()), float(chirp_times_s.max())
        self._nodes = None  # few chirps per TX: every one evaluated literally
        if hi - lo > 0 and chirp_times_s.shape[1] > _AMPLITUDE_NODES:
            j = np.arange(_AMPLITUDE_NODES)
            self._nodes = 0.5 * (lo + hi) - 0.5 * (hi - lo) * np.cos(
                np.pi * (j + 0.5) / _AMPLITUDE_NODES)
            self._at_nodes = _path_gain(scatterers, tx_m, rx_m, self._nodes, config=config,
                                        budget=budget)
            self._literal = np.flatnonzero(np.any(self._at_nodes <= 0, axis=(1, 2, 3)))

    def for_tx(self, i: int) -> np.ndarray:
        """(K, L, R) amplitude of TX ``i`` (row of ``tx_m``) at its chirps."""
        if self._nodes is None:
            return _path_gain(self._scatterers, self._tx_m[i:i + 1], self._rx_m, self._times[i],
                              config=self._config, budget=self._budget)[:, 0]
        weights = _interpolation_matrix(self._times[i], self._nodes)
        out = np.einsum("lq,kqr->klr", weights, self._at_nodes[:, i])
        if len(self._literal):
            some = self._scatterers.select(self._literal)
            out[self._literal] = _path_gain(
                some, self._tx_m[i:i + 1], self._rx_m, self._times[i], config=self._config,
                budget=self._budget)[:, 0]
        return out


def _motion_groups(scatterers: ScattererSet) -> list[np.ndarray]:
    """Indices of the scatterers sharing each distinct motion (rigid movers: one velocity
    and one sway, :attr:`ScattererSet.motions`)."""
    _, group_of = np.unique(scatterers.motions, axis=0, return_inverse=True)
    group_of = np.asarray(group_of).ravel()
    return [np.flatnonzero(group_of == g) for g in range(int(group_of.max()) + 1)]


def _moving_chirps(
    scatterers: ScattererSet, array: AntennaArray, *, config: RadarConfig,
    budget: LinkBudget, gain: np.ndarray, delay: np.ndarray, frame_start_s: float,
    slots: np.ndarray, first_loop: int = 0,
) -> np.ndarray:
    """Per-chirp samples (n_loops - first_loop, n_tx, n_rx, n_samples) of moving
    scatterers, for loops ``first_loop`` .. ``n_loops - 1``.

    Notes
    -----
    The per-chirp model of :func:`simulate_frames`: for TX i, loop l, RX r and scatterer k
    at its position p_k(t_il) (uniform motion plus sway) at the chirp's ADC start t_il,
    with the exact bistatic delay tau and its rate tau',

        s[l, r, n] = sum_k A exp(j (omega n + beta n^2)),  A = a_k G(R_t, R_r, gains)
        H(omega) g_ir exp(j 2 pi (f0 tau - S tau^2 / 2)), omega = 2 pi (S tau + f0 tau')
        / fs, beta = 2 pi S tau' / fs^2,

    every quantity per (k, l, r). It is computed as follows, equal to that sum to
    < 1e-6 of each tone (tests/test_sim_radar_moving.py compares them):

    - tau and tau' exactly from :class:`_PathMotion` (one square root per path of a
      uniform mover, the placed position of a swaying one);
    - the radar-equation amplitude G from a Chebyshev interpolant in time
      (:class:`_SmoothPathGain`, < 1e-9), the IF response H exactly where it is not 1;
    - scatterers sharing one motion (a rigid body with its ground-bounce entries, a
      limb) form a group whose rows (l, r) share most of the beat frequency and drift:
      with s_g = the midrange of omega over the group and b_g the mean of beta per row,
      s = exp(j (s_g n + b_g n^2)) sum_k A exp(j ((omega - s_g) n + (beta - b_g) n^2)),
      an identity; what is left of omega - s_g varies over a scatterer's rows only by
      the group's angular spread and its change over the frame (the rows' common range
      migration is gone), so :func:`_sum_tones` (with the per-tone drift beta - b_g)
      needs one sample block and 1-4 series orders for the suite's movers, instead of
      many blocks while omega itself migrates by ~1.5 bins over a frame; and the
      group's reference frequencies then lie in a narrow band (the body's range extent),
      where :func:`_sum_tones` uses its low-rank product (rank 4-5 for the stop sign's
      1,773 scatterers, 24 for a car's 682). Groups of fewer than
      ``_MIN_FACTORED_GROUP`` scatterers are summed together directly (:func:`_sum_tones`
      with per-tone drift, as many blocks and orders as they need).
    """
    n_tx, n_rx, n_samples = array.n_tx, array.n_rx, config.n_samples
    loops = np.arange(first_loop, config.n_loops)
    n_loops = len(loops)
    out = np.zeros((n_loops, n_tx, n_rx, n_samples), np.complex64)
    if n_loops == 0 or len(scatterers) == 0:
        return out
    active = np.flatnonzero(slots >= 0)
    chirp_times = (frame_start_s + config.adc_start_time_s
                   + (loops[None, :] * config.n_chirps_per_loop + slots[active, None])
                   * config.chirp_period_s)
    tx_paths = _PathMotion(scatterers, array.tx_positions_m)
    rx_paths = _PathMotion(scatterers, array.rx_positions_m)
    path_gain = _SmoothPathGain(scatterers, array.tx_positions_m[active],
                                array.rx_positions_m, chirp_times, config=config,
                                budget=budget)
    weight = counts_per_sqrt_watt(config.rx_gain_db, budget) * scatterers.sqrt_rcs_m
    groups = _motion_groups(scatterers)
    few = np.concatenate([g for g in groups if len(g) < _MIN_FACTORED_GROUP] + [[]]).astype(int)
    groups = [g for g in groups if len(g) >= _MIN_FACTORED_GROUP]
    slope, f0, fs = config.slope_hz_per_s, config.adc_start_freq_hz, config.sample_rate_hz
    n = np.arange(n_samples, dtype=float)
    for i, tx in enumerate(active):
        range_tx, rate_tx = tx_paths.at(chirp_times[i], [tx])
        range_rx, rate_rx = rx_paths.at(chirp_times[i])
        tau = (range_tx + range_rx) / SPEED_OF_LIGHT_M_PER_S + delay[tx][None, None, :]
        tau_rate = (rate_tx + rate_rx) / SPEED_OF_LIGHT_M_PER_S
        omega = (2.0 * np.pi / fs) * (slope * tau + f0 * tau_rate)
        beta = (2.0 * np.pi * slope / fs**2) * tau_rate
        amplitude = _unit_phasor(2.0 * np.pi * (f0 * tau - 0.5 * slope * tau**2))
        amplitude *= path_gain.for_tx(i) * if_filter_gain(omega * (fs / (2.0 * np.pi)),
                                                       sample_rate_hz=fs)
        amplitude *= weight[:, None, None] * gain[tx][None, None, :]
        if len(few):  # the small groups together, without the row factoring
            k = len(few)
            rows = _sum_tones(amplitude[few].reshape(k, -1), omega[few].reshape(k, -1),
                              n_samples, beta[few].reshape(k, -1), max_chunk=_MOVING_CHUNK)
            out[:, tx] += rows.reshape(n_loops, n_rx, n_samples)
        for members in groups:
            k = len(members)
            pick = slice(None) if k == len(scatterers) else members  # one group: views
            om = omega[pick].reshape(k, -1)
            be = beta[pick].reshape(k, -1)
            row_omega = 0.5 * (om.max(axis=0) + om.min(axis=0))
            row_beta = be.mean(axis=0)
            rows = _sum_tones(amplitude[pick].reshape(k, -1), om - row_omega[None],
                              n_samples, be - row_beta[None], max_chunk=_MOVING_CHUNK)
            rows *= _unit_phasor(row_omega[:, None] * n + row_beta[:, None] * n**2)
            out[:, tx] += rows.reshape(n_loops, n_rx, n_samples)
    return out


def _add_noise(
    cube: np.ndarray, rng: np.random.Generator, std_counts: float, *,
    frames: tuple[int, ...] | None = None, n_frames: int | None = None,
) -> None:
    """Add circular complex Gaussian noise with E|n|^2 = std_counts^2, in place.

    ``cube`` holds frames ``frames`` (default: all) of an ``n_frames``-frame capture.
    Each frame of the capture has its own stream: frame f draws from the f-th of
    ``n_frames`` generators spawned from ``rng`` (:meth:`numpy.random.Generator.spawn`,
    independent streams of one SeedSequence), in blocks of 2^22 samples over its
    flattened frame (block (size, 2): I then Q of each sample in turn, float32
    standard normals times std / sqrt(2)). Only the kept frames are drawn, and a kept
    frame gets the same noise whichever other frames are kept.

    Notes
    -----
    Equivalent to ``flat += noise[:, 0] + 1j * noise[:, 1]`` per block (the literal
    form), but the (size, 2) block is added to the float32 view of the samples:
    complex addition is component-wise, so the sums are the same float32 values,
    without building a complex temporary.
    """
    frames = tuple(range(cube.shape[0])) if frames is None else tuple(frames)
    n_frames = len(frames) if n_frames is None else int(n_frames)
    if any(not 0 <= f < n_frames for f in frames):
        raise ValueError(f"frames must lie in 0..{n_frames - 1}, got {frames}")
    rail = np.float32(std_counts / np.sqrt(2.0))
    frame_size = cube[0].size
    parts = cube.reshape(len(frames), frame_size).view(np.float32).reshape(
        len(frames), frame_size, 2)
    streams = rng.spawn(n_frames)
    block = 1 << 22
    for position, frame in enumerate(frames):
        stream = streams[frame]
        for start in range(0, frame_size, block):
            size = min(block, frame_size - start)
            noise = stream.standard_normal((size, 2), dtype=np.float32)
            noise *= rail
            parts[position, start:start + size] += noise


# --- scene level -----------------------------------------------------------------------


OCCLUSION_LOSS_DB_BY_LABEL = {"cart": 8.0, "tree": 15.0, "fence": 10.0}
"""Two-way power loss (dB) through partly transparent occluders, by label; any other
surface uses ``occlusion_loss_db``. A shopping cart's wire basket (wires of a few mm at
2-5 cm pitch, several wavelengths) passes most of a 77 GHz wave: ~4 dB per pass; wire
mesh fences ~5 dB per pass; a tree crown ~7 dB per pass (foliage ~1-2 dB/m at W band,
Schwering et al., IEEE TAP 1988). Solid bodies (cars, walls, people) block all but the
diffracted field, 20 dB (knife-edge diffraction a few Fresnel zones into the shadow)."""


def radar_occlusion_factor(
    scene: object,
    positions_m: np.ndarray,
    *,
    array: AntennaArray,
    occlusion_loss_db: float = 20.0,
    tolerance_m: float = 0.03,
) -> np.ndarray:
    """Amplitude factor (N,) per scatterer: 1 in line of sight, less behind a surface.

    A ray is cast from the TX-array centre and from the RX-array centre to each
    scatterer over every object's primitives; a leg that hits a surface more than
    ``tolerance_m`` before the scatterer loses half the two-way loss of what it hit
    (``OCCLUSION_LOSS_DB_BY_LABEL``, else ``occlusion_loss_db``), so a scatterer hidden
    on both legs is that loss down in power. Hidden scatterers are attenuated, not
    deleted: mmWaves diffract around edges and pass thin mesh/foliage (paper Sec. 6.1
    relies on the residual return of partly occluded objects).
    """
    from .geometry import cast_rays

    positions_m = np.asarray(positions_m, float).reshape(-1, 3)
    primitives = [tuple(obj.primitives) for obj in scene.objects]
    factor = np.ones(len(positions_m))
    if not len(positions_m) or not any(primitives):
        return factor
    leg_loss_db = np.array([
        OCCLUSION_LOSS_DB_BY_LABEL.get(obj.label, occlusion_loss_db) / 2.0
        for obj in scene.objects
    ])
    for origin in (array.tx_positions_m.mean(axis=0), array.rx_positions_m.mean(axis=0)):
        offset = positions_m - origin
        distance = np.linalg.norm(offset, axis=1)
        directions = offset / np.maximum(distance, 1e-9)[:, None]
        t_m, hit = cast_rays(primitives, origin, directions)
        blocked = (t_m < distance - tolerance_m) & (hit >= 0)
        factor[blocked] *= 10.0 ** (-leg_loss_db[hit[blocked]] / 20.0)
    return factor


def scene_scatterers(scene: object) -> ScattererSet:
    """All objects' scatterers of ``scene`` (moving with their object's velocity)."""
    sets = []
    for obj in scene.objects:
        if obj.scatterers is None or not len(obj.scatterers):
            continue
        sets.append(obj.scatterers)
    return concat_scatterers(sets)


def simulate_scene(
    scene: object,
    *,
    config: RadarConfig,
    array: AntennaArray | None = None,
    n_frames: int = 2,
    seed: int = 0,
    budget: LinkBudget = DEFAULT_LINK_BUDGET,
    mismatch: ChannelMismatch | None = None,
    occlusion_loss_db: float = 20.0,
    noise: bool = True,
    quantize: bool = True,
    empty_leading_loops: tuple[int, ...] | None = None,
    keep_frames: tuple[int, ...] | None = None,
) -> np.ndarray:
    """Radar cubes of a :class:`metamoran.sim.scene.Scene` (frames, loops, tx, rx, samples).

    Parameters
    ----------
    scene : Scene
        Objects with ``scatterers`` (ScattererSet) and ``primitives`` (for occlusion).
    config, array, n_frames, budget, mismatch, noise, quantize, empty_leading_loops
    keep_frames
        As in :func:`simulate_frames`.
    seed : int
        Seed of the thermal noise.
    occlusion_loss_db : float
        Two-way power loss of a scatterer hidden behind another surface
        (:func:`radar_occlusion_factor`).

    Returns
    -------
    ndarray of complex64
        ADC counts, TX-id order.
    """
    array = array if array is not None else mmwcas_array()
    scatterers = scene_scatterers(scene)
    scatterers = scatterers.select(np.abs(scatterers.sqrt_rcs_m) > 0)
    if occlusion_loss_db > 0 and len(scatterers):
        scatterers = scatterers.scaled(radar_occlusion_factor(
            scene, scatterers.positions_m, array=array, occlusion_loss_db=occlusion_loss_db
        ))
    return simulate_frames(
        scatterers, config=config, array=array, n_frames=n_frames,
        rng=np.random.default_rng([seed, 0x5EED]), budget=budget, mismatch=mismatch,
        noise=noise, quantize=quantize, empty_leading_loops=empty_leading_loops,
        keep_frames=keep_frames,
    )
