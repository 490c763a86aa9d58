"""The moving-scatterer synthesis against the literal per-chirp model it implements.

:func:`metamoran.sim.radar_signal.simulate_frames` computes moving scatterers with
exact path geometry per chirp, an interpolated radar-equation amplitude and a Taylor
sum factored per rigid group (see ``_moving_chirps``). Here every tone is written out
as a direct complex exponential of the TX -> scatterer -> RX geometry at each chirp's
ADC start (REFERENCE.md §1 IF convention, the model of ``simulate_frames``' Notes),
and the two must agree to 1e-6 of the summed tone amplitudes on every sample.
"""

from __future__ import annotations

import numpy as np
import pytest

from metamoran.constants import SPEED_OF_LIGHT_M_PER_S
from metamoran.radar.array import mmwcas_array
from metamoran.radar.config import PRESETS
from metamoran.sim.link_budget import (
    DEFAULT_LINK_BUDGET,
    counts_per_sqrt_watt,
    element_gain_linear,
    radar_equation_amplitude_sqrt_w,
)
from metamoran.sim.radar_signal import if_filter_gain, random_channel_mismatch, simulate_frames
from metamoran.sim.radar_signal.frames import _slot_of_tx
from metamoran.sim.radar_signal.moving import _MIN_FACTORED_GROUP, _MOVING_CHUNK, _SmoothPathGain
from metamoran.sim.scatterers import ScattererSet, concat_scatterers

ARRAY = mmwcas_array()
TOLERANCE = 1e-6
"""Largest |fast - literal| per sample, relative to the sum of the tones' magnitudes."""


def _literal_chirps(scatterers, config, tx, loop, *, frame=0, mismatch=None):
    """The moving model written out: (n_rx, n_samples) complex128 and sum_k |A_k| (n_rx,).

    Per RX and scatterer: position and velocity at the chirp's ADC start
    (:meth:`ScattererSet.positions_at`, checked against the formula in
    ``test_swaying_limbs_match_the_literal_model_in_every_frame``), exact bistatic delay tau and
    its rate, amplitude from the radar equation with element gains and the IF response
    at the beat frequency, s = A exp(j (2 pi (f0 tau - S tau^2 / 2) + omega n + beta n^2)),
    omega = 2 pi (S tau + f0 dtau/dt) / fs, beta = 2 pi S (dtau/dt) / fs^2.
    """
    slot = _slot_of_tx(config, ARRAY.n_tx)[tx]
    t0 = (frame * config.frame_period_s + config.adc_start_time_s
          + (loop * config.n_chirps_per_loop + slot) * config.chirp_period_s)
    f0, slope, fs = config.adc_start_freq_hz, config.slope_hz_per_s, config.sample_rate_hz
    n = np.arange(config.n_samples)
    total = np.zeros((ARRAY.n_rx, config.n_samples), complex)
    magnitude = np.zeros(ARRAY.n_rx)
    gain = np.ones((ARRAY.n_tx, ARRAY.n_rx)) if mismatch is None else mismatch.gain
    delay = np.zeros((ARRAY.n_tx, ARRAY.n_rx)) if mismatch is None else mismatch.delay_s
    at_chirp = zip(scatterers.positions_at([t0])[:, 0], scatterers.velocities_at([t0])[:, 0],
                   scatterers.sqrt_rcs_m, strict=True)
    for p0, v, a in at_chirp:
        for rx in range(ARRAY.n_rx):
            to_tx, to_rx = p0 - ARRAY.tx_positions_m[tx], p0 - ARRAY.rx_positions_m[rx]
            r_t, r_r = np.linalg.norm(to_tx), np.linalg.norm(to_rx)
            tau = (r_t + r_r) / SPEED_OF_LIGHT_M_PER_S + delay[tx, rx]
            tau_rate = (v @ to_tx / r_t + v @ to_rx / r_r) / SPEED_OF_LIGHT_M_PER_S
            omega = 2 * np.pi * (slope * tau + f0 * tau_rate) / fs
            beta = 2 * np.pi * slope * tau_rate / fs**2
            amp = (counts_per_sqrt_watt(config.rx_gain_db) * a * gain[tx, rx]
                   * radar_equation_amplitude_sqrt_w(
                       wavelength_m=config.wavelength_m, range_tx_m=r_t, range_rx_m=r_r,
                       gain_tx=element_gain_linear(to_tx / r_t),
                       gain_rx=element_gain_linear(to_rx / r_r))
                   * if_filter_gain(omega * fs / (2 * np.pi), sample_rate_hz=fs))
            phase = 2 * np.pi * (f0 * tau - 0.5 * slope * tau**2)
            total[rx] += amp * np.exp(1j * (phase + omega * n + beta * n**2))
            magnitude[rx] += abs(amp)
    return total, magnitude


