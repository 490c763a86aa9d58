"""Matched filter: literal Algorithm 1 and the fast back-projection agree; d* is right."""

from __future__ import annotations

import numpy as np
import pytest

from fixtures.point_targets import PointTarget, point_target_cube
from metamoran.constants import SPEED_OF_LIGHT_M_PER_S
from metamoran.fusion.contour import Contour
from metamoran.fusion.matched_filter import depth_grid, matched_filter, matched_filter_literal
from metamoran.fusion.template import (
    bands_of_spectrum,
    carrier_phase_rad,
    elevation_zero_channels,
    range_spectrum,
    range_spectrum_bands,
    round_trip_delays_s,
    static_channel_data,
    synthesize_template,
    unit_tones,
)
from metamoran.radar.array import mmwcas_array
from metamoran.radar.config import preset


def _contour(points_m: np.ndarray) -> Contour:
    ranges = np.linalg.norm(points_m, axis=1)
    reference = float(ranges.min())
    return Contour(points_m, np.arange(len(points_m)), np.zeros(len(points_m), int),
                   np.ones(len(points_m), bool), reference, ranges - reference)


@pytest.fixture(scope="module")
def scene():
    config = preset("range-60m").with_(n_samples=128, n_loops=1)
    array = mmwcas_array()
    rng = np.random.default_rng(3)
    azimuth = np.radians(np.linspace(-4, 3, 9))
    depth_m = 23.4
    offsets = np.linspace(0, 0.8, 9)  # an oblique object, 0.8 m deep
    points = np.column_stack([(depth_m + offsets) * np.sin(azimuth),
                              (depth_m + offsets) * np.cos(azimuth), np.full(9, -0.3)])
    targets = [PointTarget(tuple(p), 0.0, 0.5 * np.exp(1j * rng.uniform(0, 6.3)))
               for p in points]
    targets.append(PointTarget((-12.0, 30.0, 2.0), 0.0, 3.0))  # an off-span reflector
    cube = point_target_cube(config, array, targets, noise_std=0.3, rng=rng)
    channels = elevation_zero_channels(array)
    return config, channels, static_channel_data(cube, channels), points, depth_m


@pytest.mark.parametrize("coherent", [False, True])
def test_literal_and_fast_agree(scene, coherent):
    config, channels, samples, points, depth_m = scene
    contour = _contour(points)
    grid = depth_grid(config, min_depth_m=18.0, max_depth_m=28.0)
    fast = matched_filter(samples, contour, config, channels, depths_m=grid, coherent=coherent)
    literal = matched_filter_literal(samples, contour, config, channels, depths_m=grid,
                                     coherent=coherent)
    assert fast.best_depth_m == literal.best_depth_m
    np.testing.assert_allclose(fast.power, literal.power, rtol=0.02,
                               atol=0.01 * literal.power.max())
    if not coherent:  # random scatterer phases: only the non-coherent d* is reliable
        assert abs(fast.best_depth_m - depth_m) < config.range_resolution_m / 2


def test_depth_found_over_full_range(scene):
    config, channels, samples, points, depth_m = scene
    result = matched_filter(samples, _contour(points), config, channels,
                            depths_m=depth_grid(config, min_depth_m=1.0))
    assert abs(result.best_depth_m - depth_m) < config.range_resolution_m / 2


def test_template_matches_closed_form_generator():
    """Eq. 1 synthesis equals the independent closed-form generator on every channel."""
    config = preset("range-20m").with_(n_samples=64, n_loops=1)
    array = mmwcas_array()
    point = np.array([1.3, 7.9, 0.4])
    cube = point_target_cube(config, array, [PointTarget(tuple(point), 0.0, 1.0)])
    channels = elevation_zero_channels(array)
    expected = static_channel_data(cube, channels)
    template = synthesize_template(point[None], config, channels)
    np.testing.assert_allclose(template, expected, atol=2e-4)


def test_unit_tones_equal_direct_exponentials():
    """The factorised tones == one complex exponential per sample (Eq. 1 exact form)."""
    channels = elevation_zero_channels(mmwcas_array())
    points = np.array([[1.3, 37.9, 0.0], [-20.0, 40.0, 0.3], [0.2, 0.9, 0.0]])
    for n_samples in (512, 250):  # a square and a non-square sample count
        config = preset("range-60m").with_(n_samples=n_samples, n_loops=1)
        delays = round_trip_delays_s(points, channels)
        beat = config.slope_hz_per_s * delays / config.sample_rate_hz
        turns = ((carrier_phase_rad(delays, config) / (2 * np.pi))[..., None]
                 + beat[..., None] * np.arange(n_samples))
        direct = np.exp(2j * np.pi * (turns - np.floor(turns)))
        np.testing.assert_allclose(unit_tones(delays, config), direct, rtol=0, atol=1e-9)
        amplitudes = np.array([1.0, 0.5j, -2.0])
        np.testing.assert_allclose(
            synthesize_template(points, config, channels, amplitudes=amplitudes),
            np.einsum("p,pcn->cn", amplitudes, direct), rtol=0, atol=1e-8)


def test_round_trip_delays_equal_direct_distances():
    """Distances per distinct antenna, gathered to channels == every channel's pair."""
    channels = elevation_zero_channels(mmwcas_array())
    points = np.random.default_rng(4).uniform([-30, 0.5, -2], [30, 60, 2], (7, 5, 3))
    direct = (np.linalg.norm(points[..., None, :] - channels.tx_positions_m, axis=-1)
              + np.linalg.norm(points[..., None, :] - channels.rx_positions_m, axis=-1))
    np.testing.assert_allclose(round_trip_delays_s(points, channels),
                               direct / SPEED_OF_LIGHT_M_PER_S, rtol=1e-13)


