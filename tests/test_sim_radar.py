"""Unit physics of the radar simulator: IF model, timing, link budget, RCS models."""

from __future__ import annotations

import numpy as np
import pytest

from metamoran.constants import SPEED_OF_LIGHT_M_PER_S
from metamoran.radar.array import mmwcas_array
from metamoran.radar.config import PRESETS
from metamoran.sim import geometry
from metamoran.sim.link_budget import (
    DEFAULT_LINK_BUDGET,
    counts_per_sqrt_watt,
    element_gain_linear,
    noise_std_counts,
    radar_equation_amplitude_sqrt_w,
)
from metamoran.sim.objects import make_person, with_ground_bounce
from metamoran.sim.radar_signal import (
    ChannelMismatch,
    radar_occlusion_factor,
    random_channel_mismatch,
    simulate_frames,
)
from metamoran.sim.radar_signal.tones import _sum_tones
from metamoran.sim.scatterers import (
    ScattererSet,
    concat_scatterers,
    curved_panel_scatterer,
    cylinder_scatterers,
    facet_scatterers,
    ground_bounce_scatterers,
    ground_reflection_coefficient,
    lobe_scatterers,
)
from metamoran.sim.scene import Scene, SceneObject

CONFIG = PRESETS["ti-default"]
ARRAY = mmwcas_array()


def _literal_if(position_m, velocity_mps, sqrt_rcs, tx, rx, loop, config=CONFIG):
    """REFERENCE.md IF model written out for one channel and one chirp."""
    slot = list(config.tx_order).index(tx)
    t0 = (loop * config.n_chirps_per_loop + slot) * config.chirp_period_s + config.adc_start_time_s
    t = np.arange(config.n_samples) / config.sample_rate_hz
    p = position_m[None, :] + velocity_mps[None, :] * (t0 + t)[:, None]
    tau = (np.linalg.norm(p - ARRAY.tx_positions_m[tx], axis=1)
           + np.linalg.norm(p - ARRAY.rx_positions_m[rx], axis=1)) / SPEED_OF_LIGHT_M_PER_S
    f0, slope = config.adc_start_freq_hz, config.slope_hz_per_s
    p0 = position_m + velocity_mps * t0
    r_t = np.linalg.norm(p0 - ARRAY.tx_positions_m[tx])
    r_r = np.linalg.norm(p0 - ARRAY.rx_positions_m[rx])
    g_t = element_gain_linear((p0 - ARRAY.tx_positions_m[tx]) / r_t)
    g_r = element_gain_linear((p0 - ARRAY.rx_positions_m[rx]) / r_r)
    amp = (counts_per_sqrt_watt(config.rx_gain_db) * sqrt_rcs * radar_equation_amplitude_sqrt_w(
        wavelength_m=config.wavelength_m, range_tx_m=r_t, range_rx_m=r_r, gain_tx=g_t,
        gain_rx=g_r))
    return amp * np.exp(2j * np.pi * (f0 * tau + slope * tau * t - 0.5 * slope * tau**2))


def test_sum_tones_matches_literal_sum():
    rng = np.random.default_rng(0)
    omega = rng.uniform(0, 6, 30)[:, None] + rng.normal(0, 0.02, (30, 64))
    amplitude = rng.normal(size=(30, 64)) + 1j * rng.normal(size=(30, 64))
    n = np.arange(300)
    literal = np.einsum("kc,kcn->cn", amplitude, np.exp(1j * omega[:, :, None] * n))
    got = _sum_tones(amplitude, omega, 300)
    assert np.abs(got - literal).max() < 1e-5 * np.abs(literal).max()


def test_static_point_matches_reference_if_model_on_every_channel():
    position = np.array([2.0, 12.0, 0.5])
    s = ScattererSet(position[None], np.array([1.0 + 0j]))
    cube = simulate_frames(s, config=CONFIG, n_frames=1, noise=False, quantize=False)[0]
    for tx, rx in [(0, 0), (11, 15), (5, 9), (3, 4)]:
        expected = _literal_if(position, np.zeros(3), 1.0, tx, rx, loop=0)
        np.testing.assert_allclose(cube[0, tx, rx], expected, rtol=2e-4,
                                   atol=2e-4 * np.abs(expected).max())
        np.testing.assert_array_equal(cube[17, tx, rx], cube[0, tx, rx])  # loops: same chirp


