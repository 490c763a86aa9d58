"""Simulator camera/lidar/vision-error speed (target: 1224 x 1024 render of ~50
primitives in <= 2 s)."""

from __future__ import annotations

import time

import numpy as np

from harness import median_seconds, record
from metamoran.sim import camera as cam
from metamoran.sim import geometry as g
from metamoran.sim import lidar, vision_errors
from metamoran.sim.scene import Scene, SceneObject


def street_scene() -> Scene:
    """Nine objects, 50 primitives: targets, clutter and an occluder."""
    gz = -1.2
    specs = [
        ("car", g.car_surfaces([-2, 20, gz], 0.6), (0.7, 0.1, 0.1)),
        ("person", g.person_surfaces([2, 12, gz]), (0.2, 0.3, 0.6)),
        ("stop sign", g.stop_sign_surfaces([4, 15, gz]), (0.8, 0.05, 0.05)),
        ("building", g.facade_surfaces([0, 45, gz], width_m=40, height_m=12), (0.75, 0.7, 0.6)),
        ("fence", g.fence_surfaces([-15, 30, gz], [15, 30, gz]), (0.5, 0.5, 0.45)),
        ("pole", g.lamp_post_surfaces([-5, 14, gz]), (0.4, 0.4, 0.4)),
        ("tree", g.tree_surfaces([8, 25, gz]), (0.2, 0.45, 0.15)),
        ("cart", g.cart_surfaces([1.7, 10.5, gz]), (0.6, 0.6, 0.65)),
        ("car", g.car_surfaces([6, 35, gz], 1.6), (0.1, 0.2, 0.5)),
    ]
    objects = tuple(
        SceneObject(k + 1, label, prims, color_rgb=colour)
        for k, (label, prims, colour) in enumerate(specs)
    )
    return Scene(objects, ground_z_m=gz)


def _brute_force(surfaces, origin, directions):
    """Literal nearest hit: every primitive against every ray, no culling."""
    t_all = np.stack([
        np.min([p.intersect(origin, directions) for p in prims], axis=0) for prims in surfaces
    ])
    return t_all.min(axis=0), t_all.argmin(axis=0)


def run() -> list[dict]:
    scene = street_scene()
    n_primitives = sum(len(o.primitives) for o in scene.objects)
    camera = cam.default_camera_model()
    extrinsics = cam.default_extrinsics()
    rng = np.random.default_rng(0)
    records = []

    render_s = median_seconds(lambda: cam.render(scene, camera, extrinsics, rng=rng), repeat=3)
    # CPU seconds too: on a shared machine wall time mostly measures the other jobs.
    cpu_start = time.process_time()
    cam.render(scene, camera, extrinsics, rng=rng)
    render_cpu_s = time.process_time() - cpu_start
    records.append(record(
        "sim_camera.render_1224x1024", render_s, target_s=2.0, primitives=n_primitives,
        cpu_s=render_cpu_s,
    ))

    origin, directions, _ = cam.pixel_rays(camera, extrinsics)
    surfaces = [o.primitives for o in scene.objects] + [(g.GroundPlane(scene.ground_z_m),)]
    culled_s = median_seconds(lambda: g.cast_rays(surfaces, origin, directions), repeat=3)
    brute_s = median_seconds(lambda: _brute_force(surfaces, origin, directions), repeat=1)
    records.append(record(
        "sim_camera.cast_rays_1224x1024", culled_s, baseline="no culling (all primitives)",
        baseline_median_s=brute_s, primitives=n_primitives,
    ))

    render = cam.render(scene, camera, extrinsics, rng=rng)
    depth_s = median_seconds(
        lambda: vision_errors.mono_depth_with_errors(
            render.z_depth_m, render.instance_map, render.labels, rng=rng
        ),
        repeat=3,
    )
    records.append(record("sim_camera.mono_depth_with_errors_1224x1024", depth_s))
    seg_s = median_seconds(
        lambda: vision_errors.segmentation_with_errors(
            render.instance_map, render.labels, rng=rng
        ),
        repeat=3,
    )
    records.append(record("sim_camera.segmentation_with_errors_1224x1024", seg_s))
    lidar_s = median_seconds(lambda: lidar.simulate_lidar(scene, rng=rng), repeat=3)
    records.append(record("sim_camera.lidar_vlp16_sweep", lidar_s))
    return records
