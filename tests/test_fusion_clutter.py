"""CLEAN: strong off-span reflectors are cancelled deeply; in-span peaks are untouched."""

from __future__ import annotations

import numpy as np
import pytest

from fixtures.point_targets import PointTarget, point_target_cube
from metamoran.constants import SPEED_OF_LIGHT_M_PER_S
from metamoran.fusion.clutter import (
    cancel_clutter,
    cancel_peaks,
    cancel_peaks_literal,
    point_on_plane,
)
from metamoran.fusion.clutter.cancel import _level_above_floor
from metamoran.fusion.clutter.literal import (
    _refine_peak,
    _select_peaks_literal,
    _strongest_separated,
)
from metamoran.fusion.clutter.refine import _refine_peaks, _refinement_reach_bins
from metamoran.fusion.clutter.selection import (
    _local_maxima_chosen,
    _select_peaks_in_region,
    _strongest_separated_fast,
)
from metamoran.fusion.geometry import AngularSpan
from metamoran.fusion.heatmap import Heatmap, range_azimuth_heatmap, ula_elements
from metamoran.fusion.template import (
    carrier_phase_rad,
    elevation_zero_channels,
    range_spectrum,
    range_spectrum_bands,
    round_trip_delays_s,
    static_channel_data,
)
from metamoran.radar.array import mmwcas_array
from metamoran.radar.config import preset


def test_strong_clutter_cancelled_below_weak_object():
    config = preset("range-60m").with_(n_samples=256, n_loops=1)
    array = mmwcas_array()
    rng = np.random.default_rng(1)
    clutter_position = (8.0, 25.0, 3.0)  # 17.7 deg, elevated: exact z handling matters
    object_position = (-1.0, 25.3, -0.5)  # same range, -2.3 deg
    targets = [PointTarget(clutter_position, 0.0, 100.0), PointTarget(object_position, 0.0, 1.0)]
    cube = point_target_cube(config, array, targets, noise_std=0.05, rng=rng)
    channels = elevation_zero_channels(array)
    samples = static_channel_data(cube, channels)
    span = AngularSpan(np.radians(-3.5), np.radians(-1.0))
    clean = cancel_clutter(samples, config, channels,
                           element_spacing_m=array.element_spacing_m, protected_spans=[span])
    before = range_azimuth_heatmap(samples, config, channels,
                                   element_spacing_m=array.element_spacing_m)
    after = range_azimuth_heatmap(clean.residual, config, channels,
                                  element_spacing_m=array.element_spacing_m)
    clutter_col = np.argmin(np.abs(before.azimuth_rad - np.arctan2(8.0, 25.0)))
    object_col = np.argmin(np.abs(after.azimuth_rad - np.arctan2(-1.0, 25.3)))
    row = np.argmin(np.abs(before.range_m - np.linalg.norm(clutter_position)))
    cancellation_db = 20 * np.log10(before.magnitude[row - 2 : row + 3, clutter_col].max()
                                    / after.magnitude[row - 2 : row + 3, clutter_col].max())
    assert cancellation_db > 35.0
    obj_row = np.argmin(np.abs(after.range_m - np.linalg.norm(object_position)))
    kept = after.magnitude[obj_row - 2 : obj_row + 3, object_col].max()
    assert 0.8 < kept < 1.2  # the object's own peak survives (per-sample amplitude 1)


def _clutter_scene():
    """A weak object beside three strong reflectors (one elevated), in noise."""
    config = preset("range-60m").with_(n_samples=256, n_loops=1)
    array = mmwcas_array()
    rng = np.random.default_rng(7)
    targets = [PointTarget((8.0, 25.0, 3.0), 0.0, 100.0),
               PointTarget((-6.0, 14.0, 0.0), 0.0, 30.0 * np.exp(0.4j)),
               PointTarget((3.0, 40.0, -1.0), 0.0, 12.0 * np.exp(2.1j)),
               PointTarget((-1.0, 25.3, -0.5), 0.0, 1.0)]
    cube = point_target_cube(config, array, targets, noise_std=0.05, rng=rng)
    channels = elevation_zero_channels(array)
    return config, array, channels, static_channel_data(cube, channels)