def _rigid_body(centre_m, velocity_mps, *, n=12, size_m=2.0, seed=0):
    rng = np.random.default_rng(seed)
    positions = centre_m + rng.uniform(-0.5, 0.5, (n, 3)) * size_m * np.array([1, 1, 0.5])
    amplitude = rng.uniform(0.2, 1.5, n) * np.exp(2j * np.pi * rng.uniform(size=n))
    return ScattererSet(positions, amplitude, np.repeat(np.asarray(velocity_mps)[None], n, 0))


def _assert_matches_literal(scatterers, config, checks, **options):
    cube = simulate_frames(scatterers, config=config, array=ARRAY, noise=False,
                           quantize=False, **options)
    worst = 0.0
    for frame, tx, loop in checks:
        literal, magnitude = _literal_chirps(scatterers, config, tx, loop, frame=frame,
                                             mismatch=options.get("mismatch"))
        error = np.abs(cube[frame, loop, tx] - literal).max(axis=1) / magnitude
        worst = max(worst, float(error.max()))
    assert worst < TOLERANCE, worst
    return cube


CHECKS = [(0, 11, 0), (0, 0, 0), (0, 6, 31), (1, 3, 63), (1, 11, 40)]


def test_rigid_mover_with_tangential_motion_matches_the_literal_model():
    config = PRESETS["range-60m"]
    # a 4 m body at 40 m moving at 30 m/s, 50 deg off the line of sight
    heading = np.deg2rad(50.0)
    car = _rigid_body(np.array([5.0, 40.0, -0.5]),
                      30.0 * np.array([np.sin(heading), -np.cos(heading), 0.0]),
                      size_m=4.0, n=16)
    _assert_matches_literal(car, config, CHECKS, n_frames=2)


def test_several_velocity_groups_and_channel_mismatch_match_the_literal_model():
    config = PRESETS["range-60m"]
    # torso and car are summed with their own row factoring, arm and leg (fewer than
    # _MIN_FACTORED_GROUP scatterers) directly
    torso = _rigid_body(np.array([-3.0, 25.0, 0.0]), [0.8, -1.2, 0.0], size_m=0.5, seed=1)
    arm = _rigid_body(np.array([-3.2, 25.0, 0.2]), [1.5, -2.4, 0.3], size_m=0.3, n=4, seed=2)
    leg = _rigid_body(np.array([-2.9, 25.1, -0.6]), [0.1, 0.5, -0.2], size_m=0.3, n=5,
                      seed=3)
    car = _rigid_body(np.array([8.0, 45.0, -0.5]), [-4.0, -20.0, 0.0], size_m=4.0, seed=4)
    assert len(arm) < _MIN_FACTORED_GROUP <= len(torso)
    scatterers = concat_scatterers([torso, arm, leg, car])
    mismatch = random_channel_mismatch(np.random.default_rng(9))
    _assert_matches_literal(scatterers, config, CHECKS, n_frames=2, mismatch=mismatch)