def test_range_fft_puts_target_at_positive_bin():
    range_m = 5.0
    s = ScattererSet(np.array([[0.0, range_m, 0.0]]), np.array([1.0 + 0j]))
    cube = simulate_frames(s, config=CONFIG, n_frames=1, noise=False, quantize=False)[0]
    spectrum = np.abs(np.fft.fft(cube[0, 11, 0]))
    tau = 2 * range_m / SPEED_OF_LIGHT_M_PER_S
    expected_bin = CONFIG.slope_hz_per_s * tau / CONFIG.sample_rate_hz * CONFIG.n_samples
    assert abs(int(np.argmax(spectrum)) - expected_bin) <= 1
    assert 0 < expected_bin < CONFIG.n_samples / 2  # positive frequency, not its mirror
    assert spectrum[CONFIG.n_samples - int(round(expected_bin))] < 0.01 * spectrum.max()


def test_moving_point_follows_tdm_timing_across_slots_and_loops():
    position = np.array([-1.0, 8.0, 0.0])
    velocity = np.array([0.0, 3.0, 0.0])
    s = ScattererSet(position[None], np.array([1.0 + 0j]), velocity[None])
    cube = simulate_frames(s, config=CONFIG, n_frames=1, noise=False, quantize=False)[0]
    for tx, rx, loop in [(11, 0, 0), (0, 3, 0), (6, 12, 40), (0, 3, 63)]:
        expected = _literal_if(position, velocity, 1.0, tx, rx, loop)
        np.testing.assert_allclose(cube[loop, tx, rx], expected, rtol=0,
                                   atol=3e-3 * np.abs(expected).max())
    # Doppler phase step between loops of one TX: 4 pi v T_loop / lambda (sampled sweep)
    step = np.angle(np.vdot(cube[0, 11, 0], cube[1, 11, 0]))
    expected_step = np.angle(np.exp(-4j * np.pi * 3.0 * CONFIG.loop_period_s
                                    / CONFIG.wavelength_m * -1))
    assert abs(np.angle(np.exp(1j * (step - expected_step)))) < 0.05


def test_thermal_noise_level_is_ktbf_in_counts():
    s = ScattererSet(np.zeros((0, 3)), np.zeros(0, complex))
    cube = simulate_frames(s, config=CONFIG, n_frames=1, rng=np.random.default_rng(1),
                           quantize=False)
    expected = noise_std_counts(CONFIG.sample_rate_hz, CONFIG.rx_gain_db)
    assert np.sqrt(np.mean(np.abs(cube) ** 2)) == pytest.approx(expected, rel=0.01)
    # kT0 F fs at 8 Msps, NF 13 dB, 48 dB gain, 1 V full scale: ~47 counts rms
    assert 30 < expected < 70


def test_quantisation_gives_integers_and_clips_a_very_close_strong_target():
    s = ScattererSet(np.array([[0.0, 0.6, 0.0]]), np.array([30.0 + 0j]))
    cube = simulate_frames(s, config=CONFIG, n_frames=1, rng=np.random.default_rng(2))
    assert np.all(cube.real == np.round(cube.real))
    assert cube.real.max() == 32767 and cube.real.min() == -32768


def test_channel_mismatch_scales_each_channel():
    gain = np.ones((12, 16), complex)
    gain[4, 7] = 0.5 * np.exp(1j * 1.0)
    mismatch = ChannelMismatch(gain=gain, delay_s=np.zeros((12, 16)))
    s = ScattererSet(np.array([[0.0, 8.0, 0.0]]), np.array([1.0 + 0j]))
    ideal = simulate_frames(s, config=CONFIG, n_frames=1, noise=False, quantize=False)[0]
    off = simulate_frames(s, config=CONFIG, n_frames=1, noise=False, quantize=False,
                          mismatch=mismatch)[0]
    np.testing.assert_allclose(off[0, 4, 7], ideal[0, 4, 7] * gain[4, 7], rtol=1e-4)
    np.testing.assert_allclose(off[0, 4, 6], ideal[0, 4, 6], rtol=1e-6)


def test_if_filter_suppresses_targets_beyond_maximum_range():
    near = ScattererSet(np.array([[0.0, 0.5 * CONFIG.max_range_m, 0.0]]), np.array([1.0 + 0j]))
    far = ScattererSet(np.array([[0.0, 1.3 * CONFIG.max_range_m, 0.0]]), np.array([1.0 + 0j]))
    a = simulate_frames(near, config=CONFIG, n_frames=1, noise=False, quantize=False)[0, 0, 11, 0]
    b = simulate_frames(far, config=CONFIG, n_frames=1, noise=False, quantize=False)[0, 0, 11, 0]
    # beyond the range-law difference (1.3/0.5)^2 the IF filter removes >= 55 dB more
    ratio_db = 20 * np.log10(np.abs(a).max() / np.abs(b).max()) - 40 * np.log10(1.3 / 0.5)
    assert ratio_db > 55


