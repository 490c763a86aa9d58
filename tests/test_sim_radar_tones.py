"""The tone synthesis ``_sum_tones`` against the literal sum written out, path by path.

Literal: s[c, n] = sum_k a[k, c] exp(j (omega[k, c] n + beta[k, c] n^2)) in complex128
with one ``np.exp`` per tone and sample. Every path must agree with it to 1e-6 of
sum_k |a[k, c]| on every sample (``_TAYLOR_TOLERANCE``): the static finufft path, the
drifting path's direct matrix product and its low-rank (Chebyshev-interpolated) form.
"""

from __future__ import annotations

import numpy as np
import pytest

from metamoran.sim.radar_signal import tones
from metamoran.sim.radar_signal.tones import (
    _TAYLOR_TOLERANCE,
    _chebyshev_lagrange,
    _interpolation_rank,
    _sum_tones,
)


def _literal(amplitude, omega, n_samples, chirp_rate=None):
    """(C, N) complex128 literal sum and (C,) sum of the tone magnitudes."""
    n = np.arange(n_samples)
    phase = omega[:, :, None] * n
    if chirp_rate is not None:
        beta = np.asarray(chirp_rate, float)
        beta = beta[:, None] if beta.ndim == 1 else beta
        phase = phase + beta[:, :, None] * n**2
    total = np.einsum("kc,kcn->cn", amplitude, np.exp(1j * phase))
    return total, np.abs(amplitude).sum(axis=0)


def _worst_error(got, amplitude, omega, n_samples, chirp_rate=None):
    literal, magnitude = _literal(amplitude, omega, n_samples, chirp_rate)
    assert got.shape == literal.shape and got.dtype == np.complex64
    return float((np.abs(got - literal).max(axis=1) / magnitude).max())


def _tones(rng, n_tones, n_channels):
    return (rng.normal(size=(n_tones, n_channels))
            + 1j * rng.normal(size=(n_tones, n_channels)))


def _spy(monkeypatch, name):
    """Count the calls of the tone-sum helper ``name`` (and remember its inputs)."""
    calls = []
    original = getattr(tones, name)

    def counted(*args, **kwargs):
        calls.append(args)
        return original(*args, **kwargs)

    monkeypatch.setattr(tones, name, counted)
    return calls


def test_static_wideband_many_channels_at_the_depth_scene_spread():
    """The depth-los car's static call: omega over the whole band and beyond (aliased
    tones past fs), up to 0.023 rad/sample between one scatterer's channels."""
    rng = np.random.default_rng(11)
    n_tones, n_channels, n_samples = 400, 96, 512
    centre = rng.uniform(-1.0, 14.0, n_tones)
    spread = rng.uniform(0.0, 0.0234, n_tones)
    omega = centre[:, None] + spread[:, None] * rng.uniform(-0.5, 0.5, (n_tones, n_channels))
    amplitude = _tones(rng, n_tones, n_channels) * 10.0 ** rng.uniform(-2, 2, (n_tones, 1))
    got = _sum_tones(amplitude, omega, n_samples)
    assert _worst_error(got, amplitude, omega, n_samples) < _TAYLOR_TOLERANCE


def test_static_odd_sample_count_and_tones_on_and_near_plus_minus_pi():
    rng = np.random.default_rng(12)
    omega = np.array([np.pi, -np.pi, np.pi - 1e-9, -np.pi + 1e-9, 3 * np.pi, 0.0,
                      2 * np.pi - 1e-12, -7.0])[:, None] + rng.normal(0, 1e-3, (8, 5))
    amplitude = _tones(rng, 8, 5)
    for n_samples in (1, 2, 257):
        got = _sum_tones(amplitude, omega, n_samples)
        assert _worst_error(got, amplitude, omega, n_samples) < _TAYLOR_TOLERANCE


def test_one_scatterer_and_no_scatterer_on_both_paths():
    rng = np.random.default_rng(13)
    amplitude = _tones(rng, 1, 7)
    omega = np.full((1, 7), np.pi - 1e-7) + rng.normal(0, 1e-6, (1, 7))
    beta = rng.normal(0, 1e-7, (1, 7))
    assert _worst_error(_sum_tones(amplitude, omega, 300), amplitude, omega, 300) < 1e-6
    got = _sum_tones(amplitude, omega, 300, beta)
    assert _worst_error(got, amplitude, omega, 300, beta) < _TAYLOR_TOLERANCE
    for chirp_rate in (None, np.zeros((0, 7))):
        empty = _sum_tones(np.zeros((0, 7), complex), np.zeros((0, 7)), 300, chirp_rate)
        assert empty.shape == (7, 300) and empty.dtype == np.complex64 and not empty.any()


