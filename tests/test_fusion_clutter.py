"""CLEAN: strong off-span reflectors are cancelled deeply; in-span peaks are untouched."""

from __future__ import annotations

import numpy as np

from fixtures.point_targets import PointTarget, point_target_cube
from metamoran.fusion.clutter import cancel_clutter
from metamoran.fusion.geometry import AngularSpan
from metamoran.fusion.heatmap import range_azimuth_heatmap
from metamoran.fusion.template import elevation_zero_channels, static_channel_data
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