def test_radar_equation_falls_as_range_to_the_fourth_in_power():
    r = np.array([10.0, 20.0])
    amp = radar_equation_amplitude_sqrt_w(wavelength_m=0.0039, range_tx_m=r, range_rx_m=r,
                                          gain_tx=1.0, gain_rx=1.0)
    assert amp[0] / amp[1] == pytest.approx(4.0)
    assert element_gain_linear(np.array([0.0, 1.0, 0.0])) == pytest.approx(10.0)
    half = np.deg2rad(DEFAULT_LINK_BUDGET.azimuth_beamwidth_deg / 2)
    assert element_gain_linear(np.array([np.sin(half), np.cos(half), 0.0])) == pytest.approx(5.0)


def test_po_plate_far_field_rcs_is_4_pi_a2_over_lambda2():
    lam = 0.0039
    plate = geometry.Plate(np.array([0.0, 2000.0, 0.0]), np.array([0.0, -1.0, 0.0]), 0.1, 0.1)
    samples = geometry.surface_points((plate,), 0.01)
    s = facet_scatterers(samples.points_m, samples.normals, samples.area_m2, wavelength_m=lam)
    coherent = abs(s.sqrt_rcs_m.sum()) ** 2  # far field: all facets in phase at normal
    assert coherent == pytest.approx(4 * np.pi * 0.01**2 / lam**2, rel=1e-3)


def test_go_panel_limits_mirror_and_far_field():
    lam = 0.0039
    flat = curved_panel_scatterer(np.array([0.0, 5.0, 0.0]), np.array([0.0, -1.0, 0.0]),
                                  np.array([1.0, 0.0, 0.0]), half_width_m=2.0,
                                  half_height_m=2.0, wavelength_m=lam)
    assert flat.rcs_m2[0] == pytest.approx(np.pi * 5.0**2, rel=1e-6)  # mirror: pi R^2
    radius = 0.5
    sphere_like = curved_panel_scatterer(
        np.array([0.0, 500.0, 0.0]), np.array([0.0, -1.0, 0.0]), np.array([1.0, 0.0, 0.0]),
        half_width_m=np.pi / 2 * radius, half_height_m=np.pi / 2 * radius,
        horizontal_tilt_rad=(-np.pi / 2, np.pi / 2), vertical_tilt_rad=(-np.pi / 2, np.pi / 2),
        wavelength_m=lam)
    assert sphere_like.rcs_m2[0] == pytest.approx(np.pi * radius**2, rel=2e-3)
    off = curved_panel_scatterer(np.array([0.0, 5.0, 0.0]), np.array([-0.5, -1.0, 0.0]),
                                 np.array([1.0, -0.5, 0.0]), half_width_m=0.2,
                                 half_height_m=0.2, wavelength_m=lam)
    assert off.rcs_m2[0] < 1e-6 * flat.rcs_m2[0]  # specular point far outside the panel


def test_cylinder_segments_sum_to_finite_cylinder_far_field():
    lam, radius, height = 0.0039, 0.05, 0.5
    s = cylinder_scatterers(np.array([0.0, 3000.0, -0.25]), radius_m=radius, height_m=height,
                            wavelength_m=lam, segment_m=0.05)
    assert abs(s.sqrt_rcs_m.sum()) ** 2 == pytest.approx(2 * np.pi * radius * height**2 / lam,
                                                          rel=0.02)


def test_occlusion_attenuates_not_deletes():
    wall = SceneObject(2, "wall", primitives=(geometry.Plate(
        np.array([0.0, 5.0, 0.0]), np.array([0.0, -1.0, 0.0]), 2.0, 2.0),))
    cart = SceneObject(3, "cart", primitives=(geometry.Box(np.array([1.5, 5.0, 0.0]),
                                                           (0.5, 0.5, 2.0)),))
    scene = Scene(objects=(wall, cart))
    points = np.array([[0.0, 10.0, 0.0], [3.0, 10.0, 0.0], [-3.0, 10.0, 0.0]])
    factor = radar_occlusion_factor(scene, points, array=ARRAY)
    assert 20 * np.log10(factor[0]) == pytest.approx(-20.0, abs=0.01)
    assert 20 * np.log10(factor[1]) == pytest.approx(-8.0, abs=0.01)
    assert factor[2] == 1.0