def test_narrowband_drifting_chunk_takes_the_low_rank_path_with_rank_below_k(monkeypatch):
    """A rigid mover after the group factoring (the long-range car): 600 scatterers'
    reference frequencies within +-0.04 rad/sample, rows differing by < 1e-4, per-tone
    drift ~1e-7 rad/sample^2; also one near +pi. A few strong tones dominate the
    magnitudes (log-uniform over 40 dB), so an interpolation error of one of them is not
    averaged away by many others."""
    calls = _spy(monkeypatch, "_chebyshev_lagrange")
    rng = np.random.default_rng(14)
    n_tones, n_rows, n_samples = 600, 48, 512
    for band_centre in (0.0, np.pi - 0.05):
        calls.clear()
        reference = band_centre + rng.uniform(-0.04, 0.04, n_tones)
        omega = reference[:, None] + rng.uniform(-3e-5, 3e-5, (n_tones, n_rows))
        beta = rng.normal(0, 1e-7, (n_tones, 1)) + rng.normal(0, 1e-9, (n_tones, n_rows))
        strength = 10.0 ** rng.uniform(-4, 0, (n_tones, 1))
        amplitude = _tones(rng, n_tones, n_rows) * strength
        got = _sum_tones(amplitude, omega, n_samples, beta, max_chunk=1024)
        ranks = [len(nodes) for _, nodes in calls]
        assert ranks and max(ranks) < n_tones
        assert _worst_error(got, amplitude, omega, n_samples, beta) < _TAYLOR_TOLERANCE


def test_wideband_drifting_tones_take_the_direct_product(monkeypatch):
    """Unfactored small groups (a walker's limbs): references over the whole band, so
    the low-rank form would need more nodes than there are tones."""
    calls = _spy(monkeypatch, "_chebyshev_lagrange")
    rng = np.random.default_rng(15)
    n_tones, n_rows, n_samples = 40, 64, 512
    omega = rng.uniform(0, 3, n_tones)[:, None] + rng.normal(0, 2e-3, (n_tones, n_rows))
    beta = rng.normal(0, 3e-7, (n_tones, n_rows))
    amplitude = _tones(rng, n_tones, n_rows)
    got = _sum_tones(amplitude, omega, n_samples, beta, max_chunk=16)
    assert not calls
    assert _worst_error(got, amplitude, omega, n_samples, beta) < _TAYLOR_TOLERANCE


def test_per_scatterer_chirp_rate_is_the_same_as_repeating_it_per_tone():
    rng = np.random.default_rng(16)
    omega = rng.uniform(0, 3, 30)[:, None] + rng.normal(0, 0.01, (30, 16))
    beta = rng.normal(0, 5e-7, 30)
    amplitude = _tones(rng, 30, 16)
    got = _sum_tones(amplitude, omega, 256, beta)
    assert _worst_error(got, amplitude, omega, 256, beta) < _TAYLOR_TOLERANCE
    np.testing.assert_array_equal(got, _sum_tones(amplitude, omega, 256,
                                                  np.repeat(beta[:, None], 16, axis=1)))


@pytest.mark.parametrize("theta", [0.05, 0.8, 5.0, 12.0])
def test_chebyshev_interpolation_of_a_tone_stays_within_the_stated_bound(theta):
    """exp(j theta t), |t| <= 1, from its values at r Chebyshev points: the error at
    2001 points is below sqrt(2) 2 (theta/2)^r / r!, the bound the rank is chosen by."""
    tolerance = 1e-7
    rank = _interpolation_rank(theta, tolerance=tolerance)
    nodes = np.cos(np.pi * (2.0 * np.arange(rank) + 1.0) / (2.0 * rank))
    t = np.concatenate([np.linspace(-1, 1, 2001), nodes[:2]])
    interpolated = _chebyshev_lagrange(t, nodes) @ np.exp(1j * theta * nodes)
    error = np.abs(interpolated - np.exp(1j * theta * t)).max()
    bound = np.sqrt(2.0) * 2.0 * (theta / 2.0) ** rank / np.prod(np.arange(1.0, rank + 1))
    assert bound <= tolerance
    assert error <= max(bound, 1e-14)
    if rank > 1:  # one node fewer would not do
        fewer = np.cos(np.pi * (2.0 * np.arange(rank - 1) + 1.0) / (2.0 * (rank - 1)))
        coarse = _chebyshev_lagrange(t, fewer) @ np.exp(1j * theta * fewer)
        assert np.abs(coarse - np.exp(1j * theta * t)).max() > 0.01 * tolerance


def test_bad_inputs_raise_value_error():
    amplitude, omega = np.ones((3, 4), complex), np.zeros((3, 4))
    with pytest.raises(ValueError, match="one shape"):
        _sum_tones(amplitude, np.zeros((3, 5)), 10)
    with pytest.raises(ValueError, match="n_samples"):
        _sum_tones(amplitude, omega, 0)
    with pytest.raises(ValueError, match="finite"):
        _sum_tones(amplitude, np.full((3, 4), np.nan), 10)
    with pytest.raises(ValueError, match="chirp_rate"):
        _sum_tones(amplitude, omega, 10, np.zeros(4))
    with pytest.raises(ValueError, match="max_chunk"):
        _sum_tones(amplitude, omega, 10, np.zeros(3), max_chunk=0)
