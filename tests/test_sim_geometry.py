"""Ray casting and surface sampling of the simulator's primitives."""

from __future__ import annotations

import numpy as np
import pytest

from metamoran.sim import geometry as g
from metamoran.sim.geometry.rays import _primitive_bounds


def _unit(v):
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def test_box_face_distance_and_normal():
    box = g.Box([0.0, 10.0, 0.0], (2.0, 1.0, 1.0), 0.0)  # length 2 m along y
    t = box.intersect(np.zeros(3), _unit([[0, 1, 0], [0, 1, 0.2], [0, -1, 0]]))
    assert t[0] == pytest.approx(9.0)
    assert np.isinf(t[1])  # passes above: at y=9 it is at z=1.8 > 0.5
    assert np.isinf(t[2])
    normal = box.normal_at(np.array([[0.0, 9.0, 0.1]]))
    np.testing.assert_allclose(normal, [[0, -1, 0]], atol=1e-12)


def test_rotated_box_matches_geometry():
    # A 2 x 2 box turned 45 degrees shows a corner at 10 - sqrt(2).
    box = g.Box([0.0, 10.0, 0.0], (2.0, 2.0, 2.0), np.pi / 4)
    t = box.intersect(np.zeros(3), np.array([[0.0, 1.0, 0.0]]))
    assert t[0] == pytest.approx(10 - np.sqrt(2))


def test_ray_from_inside_box_hits_exit_face():
    box = g.Box([0.0, 0.0, 0.0], (2.0, 2.0, 2.0))
    assert box.intersect(np.zeros(3), np.array([[1.0, 0.0, 0.0]]))[0] == pytest.approx(1.0)


def test_cylinder_side_and_caps():
    cyl = g.Cylinder([0.0, 10.0, -1.0], 0.5, 2.0)
    dirs = _unit([[0, 1, 0], [0, 1, 0.5], [0.1, 1, 0]])
    t = cyl.intersect(np.zeros(3), dirs)
    assert t[0] == pytest.approx(9.5)
    assert np.isinf(t[1])
    # Ray from above straight down onto the top cap.
    t_down = cyl.intersect(np.array([0.0, 10.0, 5.0]), np.array([[0.0, 0.0, -1.0]]))
    assert t_down[0] == pytest.approx(4.0)
    np.testing.assert_allclose(cyl.normal_at(np.array([[0.0, 10.0, 1.0]])), [[0, 0, 1]])
    np.testing.assert_allclose(cyl.normal_at(np.array([[0.0, 9.5, 0.0]])), [[0, -1, 0]])


def test_sphere_and_ground():
    sphere = g.Sphere([0.0, 5.0, 0.0], 1.0)
    assert sphere.intersect(np.zeros(3), np.array([[0, 1.0, 0]]))[0] == pytest.approx(4.0)
    ground = g.GroundPlane(-1.5)
    t = ground.intersect(np.zeros(3), _unit([[0, 1, -1], [0, 1, 1]]))
    assert t[0] == pytest.approx(1.5 * np.sqrt(2))
    assert np.isinf(t[1])


def test_plate_bounds_of_rectangle():
    plate = g.Plate([0.0, 10.0, 0.0], [0, -1, 0], 2.0, 1.0)  # width along x
    x_edge = np.arctan(0.99 / 10.0)
    dirs = np.array([
        [np.sin(x_edge), np.cos(x_edge), 0.0],
        [np.sin(np.arctan(1.01 / 10)), np.cos(np.arctan(1.01 / 10)), 0.0],
        _unit([0, 10, 0.49]),
        _unit([0, 10, 0.51]),
    ])
    t = plate.intersect(np.zeros(3), dirs)
    assert np.isfinite(t[0]) and np.isinf(t[1]) and np.isfinite(t[2]) and np.isinf(t[3])
    # Two-sided: hit from behind too.
    assert plate.intersect(np.array([0, 20.0, 0]), np.array([[0, -1.0, 0]]))[0] == 10.0


def test_octagon_area_and_extent():
    sign = g.Disc([0.0, 0.0, 0.0], [0, -1, 0], 0.381, n_sides=8)
    samples = g.surface_points((sign,), 0.01)
    side_m = 0.762 / (1 + np.sqrt(2))
    assert samples.area_m2.sum() == pytest.approx(2 * (1 + np.sqrt(2)) * side_m**2)
    # Flat sides at 0.381 (bottom, sides), corners further out at 0.381 / cos(22.5 deg).
    pts = samples.points_m
    assert np.abs(pts[:, 0]).max() <= 0.381 + 1e-9
    assert np.linalg.norm(pts[:, [0, 2]], axis=1).max() > 0.40


def test_surface_points_areas_and_normals():
    box = g.Box([1.0, 2.0, 3.0], (4.0, 2.0, 1.0), 0.7)
    samples = g.surface_points((box,), 0.1)
    assert samples.area_m2.sum() == pytest.approx(2 * (4 * 2 + 4 * 1 + 2 * 1))
    # Every point lies on the surface (ray from outside along -normal hits it there).
    origins = samples.points_m + samples.normals * 0.5
    t = box.intersect(origins, -samples.normals)
    np.testing.assert_allclose(t, 0.5, atol=1e-9)
    np.testing.assert_allclose(box.normal_at(samples.points_m), samples.normals, atol=1e-9)