def test_ti_calibration_removes_the_simulated_channel_mismatch():
    """Mismatch as the cascade has it, removed by TI's corner-reflector procedure
    (radar/calibration/): the beamformed peak of a second target comes back."""
    from metamoran.radar.calibration import apply_calibration, estimate_calibration
    from metamoran.sim.scatterers import lobe_scatterers

    config = PRESETS["ti-default"]
    mismatch = random_channel_mismatch(np.random.default_rng(5))
    corner = lobe_scatterers(np.array([[0.0, 5.0, 0.0]]), np.zeros((1, 3)),
                             peak_rcs_m2=10.0, exponent=0.0)
    reference = simulate_frames(corner, config=config, n_frames=1, mismatch=mismatch,
                                rng=np.random.default_rng(6))[0]
    calibration = estimate_calibration(reference, config)
    target = ScattererSet(np.array([[8.0 * np.sin(0.2), 8.0 * np.cos(0.2), 0.0]]),
                          np.array([1.0 + 0j]))
    tx, rx = ARRAY.azimuth_ula()

    def peak(cube):
        chirp = cube.mean(axis=0)[tx, rx]
        image = np.abs(np.fft.fft(np.fft.fft(chirp, axis=-1), n=256, axis=0))
        return image.max(), np.unravel_index(np.argmax(image), image.shape)

    ideal = simulate_frames(target, config=config, n_frames=1, noise=False,
                            quantize=False)[0]
    raw = simulate_frames(target, config=config, n_frames=1, noise=False, quantize=False,
                          mismatch=mismatch)[0]
    fixed = apply_calibration(raw, calibration, config)
    (p_ideal, at_ideal), (p_raw, _), (p_fixed, at_fixed) = peak(ideal), peak(raw), peak(fixed)
    assert p_raw < 0.5 * p_ideal
    assert p_fixed > 0.8 * p_ideal
    assert abs(at_fixed[0] - at_ideal[0]) <= 1 and abs(at_fixed[1] - at_ideal[1]) <= 1


def test_lost_leading_loops_are_empty_and_the_rest_unchanged():
    s = ScattererSet(np.array([[1.0, 9.0, 0.0], [0.0, 6.0, 0.0]]), np.array([1.0, 0.5 + 0j]),
                     np.array([[0.0, 2.0, 0.0], [0.0, 0.0, 0.0]]))
    full = simulate_frames(s, config=CONFIG, n_frames=2, noise=False, quantize=False)
    lost = simulate_frames(s, config=CONFIG, n_frames=2, noise=False, quantize=False,
                           empty_leading_loops=(32, 0))
    assert np.all(lost[0, :32] == 0)
    np.testing.assert_allclose(lost[0, 32:], full[0, 32:], rtol=0, atol=1e-3)
    np.testing.assert_allclose(lost[1], full[1], rtol=0, atol=1e-3)


# --- ground multipath ---------------------------------------------------------------------


def test_ground_reflection_is_fresnel_and_tends_to_minus_one_at_grazing():
    eps = 3.0 - 0.1j
    normal = ground_reflection_coefficient(np.pi / 2, wavelength_m=0.0039, permittivity=eps,
                                           roughness_rms_m=0.0)
    assert normal == pytest.approx((1 - np.sqrt(eps)) / (1 + np.sqrt(eps)))
    for polarization in ("horizontal", "vertical"):
        grazing = ground_reflection_coefficient(1e-4, wavelength_m=0.0039, permittivity=eps,
                                                roughness_rms_m=0.0, polarization=polarization)
        assert grazing == pytest.approx(-1.0, abs=2e-3)
    # vertical polarization has its Brewster minimum near atan(1 / sqrt(3)) ~ 30 deg grazing
    psi = np.deg2rad(np.arange(1, 90))
    vertical = ground_reflection_coefficient(psi, wavelength_m=0.0039, permittivity=eps,
                                             roughness_rms_m=0.0, polarization="vertical")
    assert 25 <= np.rad2deg(psi[np.argmin(np.abs(vertical))]) <= 35
    rough = ground_reflection_coefficient(0.2, wavelength_m=0.0039, permittivity=eps,
                                          roughness_rms_m=1e-3)
    smooth = ground_reflection_coefficient(0.2, wavelength_m=0.0039, permittivity=eps,
                                           roughness_rms_m=0.0)
    k = 2 * np.pi / 0.0039
    assert abs(rough / smooth) == pytest.approx(np.exp(-2 * (k * 1e-3 * np.sin(0.2)) ** 2))
    with pytest.raises(ValueError):
        ground_reflection_coefficient(0.1, wavelength_m=0.0039, polarization="circular")


