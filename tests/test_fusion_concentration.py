"""Span concentration: a return confined to the object's span against one that spreads past it."""

from __future__ import annotations

import numpy as np
import pytest

from fixtures.point_targets import PointTarget, point_target_cube
from metamoran.fusion.concentration import (
    one_bin_level_db,
    peak_concentration_db,
    without_spread_peaks,
)
from metamoran.fusion.geometry import AngularSpan
from metamoran.fusion.heatmap import range_azimuth_heatmap, ula_elements
from metamoran.fusion.template import elevation_zero_channels, static_channel_data
from metamoran.radar.array import mmwcas_array
from metamoran.radar.config import preset

SPAN = AngularSpan(np.radians(-1.0), np.radians(1.0))
OBJECT_RANGE_M = 20.0
WALL_RANGE_M = 26.0


def _heatmap(targets, *, seed=3):
    config = preset("range-60m").with_(n_samples=256, n_loops=1)
    array = mmwcas_array()
    cube = point_target_cube(config, array, targets, noise_std=0.01,
                             rng=np.random.default_rng(seed))
    channels = elevation_zero_channels(array)
    heatmap = range_azimuth_heatmap(static_channel_data(cube, channels), config, channels,
                                    element_spacing_m=array.element_spacing_m)
    n_elements = ula_elements(channels, array.element_spacing_m).size
    return heatmap, config, config.wavelength_m / (n_elements * array.element_spacing_m), n_elements


def _at(range_m, azimuth_deg, amplitude=1.0):
    azimuth = np.radians(azimuth_deg)
    return PointTarget((range_m * np.sin(azimuth), range_m * np.cos(azimuth), 0.0), 0.0, amplitude)


def _wall(range_m, *, seed=5):
    """Equal scatterers every 0.5 deg over -9..9 deg, random phases: a facade."""
    phases = np.random.default_rng(seed).uniform(0, 2 * np.pi, 37)
    azimuths_deg = np.linspace(-9, 9, 37)
    return [_at(range_m, a, np.exp(1j * p)) for a, p in zip(azimuths_deg, phases, strict=True)]


def test_one_bin_level_is_the_heatmap_beam_one_bin_off_its_peak():
    _, _, bin_sin, n_elements = _heatmap([_at(OBJECT_RANGE_M, 0.0)])
    config = preset("range-60m").with_(n_samples=256, n_loops=1)
    array = mmwcas_array()
    cube = point_target_cube(config, array, [_at(OBJECT_RANGE_M, 0.0)], noise_std=0.0)
    channels = elevation_zero_channels(array)
    # a grid on which u = 0 and u = one bin are points: 8 steps per bin
    fine = range_azimuth_heatmap(static_channel_data(cube, channels), config, channels,
                                 element_spacing_m=array.element_spacing_m,
                                 n_angles=401, max_sin_azimuth=25 * bin_sin)
    row = fine.magnitude[int(np.argmax(fine.magnitude.max(axis=1)))]
    assert int(np.argmax(row)) == 200
    right_db, left_db = 20 * np.log10(row[[200 + 8, 200 - 8]] / row[200])
    assert n_elements == 86
    assert one_bin_level_db(n_elements) == pytest.approx(-6.17, abs=0.01)
    # the bistatic near field at 20 m tilts the beam by a few tenths of a dB per side
    assert (right_db + left_db) / 2 == pytest.approx(one_bin_level_db(n_elements), abs=0.1)
    assert abs(right_db - left_db) < 1.0


def test_a_point_in_the_span_is_concentrated_and_a_wall_across_it_is_not():
    heatmap, config, bin_sin, n = _heatmap([_at(OBJECT_RANGE_M, 0.9)] + _wall(WALL_RANGE_M))
    options = dict(half_width_m=config.range_resolution_m, bin_sin=bin_sin)
    # even at the span's edge the point keeps its beam's one-bin level in hand
    assert peak_concentration_db(heatmap, SPAN, OBJECT_RANGE_M, **options) > -one_bin_level_db(n)
    assert peak_concentration_db(heatmap, SPAN, WALL_RANGE_M, **options) < 3.0


def _two_peaks(depths_m):
    return (np.exp(-0.5 * ((depths_m - OBJECT_RANGE_M) / 0.2) ** 2)
            + 2.0 * np.exp(-0.5 * ((depths_m - WALL_RANGE_M) / 0.2) ** 2))


def test_without_spread_peaks_sets_the_wall_aside_and_keeps_the_object():
    heatmap, config, bin_sin, n = _heatmap([_at(OBJECT_RANGE_M, 0.0)] + _wall(WALL_RANGE_M))
    depths_m = np.arange(10.0, 40.0, 0.05)
    power = _two_peaks(depths_m)
    options = dict(half_width_m=config.range_resolution_m, bin_sin=bin_sin,
                   min_concentration_db=-one_bin_level_db(n))
    kept, spread = without_spread_peaks(depths_m, power, heatmap, SPAN, **options)
    assert [round(d, 1) for d, _ in spread] == [WALL_RANGE_M]
    assert depths_m[int(np.argmax(kept))] == pytest.approx(OBJECT_RANGE_M, abs=0.05)
    assert np.all(kept[np.abs(depths_m - WALL_RANGE_M) < 1.0] == 0.0)


def test_without_spread_peaks_changes_nothing_when_every_peak_spreads():
    heatmap, config, bin_sin, n = _heatmap(_wall(WALL_RANGE_M) + _wall(OBJECT_RANGE_M, seed=9))
    depths_m = np.arange(10.0, 40.0, 0.05)
    power = _two_peaks(depths_m)
    kept, spread = without_spread_peaks(
        depths_m, power, heatmap, SPAN, half_width_m=config.range_resolution_m,
        bin_sin=bin_sin, min_concentration_db=-one_bin_level_db(n))
    assert spread == [] and np.array_equal(kept, power)


@pytest.mark.slow
def test_a_person_behind_a_cart_is_ranged_past_the_cart_return_that_spreads_beside_it():
    """Development scene depth-plos seed 43 index 10 (notes/fusion-accuracy.md, Session 10):
    without the test the cart's return is taken, 4 m short. (Session 10's first scene,
    seed 42 index 13, is ranged right without it since session 20: the cart, now
    ordered in front by its ground contact, no longer sends it to the closer peak.)"""
    from dataclasses import replace

    from metamoran.fusion.pipeline import PipelineOptions, run_pipeline
    from metamoran.sim.bundle import simulated_capture

    capture = simulated_capture("depth-plos", seed=43, index=10, image=False)
    truth = {t.id: t for t in capture.truth}[1]
    options = PipelineOptions(object_ids=(1,))
    (before,) = run_pipeline(capture, options=replace(options, span_concentration=False)).objects
    (after,) = run_pipeline(capture, options=options).objects
    assert truth.label == "person" and after.status == "ok"
    assert abs(before.depth_m - truth.depth_m) > 4.0
    assert abs(after.depth_m - truth.depth_m) < 0.5
    assert any(note.startswith("P(d) peaks spreading past the span set aside")
               for note in after.notes)