def test_surface_points_drop_buried_faces():
    car = g.car_surfaces([0.0, 10.0, -1.0], 0.0)
    samples = g.surface_points(car, 0.05)
    body, cabin = car
    assert not np.any(body.contains(samples.points_m))
    assert not np.any(cabin.contains(samples.points_m))
    # The cabin floor lies on the body top: it is not inside, but its interior part
    # touches the body; total area is below the sum of the two boxes' areas.
    full = sum(g.surface_points((p,), 0.05).area_m2.sum() for p in car)
    assert samples.area_m2.sum() <= full


def test_composite_dimensions():
    ground_z = -1.2
    car = g.car_surfaces([0.0, 20.0, ground_z], np.pi / 2)
    low, high = _primitive_bounds(car)
    np.testing.assert_allclose(high - low, [4.5, 1.8, 1.5 - 0.15], atol=1e-9)
    assert high[2] == pytest.approx(ground_z + 1.5)
    person = g.person_surfaces([0.0, 5.0, ground_z])
    low, high = _primitive_bounds(person)
    assert high[2] - ground_z == pytest.approx(1.75)
    assert high[0] - low[0] == pytest.approx(0.5, abs=0.01)
    sign = g.stop_sign_surfaces([0.0, 5.0, ground_z])
    plate_low, plate_high = sign[0].bounds()
    assert plate_low[2] - ground_z == pytest.approx(2.1 - (0.381 / np.cos(np.pi / 8) - 0.381))
    for builder in (
        g.facade_surfaces([0, 30, ground_z]),
        g.fence_surfaces([-5, 10, ground_z], [5, 12, ground_z]),
        g.lamp_post_surfaces([3, 8, ground_z]),
        g.tree_surfaces([-4, 15, ground_z]),
        g.cart_surfaces([0, 6, ground_z]),
    ):
        assert len(builder) >= 1
        assert len(g.surface_points(builder, 0.2).points_m) > 0


def test_cast_rays_nearest_object_and_culling_equivalence():
    rng = np.random.default_rng(0)
    objects = [
        g.car_surfaces([0.0, 15.0, -1.0], 0.3),
        g.person_surfaces([0.5, 10.0, -1.0]),
        g.facade_surfaces([0.0, 30.0, -1.0]),
        (g.GroundPlane(-1.0),),
    ]
    # Enough rays (> 4096) for the sorted-band acceleration to be used.
    dirs = _unit(rng.normal(size=(20000, 3)) * [0.3, 1, 0.1] + [0, 3, 0])
    t, idx = g.cast_rays(objects, np.zeros(3), dirs)
    # Brute force: every primitive, no culling.
    brute = np.stack([
        np.min([p.intersect(np.zeros(3), dirs) for p in prims], axis=0) for prims in objects
    ])
    np.testing.assert_allclose(t, brute.min(axis=0))
    hit = np.isfinite(t)
    np.testing.assert_array_equal(idx[hit], brute.argmin(axis=0)[hit])
    assert np.all(idx[~hit] == -1)
    assert {0, 1, 2, 3} <= set(idx.tolist())
    # The person stands in front of the car: a ray at its torso hits it, not the car.
    t_p, idx_p = g.cast_rays(objects, np.zeros(3), _unit([[0.5, 10.0, 0.0]]))
    assert idx_p[0] == 1 and t_p[0] < 10.1


def test_cast_rays_parallel_and_per_ray_origins_match_brute_force():
    rng = np.random.default_rng(1)
    objects = [
        g.car_surfaces([0.0, 15.0, -1.0], 0.3),
        g.tree_surfaces([3.0, 12.0, -1.0]),
        g.stop_sign_surfaces([-2.0, 10.0, -1.0]),
    ]
    points = np.column_stack([
        rng.uniform(-8, 8, 30000), rng.uniform(5, 25, 30000), np.full(30000, -1.0)
    ])
    sun = _unit([-0.4, -0.3, 0.85])
    t, idx = g.cast_rays(objects, points, sun)
    brute = np.stack([
        np.min([p.intersect(points, sun) for p in prims], axis=0) for prims in objects
    ])
    np.testing.assert_allclose(t, brute.min(axis=0))
    assert np.isfinite(t).sum() > 100  # some points are in shadow
    # General rays (per-ray origins and directions) take the unsorted path.
    dirs = np.broadcast_to(sun, points.shape).copy()
    t_general, idx_general = g.cast_rays(objects, points, dirs)
    np.testing.assert_array_equal(t_general, t)
    np.testing.assert_array_equal(idx_general, idx)


def test_bad_arguments():
    with pytest.raises(ValueError):
        g.Box([0, 0], (1, 1, 1))
    with pytest.raises(ValueError):
        g.Cylinder([0, 0, 0], -1.0, 1.0)
    with pytest.raises(ValueError):
        g.surface_points((g.GroundPlane(0.0),), 0.1)