def _four_path_literal(point_m, ground_z_m, sqrt_rcs, tx, rx, config):
    """The 4-path IF of an isotropic point written out leg by leg (image theory): each leg
    is direct or bounced (a bounced leg has the length to the mirrored point, its own
    element gain towards the image and one factor Gamma)."""
    image = point_m.copy()
    image[2] = 2 * ground_z_m - image[2]
    grazing = np.arctan2(point_m[2] - 2 * ground_z_m, np.hypot(point_m[0], point_m[1]))
    gamma = ground_reflection_coefficient(grazing, wavelength_m=config.wavelength_m)
    t = np.arange(config.n_samples) / config.sample_rate_hz
    f0, slope = config.adc_start_freq_hz, config.slope_hz_per_s
    total = np.zeros(config.n_samples, complex)
    for leg_tx, g_tx in ((point_m, 1.0), (image, gamma)):
        for leg_rx, g_rx in ((point_m, 1.0), (image, gamma)):
            r_t = np.linalg.norm(leg_tx - ARRAY.tx_positions_m[tx])
            r_r = np.linalg.norm(leg_rx - ARRAY.rx_positions_m[rx])
            tau = (r_t + r_r) / SPEED_OF_LIGHT_M_PER_S
            amp = (counts_per_sqrt_watt(config.rx_gain_db) * sqrt_rcs * g_tx * g_rx
                   * radar_equation_amplitude_sqrt_w(
                       wavelength_m=config.wavelength_m, range_tx_m=r_t, range_rx_m=r_r,
                       gain_tx=element_gain_linear((leg_tx - ARRAY.tx_positions_m[tx]) / r_t),
                       gain_rx=element_gain_linear((leg_rx - ARRAY.rx_positions_m[rx]) / r_r)))
            total += amp * np.exp(2j * np.pi * (f0 * tau + slope * tau * t
                                                - 0.5 * slope * tau**2))
    return total


@pytest.mark.parametrize("point", [(1.5, 30.0, -0.3), (-2.0, 45.0, 0.4)])
def test_ground_bounce_entries_match_the_leg_by_leg_four_path_model(point):
    """Direct + image point + merged mixed point reproduce the exact 4-path signal on the
    86-element azimuth array's channels (TX4-TX12, elevation 0) to a few per cent."""
    config = PRESETS["range-60m"]
    ground_z_m = -1.0
    point = np.array(point)
    direct = lobe_scatterers(point[None], np.zeros((1, 3)), peak_rcs_m2=1.0, exponent=0.0)
    scatterers = concat_scatterers([direct, ground_bounce_scatterers(
        direct, direct, ground_z_m=ground_z_m, wavelength_m=config.wavelength_m)])
    cube = simulate_frames(scatterers, config=config, n_frames=1, noise=False,
                           quantize=False)[0, 0]
    ula_tx, ula_rx = ARRAY.azimuth_ula()
    errors, powers = [], []
    for tx, rx in zip(ula_tx, ula_rx, strict=True):
        literal = _four_path_literal(point, ground_z_m, 1.0, tx, rx, config)
        errors.append(np.sum(np.abs(cube[tx, rx] - literal) ** 2))
        powers.append(np.sum(np.abs(literal) ** 2))
    assert np.sqrt(np.sum(errors) / np.sum(powers)) < 0.03
    # and it is not the direct path alone: the bounce changes the signal substantially
    alone = simulate_frames(direct, config=config, n_frames=1, noise=False,
                            quantize=False)[0, 0]
    assert np.linalg.norm(alone - cube) > 0.3 * np.linalg.norm(alone)


def test_with_ground_bounce_consumes_the_rng_like_one_build():
    lam = PRESETS["range-60m"].wavelength_m
    base = np.array([1.0, 20.0, -1.0])
    plain_rng, bounce_rng = np.random.default_rng(5), np.random.default_rng(5)
    plain = make_person(3, base, yaw_rad=0.3, wavelength_m=lam, rng=plain_rng)
    bounced = with_ground_bounce(make_person, 3, base, ground_z_m=-1.0, yaw_rad=0.3,
                                 wavelength_m=lam, rng=bounce_rng)
    assert plain_rng.uniform() == bounce_rng.uniform()
    n = len(plain.scatterers)
    np.testing.assert_allclose(bounced.scatterers.sqrt_rcs_m[:n], plain.scatterers.sqrt_rcs_m)
    assert len(bounced.scatterers) > 2 * n  # image and mixed entries for (almost) all
    assert bounced.primitives is not None and bounced.label == "person"
    for a, b in zip(bounced.primitives, plain.primitives, strict=True):
        np.testing.assert_allclose(a.base_center_m, b.base_center_m)
    with pytest.raises(ValueError):
        with_ground_bounce(make_person, 3, base, ground_z_m=0.5, wavelength_m=lam,
                           rng=bounce_rng)