def _clean_region_threshold():
    span = AngularSpan(np.radians(-3.5), np.radians(-1.0))

    def region(heatmap):
        return ~span.widened(np.radians(2.0)).contains(heatmap.azimuth_rad)

    def threshold(heatmap, cells):
        level = max(float(heatmap.magnitude[:, ~cells].max()) * 10 ** (-6 / 20),
                    heatmap.noise_floor() * 10 ** (12 / 20))
        return np.full(heatmap.magnitude.shape, level)

    return region, threshold


def test_fast_clean_equals_literal_one_cycle():
    """One cycle (the 3 strong reflectors): the same peaks, refined to the same points.

    The literal refinement reads a complex64 FFT, whose rounding (~1e-7 of the
    spectrum's maximum) is the tolerance: a peak of amplitude a moves by about
    1e-7 (max / a) of a cell; allowed 20x that.
    """
    config, array, channels, samples = _clutter_scene()
    region, threshold = _clean_region_threshold()
    kwargs = dict(element_spacing_m=array.element_spacing_m, region=region,
                  threshold=threshold, max_cycles=1)
    fast = cancel_peaks(samples, config, channels, **kwargs)
    literal = cancel_peaks_literal(samples, config, channels, **kwargs)
    assert len(literal.components) == len(fast.components) == 3
    strongest = max(abs(c.amplitude) for c in literal.components)
    cell_m = config.range_resolution_m / 2  # the heatmap's range step
    for a, b in zip(fast.components, literal.components, strict=True):
        tol = 20 * 1e-7 * strongest / abs(b.amplitude)
        assert abs(a.range_m - b.range_m) < tol * cell_m
        assert abs(a.sin_azimuth - b.sin_azimuth) < tol * 2 / 256
        assert abs(a.amplitude - b.amplitude) < 1e-3 * strongest


def test_fast_clean_equals_literal():
    """Whole runs: same cycles, components and stop; strong components to ~1e-6.

    Later, weak (near-noise) components inherit the first components' float32-level
    differences through the residual, so they are compared to 1 cm only; the residual
    heatmaps must agree to 1e-3 of the original peak.
    """
    config, array, channels, samples = _clutter_scene()
    region, threshold = _clean_region_threshold()
    kwargs = dict(element_spacing_m=array.element_spacing_m, region=region,
                  threshold=threshold, max_cycles=12)
    fast = cancel_peaks(samples, config, channels, **kwargs)
    literal = cancel_peaks_literal(samples, config, channels, **kwargs)
    assert len(literal.components) >= 12 and literal.n_cycles > 2  # several cycles
    assert (fast.n_cycles, fast.stop_reason) == (literal.n_cycles, literal.stop_reason)
    assert len(fast.components) == len(literal.components)
    strongest = max(abs(c.amplitude) for c in literal.components)
    for a, b in zip(fast.components, literal.components, strict=True):
        strong = abs(b.amplitude) > 0.05 * strongest
        assert abs(a.range_m - b.range_m) < (1e-5 if strong else 1e-2)
        assert abs(a.sin_azimuth - b.sin_azimuth) < (1e-6 if strong else 1e-3)
        if strong:
            assert abs(a.amplitude - b.amplitude) < 1e-3 * strongest
    spacing = array.element_spacing_m
    before = range_azimuth_heatmap(samples, config, channels, element_spacing_m=spacing)
    after_fast, after_literal = (
        range_azimuth_heatmap(r, config, channels, element_spacing_m=spacing).magnitude
        for r in (fast.residual, literal.residual))
    assert np.abs(after_fast - after_literal).max() < 1e-3 * before.magnitude.max()


