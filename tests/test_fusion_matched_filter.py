"""Matched filter: literal Algorithm 1 and the fast back-projection agree; d* is right."""

from __future__ import annotations

import numpy as np
import pytest

from fixtures.point_targets import PointTarget, point_target_cube
from metamoran.fusion.contour import Contour
from metamoran.fusion.matched_filter import depth_grid, matched_filter, matched_filter_literal
from metamoran.fusion.template import (
    elevation_zero_channels,
    static_channel_data,
    synthesize_template,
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