def test_swaying_limbs_match_the_literal_model_in_every_frame():
    config = PRESETS["range-320m"]
    # a walker's parts at 150 m: torso uniform, two legs and an arm swinging at the gait
    # rate (several orders of the Taylor sum: their Doppler moves through the frame)
    velocity = np.array([0.6, -1.3, 0.0])
    rate = 2 * np.pi * 0.95
    torso = _rigid_body(np.array([10.0, 150.0, 0.2]), velocity, size_m=0.4, seed=6)
    legs = [_rigid_body(np.array([10.0 + dx, 150.0, -0.6]), velocity, size_m=0.2, n=n,
                        seed=7 + k).with_sway(c * velocity / rate, rate_rad_per_s=rate,
                                              phase_rad=phase)
            for k, (dx, n, c, phase) in enumerate([(-0.1, 9, 0.8, 0.3), (0.1, 3, -0.8, 0.3),
                                                    (0.25, 4, 0.5, 2.0)])]
    assert len(legs[0]) >= _MIN_FACTORED_GROUP > len(legs[1])
    walker = concat_scatterers([torso, *legs])
    checks = [(0, 0, 0), (0, 7, 63), (2, 11, 20), (3, 4, 41)]
    _assert_matches_literal(walker, config, checks, n_frames=4)
    # the literal placement is the sway written out: p + v t + a (sin(W t + phi) - sin phi)
    t = np.array([0.0, 0.13, 0.37])
    a = 0.8 * velocity / rate
    expected = (legs[0].positions_m[0] + velocity * t[:, None]
                + a * (np.sin(rate * t + 0.3) - np.sin(0.3))[:, None])
    np.testing.assert_allclose(legs[0].positions_at(t)[0], expected, atol=1e-12)
    step = 1e-6
    numeric = (legs[0].positions_at(t + step) - legs[0].positions_at(t - step)) / (2 * step)
    np.testing.assert_allclose(legs[0].velocities_at(t), numeric, atol=1e-6)


def test_mover_near_maximum_range_matches_the_literal_model_across_the_if_edge():
    config = PRESETS["range-60m"]
    # receding at 25 m/s from 0.9 max range: its beat frequency crosses 0.9 fs in the frame
    edge_m = 0.9 * config.max_range_m
    body = _rigid_body(np.array([1.0, edge_m - 0.3, 0.0]), [0.0, 25.0, 0.0], size_m=1.5,
                       n=10, seed=5)
    cube = _assert_matches_literal(body, config, CHECKS, n_frames=2)
    # and the IF response does act on it: far loops are weaker than the first
    assert np.abs(cube[1, 63, 11]).max() < np.abs(cube[0, 0, 11]).max()


def test_the_interpolated_path_gain_equals_the_per_chirp_radar_equation():
    config = PRESETS["range-60m"]
    body = _rigid_body(np.array([-6.0, 12.0, 0.5]), [9.0, -25.0, 1.0], size_m=3.0, n=20)
    # and one passing behind the board during the frame (gain 0 there: the pattern's kink
    # is not interpolated, that scatterer is evaluated per chirp)
    crossing = ScattererSet(np.array([[0.5, 0.3, 0.0]]), np.array([1.0 + 0j]),
                            np.array([[0.0, -20.0, 0.0]]))
    body = concat_scatterers([body, crossing])
    slots = _slot_of_tx(config, ARRAY.n_tx)
    times = (config.adc_start_time_s + (np.arange(config.n_loops)[None, :]
             * config.n_chirps_per_loop + slots[:, None]) * config.chirp_period_s)
    gains = _SmoothPathGain(body, ARRAY.tx_positions_m, ARRAY.rx_positions_m, times,
                            config=config, budget=DEFAULT_LINK_BUDGET)
    got = np.stack([gains.for_tx(i) for i in range(ARRAY.n_tx)], axis=1)  # (K, T, L, R)
    for tx in (0, 7, 11):
        for loop in (0, 17, 63):
            p = body.positions_m + body.velocities_mps * times[tx, loop]
            to_tx = p - ARRAY.tx_positions_m[tx]
            to_rx = p[:, None] - ARRAY.rx_positions_m[None]
            r_t, r_r = np.linalg.norm(to_tx, axis=-1), np.linalg.norm(to_rx, axis=-1)
            literal = radar_equation_amplitude_sqrt_w(
                wavelength_m=config.wavelength_m, range_tx_m=r_t[:, None], range_rx_m=r_r,
                gain_tx=element_gain_linear(to_tx / r_t[:, None])[:, None],
                gain_rx=element_gain_linear(to_rx / r_r[..., None]))
            np.testing.assert_allclose(got[:, tx, loop], literal, rtol=1e-9, atol=0)
    assert got[-1, 0, 0, 0] > 0 and np.all(got[-1, :, -1] == 0)  # in front, then behind