def test_refine_peaks_equals_refine_peak_on_full_and_banded_spectrum():
    """Vectorised refinement == the per-peak loop; banded spectrum == full spectrum."""
    config, array, channels, samples = _clutter_scene()
    heatmap = range_azimuth_heatmap(samples, config, channels,
                                    element_spacing_m=array.element_spacing_m, n_angles=256)
    full = range_spectrum(samples, config, pad=32)
    start_m = np.array([26.2, 15.1, 40.2, 25.4])
    start_sin = np.array([0.31, -0.39, 0.07, -0.05])
    steps = dict(range_step_m=heatmap.range_m[1] - heatmap.range_m[0],
                 sin_step=heatmap.sin_azimuth[1] - heatmap.sin_azimuth[0])
    literal = np.array([_refine_peak(samples, full, config, channels, range_m=r,
                                     sin_azimuth=u, **steps)
                        for r, u in zip(start_m, start_sin, strict=True)])
    vectorised = np.column_stack(_refine_peaks(full, config, channels, range_m=start_m,
                                               sin_azimuth=start_sin, **steps))
    np.testing.assert_allclose(vectorised, literal, rtol=0, atol=1e-12)
    bands = range_spectrum_bands(
        samples, config, pad=32,
        centre_delay_s=round_trip_delays_s(point_on_plane(start_m, start_sin), channels),
        half_width_bins=_refinement_reach_bins(config, channels, **steps))
    banded = np.column_stack(_refine_peaks(bands, config, channels, range_m=start_m,
                                           sin_azimuth=start_sin, **steps))
    np.testing.assert_allclose(banded[:, 0], literal[:, 0], rtol=0, atol=1e-6)
    np.testing.assert_allclose(banded[:, 1], literal[:, 1], rtol=0, atol=1e-7)


@pytest.mark.parametrize("density", [0.001, 0.5])
def test_local_maxima_at_candidates_equal_full_maximum_filter(density):
    """Local maxima tested at candidates only == the full 5 x 5 maximum filter."""
    rng = np.random.default_rng(2)
    values = rng.rayleigh(size=(96, 64)) * (1 + 1j)
    values[10:13, 20:23] = 7.0  # a plateau: ties are local maxima in both
    heatmap = Heatmap(values, np.arange(96.0), np.linspace(-0.9, 0.9, 64))
    excess = rng.uniform(size=values.shape) / (1 - density)
    excess[10:13, 20:23] = 2.0
    cells = rng.uniform(size=64) > 0.2
    for k in (1, 16, 1000):
        r_idx, u_idx = np.nonzero((excess > 1) & cells[None, :])
        assert (_local_maxima_chosen(heatmap.magnitude, r_idx, u_idx, k, 40.0)
                == _select_peaks_literal(heatmap, excess, cells, k, 40.0))


def test_beamformer_equals_direct_heatmap():
    """range_azimuth_heatmap (via the precomputed beamformer) == the direct formula."""
    config, array, channels, samples = _clutter_scene()
    spacing = array.element_spacing_m
    for window in (True, False):
        heatmap = range_azimuth_heatmap(samples, config, channels, element_spacing_m=spacing,
                                        n_angles=64, window=window)
        elements = ula_elements(channels, spacing)
        n = samples.shape[-1]
        w_r = np.hanning(n) if window else np.ones(n)
        w_a = np.hanning(len(elements) + 2)[1:-1] if window else np.ones(len(elements))
        spectrum = np.fft.fft(samples[elements] * w_r, n=2 * n, axis=-1) / w_r.sum()
        k = 2 * np.pi * config.center_freq_hz / SPEED_OF_LIGHT_M_PER_S
        steering = np.exp(-1j * k * np.outer(heatmap.sin_azimuth,
                                             channels.virtual_x_m[elements])) * w_a / w_a.sum()
        np.testing.assert_allclose(heatmap.values, (np.conj(steering) @ spectrum).T,
                                   rtol=1e-12, atol=1e-12 * np.abs(spectrum).max())
        assert heatmap.noise_floor() == np.median(np.abs(heatmap.values))