def test_spectrum_layouts_and_bands_read_the_same_dft():
    """Bin-major, channel-major and banded spectra: the same interpolated DTFT values."""
    config = preset("range-60m").with_(n_samples=256, n_loops=1)
    channels = elevation_zero_channels(mmwcas_array())
    rng = np.random.default_rng(5)
    samples = rng.standard_normal((channels.n_channels, 256)) * (1 + 0.5j)
    bin_major = range_spectrum(samples, config, pad=32)
    channel_major = range_spectrum(samples, config, pad=32, bin_major=False)
    centres = round_trip_delays_s(np.array([[3.0, 20.0, 0.0], [-9.0, 44.0, 0.0]]), channels)
    bands = range_spectrum_bands(samples, config, pad=32, centre_delay_s=centres,
                                 half_width_bins=20)
    bin_s = config.sample_rate_hz / (config.slope_hz_per_s * 32 * 256)  # delay per bin
    for spread_bins in (19.0, 60.0):  # inside the bands; partly outside (direct DFT)
        delays = centres[:, None, :] + rng.uniform(-1, 1, (2, 9, 144)) * spread_bins * bin_s
        reference = bin_major.at_delay(delays)
        np.testing.assert_array_equal(channel_major.at_delay(delays), reference)
        np.testing.assert_allclose(bands.at_delay(delays), reference, rtol=0,
                                   atol=1e-6 * np.abs(bin_major.values).max())
        for full in (bin_major, channel_major):  # bands cut out of the FFT: same bits
            cut = bands_of_spectrum(full, samples, centre_delay_s=centres,
                                    half_width_bins=20)
            inside = np.abs(delays - centres[:, None, :]) < 18 * bin_s
            np.testing.assert_array_equal(cut.at_delay(delays)[inside], reference[inside])
            np.testing.assert_allclose(cut.at_delay(delays), reference, rtol=0,
                                       atol=1e-6 * np.abs(bin_major.values).max())
    # beyond the unambiguous range the DFT is periodic in the bin
    far = centres + 32 * 256 * bin_s
    np.testing.assert_allclose(bin_major.at_delay(far), bin_major.at_delay(centres),
                               rtol=1e-5)


def test_matched_filter_independent_of_chunk(scene):
    """P(d) is the same to the bit whatever the chunking of the shifts."""
    config, channels, samples, points, _ = scene
    contour = _contour(points)
    grid = depth_grid(config, min_depth_m=5.0, max_depth_m=40.0)
    reference = matched_filter(samples, contour, config, channels, depths_m=grid,
                               chunk_elements=10**9)  # all shifts in one chunk
    for chunk in (1, 9 * 144 * 7, 262_144):
        chunked = matched_filter(samples, contour, config, channels, depths_m=grid,
                                 chunk_elements=chunk)
        np.testing.assert_array_equal(chunked.power, reference.power)


def test_unit_tones_contiguous_equal_block_slice():
    """unit_tones == the block form it replaces (the A x B outer product of the np.exp
    factors, sliced to N samples) to the bit, and C-contiguous."""
    channels = elevation_zero_channels(mmwcas_array())
    points = np.array([[1.3, 37.9, 0.0], [-20.0, 40.0, 0.3], [0.2, 0.9, 0.0]])
    for n_samples in (512, 250, 256, 7):  # a remainder block, none, and a tiny one
        config = preset("range-60m").with_(n_samples=n_samples, n_loops=1)
        delays = round_trip_delays_s(points, channels)
        block = int(np.ceil(np.sqrt(n_samples)))
        n_blocks = -(-n_samples // block)
        beat = (config.slope_hz_per_s * delays / config.sample_rate_hz)[..., None]
        coarse = (carrier_phase_rad(delays, config) / (2 * np.pi))[..., None] + beat * (
            block * np.arange(n_blocks))
        fine = beat * np.arange(block)
        coarse -= np.floor(coarse)
        fine -= np.floor(fine)
        blocks = (np.exp(2j * np.pi * coarse)[..., :, None]
                  * np.exp(2j * np.pi * fine)[..., None, :])
        expected = blocks.reshape(delays.shape + (n_blocks * block,))[..., :n_samples]
        for delay in (delays, delays[0]):  # (P, C) and (C,) delays
            tones = unit_tones(delay, config)
            assert tones.flags.c_contiguous
            np.testing.assert_array_equal(tones,
                                          expected if delay.ndim == 2 else expected[0])


def test_range_spectrum_bands_with_a_reused_twiddle_table_same_bits():
    """A table from :func:`range_twiddles` passed in (CLEAN keeps one per call) gives the
    bands computed with the table built inside, to the bit; a table of another length
    is refused."""
    from metamoran.fusion.template import range_twiddles

    config = preset("range-60m").with_(n_samples=256, n_loops=1)
    channels = elevation_zero_channels(mmwcas_array())
    rng = np.random.default_rng(9)
    samples = rng.standard_normal((channels.n_channels, 256)) * (1 - 0.25j)
    centres = round_trip_delays_s(np.array([[2.0, 15.0, 0.0], [5.0, 31.0, 0.0]]), channels)
    inside = range_spectrum_bands(samples, config, pad=32, centre_delay_s=centres,
                                  half_width_bins=12)
    table = range_twiddles(32 * 256)
    for _ in range(2):  # the table is only read: reusable
        given = range_spectrum_bands(samples, config, pad=32, centre_delay_s=centres,
                                     half_width_bins=12, twiddle=table)
        np.testing.assert_array_equal(given.values, inside.values)
        np.testing.assert_array_equal(given.start, inside.start)
    with pytest.raises(ValueError, match="twiddle"):
        range_spectrum_bands(samples, config, pad=16, centre_delay_s=centres,
                             half_width_bins=12, twiddle=table)