def test_many_scatterers_in_several_chunks_match_the_literal_model():
    config = PRESETS["range-60m"].with_(n_loops=4)
    sign = _rigid_body(np.array([2.0, 30.0, 1.0]), [0.0, -15.0, 0.0], size_m=1.0,
                       n=_MOVING_CHUNK + 40, seed=6)
    _assert_matches_literal(sign, config, [(0, 11, 0), (0, 5, 3)], n_frames=1)


def test_moving_synthesis_rejects_nothing_it_needs_and_handles_an_empty_set():
    config = PRESETS["range-60m"].with_(n_loops=4)
    empty = ScattererSet(np.zeros((0, 3)), np.zeros(0, complex))
    cube = simulate_frames(empty, config=config, array=ARRAY, n_frames=1, noise=False,
                           quantize=False)
    assert not np.any(cube)
    with pytest.raises(ValueError):
        simulate_frames(empty, config=config, array=ARRAY, n_frames=0)


def test_if_filter_gain_is_the_raised_cosine_written_out():
    from metamoran.radar.config import IF_PASSBAND_FRACTION
    from metamoran.sim.radar_signal import IF_STOPBAND_ATTENUATION_DB

    fs = 10e6
    f = np.concatenate([np.linspace(-0.2 * fs, 1.3 * fs, 4001), [0.0, IF_PASSBAND_FRACTION * fs]])
    x = f / fs
    transition = np.clip((x - IF_PASSBAND_FRACTION) / (1 - IF_PASSBAND_FRACTION), 0, 1)
    db = np.where(x < 0, IF_STOPBAND_ATTENUATION_DB,
                  IF_STOPBAND_ATTENUATION_DB * 0.5 * (1 - np.cos(np.pi * transition)))
    expected = 10.0 ** (-db / 20.0)
    got = if_filter_gain(f, sample_rate_hz=fs)
    assert got.shape == f.shape
    assert np.array_equal(got, expected)
    inside = np.linspace(0.0, 0.5 * fs, 7)
    assert np.array_equal(if_filter_gain(inside, sample_rate_hz=fs), np.ones(7))
    assert if_filter_gain(1.2 * fs, sample_rate_hz=fs) == pytest.approx(1e-3)
    assert np.ndim(if_filter_gain(0.1 * fs, sample_rate_hz=fs)) == 0


def test_if_filter_gain_outside_passband_is_none_inside_and_the_gain_otherwise():
    """The moving synthesis skips the product with a gain of exactly 1: the helper says
    None only when :func:`if_filter_gain` would give all ones, and gives its values
    otherwise (same bits)."""
    from metamoran.sim.radar_signal.receiver import _if_filter_gain_outside_passband

    fs = 20e6
    inside = np.linspace(0.0, 0.85, 300).reshape(3, 100) * fs
    assert _if_filter_gain_outside_passband(inside, sample_rate_hz=fs) is None
    assert np.array_equal(if_filter_gain(inside, sample_rate_hz=fs), np.ones((3, 100)))
    mixed = np.linspace(-0.2, 1.3, 301) * fs
    got = _if_filter_gain_outside_passband(mixed, sample_rate_hz=fs)
    assert got is not None
    assert got.tobytes() == if_filter_gain(mixed, sample_rate_hz=fs).tobytes()
    assert _if_filter_gain_outside_passband(0.5 * fs, sample_rate_hz=fs) is None
    assert np.ndim(if_filter_gain(0.5 * fs, sample_rate_hz=fs)) == 0