@pytest.mark.parametrize("density", [0.001, 0.5])
def test_select_peaks_in_region_equals_literal(density):
    """The quotient formed on the region's columns only == the literal full-heatmap
    selection, for every threshold shape cancel_peaks accepts."""
    rng = np.random.default_rng(3)
    values = rng.rayleigh(size=(96, 64)) * (1 + 1j)
    values[10:13, 20:23] = 7.0  # a plateau
    heatmap = Heatmap(values, np.arange(96.0), np.linspace(-0.9, 0.9, 64))
    magnitude = heatmap.magnitude
    scale = np.quantile(magnitude, 1 - density)
    levels = [np.asarray(scale), np.full((96, 1), scale), np.full(64, scale),
              scale * rng.uniform(0.5, 1.5, size=(96, 64)),
              np.where(np.arange(96)[:, None] % 3 == 0, scale, np.inf),
              np.where((np.arange(96)[:, None] > 8) & (np.arange(96)[:, None] < 14),
                       scale, np.inf),  # a known reflector's few finite rows (plateau)
              np.where(np.arange(96)[:, None] % 5 == 0, np.nan, np.inf) + np.zeros((1, 64)),
              np.where(np.arange(96)[:, None] % 4 == 0, scale, np.inf)
              * rng.uniform(0.5, 1.5, size=(96, 64)),
              scale * rng.uniform(0.5, 1.5, size=(1, 64))]
    for cells in (rng.uniform(size=64) > 0.2, np.arange(64) < 10, np.zeros(64, bool)):
        for level in levels:
            for k in (1, 16, 1000):
                literal = _select_peaks_literal(heatmap, magnitude / np.maximum(level, 1e-30),
                                                cells, k, 40.0)
                assert _select_peaks_in_region(heatmap, np.maximum(level, 1e-30), cells,
                                               k, 40.0) == literal


def test_level_above_floor_equals_max():
    """The median skipped only when it cannot exceed the level: the same maximum."""
    rng = np.random.default_rng(5)
    for trial in range(200):
        values = rng.rayleigh(size=(16, 8)) * np.exp(1j * rng.uniform(0, 6, (16, 8)))
        heatmap = Heatmap(values, np.arange(16.0), np.linspace(-0.9, 0.9, 8))
        snr = 10 ** (12 / 20)
        median = float(np.median(heatmap.magnitude))
        # levels on both sides of median * snr, some within a few ulp of it
        level = median * snr * (1 + rng.choice([-1, 1]) * rng.choice([1e-16, 1e-9, 0.3]))
        if trial % 7 == 0:
            level = median * snr
        if trial % 11 == 0:
            level = 0.0
        assert _level_above_floor(heatmap, level, snr) == max(level, median * snr)


def test_point_on_plane_equals_the_stacked_products():
    """The in-place products == the three stacked coordinates, bit for bit, on N-d
    grids (as the refinement calls it) and with broadcasting."""
    rng = np.random.default_rng(6)
    range_m, sin_az = rng.uniform(0.5, 60, (7, 5)), rng.uniform(-0.999, 0.999, (7, 5))
    for r, s in ((range_m, sin_az), (range_m[:, :1], sin_az), (3.0, sin_az[0])):
        r, s = np.broadcast_arrays(np.asarray(r, float), s)
        literal = np.stack([r * s, r * np.sqrt(np.clip(1 - s**2, 0, None)),
                            np.zeros_like(r)], -1)
        np.testing.assert_array_equal(point_on_plane(r, s), literal)
    np.testing.assert_array_equal(point_on_plane(range_m[:, :1], sin_az),
                                  point_on_plane(np.repeat(range_m[:, :1], 5, 1), sin_az))


def _refine_peaks_previous(spectrum, config, channels, *, range_m, sin_azimuth,
                           range_step_m, sin_step, coarse_rounds=6):
    """The previous vectorised refinement, written out (point_on_plane, one parabola
    call per direction)."""
    r, u = np.array(range_m, float), np.array(sin_azimuth, float)
    dr, du = float(range_step_m), float(sin_step)
    offsets = np.array([-1.0, 0.0, 1.0])
    n = r.size
    for _ in range(coarse_rounds):
        rr = np.broadcast_to((r[:, None] + offsets * dr)[:, :, None], (n, 3, 3))
        uu = np.broadcast_to(np.clip(u[:, None] + offsets * du, -0.999, 0.999)[:, None, :],
                             (n, 3, 3))
        delays = round_trip_delays_s(point_on_plane(rr.reshape(-1), uu.reshape(-1)),
                                     channels).reshape(n, 9, -1)
        values = spectrum.at_delay(delays) * np.exp(-1j * carrier_phase_rad(delays, config))
        score = np.abs(values.sum(axis=-1)).reshape(n, 3, 3)
        steps = []
        for scores in (score[:, :, 1], score[:, 1, :]):
            left, centre, right = scores.T
            curvature = left - 2 * centre + right
            with np.errstate(divide="ignore", invalid="ignore"):
                vertex = np.clip(0.5 * (left - right) / curvature, -1.0, 1.0)
            steps.append(np.where(curvature >= 0, np.sign(right - left), vertex))
        r += dr * steps[0]
        u += du * steps[1]
        dr *= 0.4
        du *= 0.4
    return r, np.clip(u, -0.999, 0.999)


