"""Per-chirp samples of moving scatterers (``_moving_chirps``).

Exact distances and range rates of uniformly moving and swaying scatterers
(``_PathMotion``), the radar-equation amplitude interpolated in time over a frame
(``_SmoothPathGain``), the rigid groups that share one motion (``_motion_groups``) and
the per-group row factoring that keeps the tone sums short.
"""

from __future__ import annotations

import numpy as np

from ...constants import SPEED_OF_LIGHT_M_PER_S
from ...radar.array import AntennaArray
from ...radar.config import RadarConfig
from ..link_budget import LinkBudget, counts_per_sqrt_watt
from ..scatterers import ScattererSet
from .paths import _path_amplitude_sqrt_w, _path_geometry
from .receiver import _if_filter_gain_outside_passband
from .tones import _sum_tones, _unit_phasor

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
        # sqrt(q0 + t (2 q1 + q2 t)) and (q1 + q2 t) / distance, each operation in the
        # same order but written into the (K, L, A) result (+ and * commute exactly)
        q2t = q2 * t
        uniform_distance = 2.0 * q1 + q2t
        uniform_distance *= t
        uniform_distance += q0
        np.sqrt(uniform_distance, out=uniform_distance)
        uniform_rate = q1 + q2t
        uniform_rate /= uniform_distance
        if not len(self._swaying):
            return uniform_distance, uniform_rate
        shape = (len(self._uniform) + len(self._swaying),) + uniform_distance.shape[1:]
        distance, rate = np.empty(shape), np.empty(shape)
        distance[self._uniform] = uniform_distance
        rate[self._uniform] = uniform_rate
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
        # the same float64 operations in the same order as
        #   tau = (range_tx + range_rx) / c + delay, tau' = (rate_tx + rate_rx) / c,
        #   omega = (2 pi / fs) (S tau + f0 tau'), beta = (2 pi S / fs^2) tau',
        #   phase = 2 pi (f0 tau - S tau^2 / 2),
        # written in place into the (K, L, R) arrays at() returned (fresh ones; + and *
        # commute exactly), instead of a new array per operation
        tau = np.add(range_rx, range_tx, out=range_rx)
        tau /= SPEED_OF_LIGHT_M_PER_S
        tau += delay[tx][None, None, :]
        tau_rate = np.add(rate_rx, rate_tx, out=rate_rx)
        tau_rate /= SPEED_OF_LIGHT_M_PER_S
        omega = slope * tau
        omega += f0 * tau_rate
        omega *= 2.0 * np.pi / fs
        beta = tau_rate
        beta *= 2.0 * np.pi * slope / fs**2  # tau' is not used after this
        phase = tau**2
        phase *= 0.5 * slope
        phase = np.subtract(f0 * tau, phase, out=phase)
        phase *= 2.0 * np.pi
        amplitude = _unit_phasor(phase)
        del phase
        smooth = path_gain.for_tx(i)
        passband = _if_filter_gain_outside_passband(omega * (fs / (2.0 * np.pi)),
                                                    sample_rate_hz=fs)
        if passband is not None:  # None: a gain of exactly 1, smooth * 1 is smooth
            smooth = smooth * passband
        amplitude *= smooth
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

