"""VLP-16 lidar model of the simulator."""

from __future__ import annotations

import numpy as np
import pytest

from metamoran.sim import geometry as g
from metamoran.sim import lidar
from metamoran.sim.scene import Scene, SceneObject


def _plate_scene(range_m, ground_z_m=-1.5):
    plate = g.Plate([0.0, range_m, 0.3], [0, -1, 0], 2.0, 2.0)
    return Scene((SceneObject(3, "wall", (plate,)),), ground_z_m=ground_z_m)


def test_plate_at_known_range_within_noise():
    rng = np.random.default_rng(0)
    points, ids = lidar.simulate_lidar_labelled(
        _plate_scene(10.0), rng=rng, origin_m=(0.0, 0.0, 0.3), azimuth_fov_deg=60.0
    )
    assert points.dtype == np.float32 and points.shape[1] == 3
    on_plate = points[ids == 3]
    # Plate 2 m wide at 10 m: +-5.71 deg -> 57 azimuth steps of 0.2 deg; 2 m tall around
    # the lidar height: beams at -5 ... +5 deg -> 6 lasers.
    assert len(on_plate) == pytest.approx(57 * 6, abs=6)
    # Range noise is along the ray, so y scatters with ~cos(angle) * 3 cm.
    residual = on_plate[:, 1] - 10.0
    assert abs(residual.mean()) < 0.01
    assert residual.std() == pytest.approx(0.03, rel=0.15)
    assert np.abs(residual).max() < 5 * 0.03
    np.testing.assert_array_less(np.abs(on_plate[:, 0]), 1.0 + 0.01)


def test_no_noise_gives_exact_surface_points_and_beam_elevations():
    points, ids = lidar.simulate_lidar_labelled(
        _plate_scene(20.0), rng=np.random.default_rng(0), range_noise_m=0.0,
        azimuth_fov_deg=20.0, origin_m=(0.0, 0.0, 0.3),
    )
    on_plate = points[ids == 3].astype(np.float64)
    np.testing.assert_allclose(on_plate[:, 1], 20.0, atol=1e-4)
    elevation_deg = np.degrees(
        np.arctan2(on_plate[:, 2] - 0.3, np.hypot(on_plate[:, 0], on_plate[:, 1]))
    )
    np.testing.assert_allclose(np.unique(np.round(elevation_deg, 3)), [-1.0, 1.0])


def test_ground_returns_and_max_range():
    rng = np.random.default_rng(1)
    empty = Scene((), ground_z_m=-1.5)
    points, ids = lidar.simulate_lidar_labelled(empty, rng=rng, range_noise_m=0.0)
    assert np.all(ids == 0)
    np.testing.assert_allclose(points[:, 2], -1.5, atol=1e-4)
    # Downward lasers only, all the way round (1800 azimuths each); the -1 deg laser
    # meets the ground 1.8 m below at 1.8 / sin(1 deg) = 103 m > 100 m: no return, so 7.
    assert len(points) == 7 * 1800
    ranges = np.linalg.norm(points - np.array([0, 0, 0.3]), axis=1)
    assert ranges.max() <= 100.0
    assert ranges.max() < 1.8 / np.sin(np.radians(3.0)) + 0.1
    assert len(lidar.simulate_lidar(empty, rng=rng, include_ground=False)) == 0


def test_density_falls_with_range_as_geometry_says():
    counts = []
    for range_m in (10.0, 30.0):
        scene = Scene(
            (SceneObject(1, "person", g.person_surfaces([0.0, range_m, -1.5])),), ground_z_m=-1.5
        )
        _, ids = lidar.simulate_lidar_labelled(
            scene, rng=np.random.default_rng(2), origin_m=(0.0, 0.0, 0.0), azimuth_fov_deg=40.0
        )
        counts.append(int((ids == 1).sum()))
    # Points on a small object fall roughly as 1 / range^2 (azimuth x elevation spacing).
    assert counts[0] > 5 * counts[1] > 0
    assert counts[1] < 30


def test_occlusion_blocks_far_object():
    ground_z = -1.5
    person = SceneObject(1, "person", g.person_surfaces([0.0, 12.0, ground_z]))
    wall = SceneObject(2, "wall", (g.Plate([0.0, 6.0, 0.0], [0, -1, 0], 4.0, 4.0),))
    _, ids = lidar.simulate_lidar_labelled(
        Scene((person, wall), ground_z_m=ground_z), rng=np.random.default_rng(3),
        origin_m=(0.0, 0.0, 0.0), azimuth_fov_deg=90.0,
    )
    assert (ids == 1).sum() == 0 and (ids == 2).sum() > 0


def test_bad_fov():
    with pytest.raises(ValueError):
        lidar.simulate_lidar(Scene(()), rng=np.random.default_rng(0), azimuth_fov_deg=0.0)