def test_refine_peaks_equals_previous_version():
    """The leaner grid construction and merged parabola call change nothing: the same
    refined points to the bit, at the scene's reflectors and from arbitrary starts, on
    the full and the banded spectrum."""
    config, array, channels, samples = _clutter_scene()
    heatmap = range_azimuth_heatmap(samples, config, channels,
                                    element_spacing_m=array.element_spacing_m, n_angles=256)
    full = range_spectrum(samples, config, pad=32)
    steps = dict(range_step_m=heatmap.range_m[1] - heatmap.range_m[0],
                 sin_step=heatmap.sin_azimuth[1] - heatmap.sin_azimuth[0])
    rng = np.random.default_rng(8)
    for start_m, start_sin in ((np.array([26.2, 15.1, 40.2, 25.4]),
                                np.array([0.31, -0.39, 0.07, -0.05])),
                               (rng.uniform(3, 55, 300), rng.uniform(-0.9, 0.9, 300)),
                               (np.array([12.0]), np.array([0.998]))):
        bands = range_spectrum_bands(
            samples, config, pad=32,
            centre_delay_s=round_trip_delays_s(point_on_plane(start_m, start_sin), channels),
            half_width_bins=_refinement_reach_bins(config, channels, **steps))
        for spectrum in (full, bands):
            for got, want in zip(
                    _refine_peaks(spectrum, config, channels, range_m=start_m,
                                  sin_azimuth=start_sin, **steps),
                    _refine_peaks_previous(spectrum, config, channels, range_m=start_m,
                                           sin_azimuth=start_sin, **steps), strict=True):
                np.testing.assert_array_equal(got, want)


def test_strongest_separated_fast_equals_literal():
    """The cut-then-greedy selection on ints == the literal loop, ties and NaN included."""
    rng = np.random.default_rng(9)
    for trial in range(60):
        magnitude = rng.rayleigh(size=(64, 48))
        if trial % 5 == 0:
            magnitude = np.round(magnitude, 1)  # many ties
        if trial % 13 == 0:
            magnitude[3, 4] = np.nan
        n = int(rng.integers(0, 400))
        r_idx, u_idx = rng.integers(0, 64, n), rng.integers(0, 48, n)
        for k in (1, 16, 1000):
            for dynamic_range_db in (3.0, 20.0, 200.0):
                assert (_strongest_separated_fast(magnitude, r_idx, u_idx, k, dynamic_range_db)
                        == _strongest_separated(magnitude, r_idx, u_idx, k, dynamic_range_db))


def test_heatmap_beamforms_the_whole_86_element_ula_left_to_right():
    array = mmwcas_array()
    channels = elevation_zero_channels(array)
    elements = ula_elements(channels, array.element_spacing_m)
    pitches = channels.virtual_x_m[elements] / array.element_spacing_m
    assert len(elements) == 86  # half-integer pitches: merged pairs kept 68 before
    np.testing.assert_allclose(np.diff(pitches), 1.0, atol=1e-9)  # the taper's order
    # a point target: Hann-tapered azimuth sidelobes at its range (measured -28.4 dB at
    # 3.2 deg, against -8.5 dB with the 68 merged elements in channel order)
    config = preset("range-60m").with_(n_samples=256, n_loops=1)
    cube = point_target_cube(config, array, [PointTarget((4.0, 30.0, 0.0), 0.0, 1.0)])
    heatmap = range_azimuth_heatmap(static_channel_data(cube, channels), config, channels,
                                    element_spacing_m=array.element_spacing_m)
    row = np.argmin(np.abs(heatmap.range_m - np.hypot(4.0, 30.0)))
    cut_db = 20 * np.log10(heatmap.magnitude[row] / heatmap.magnitude[row].max())
    main = np.abs(heatmap.azimuth_rad - np.arctan2(4.0, 30.0)) < np.radians(3.0)
    assert cut_db[~main].max() < -25.0
