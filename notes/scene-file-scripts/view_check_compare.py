"""The camera-view warning before and after 86f21e3 (session 19 review): the old
undistorted pinhole (written out below) against `_in_camera_view`, which projects with
`sim.camera.project_points` (the rig's model with its distortion).

PYTHONPATH=src python notes/scene-file-scripts/view_check_compare.py
Printed: each placement where the two differ, then the counts (session 19: 1440 cases,
59 differ, all old False / new True).
"""
import numpy as np

from metamoran.sim.scenarios import scene_camera
from metamoran.sim.scene import Scene
from metamoran.sim.scene_file.checks import _in_camera_view, footprint_m
from metamoran.sim.scene_file.spec import PlacedObject

camera, extrinsics = scene_camera(Scene(objects=()))


def undistorted_pinhole(corners_m):
    points = np.vstack([corners_m, corners_m.mean(axis=0)])
    cam = extrinsics.radar_to_camera(np.column_stack([points, np.zeros(len(points))]))
    ahead = cam[:, 2] > 0
    column = camera.K[0, 0] * cam[ahead, 0] / cam[ahead, 2] + camera.K[0, 2]
    return bool(np.any((column >= 0) & (column <= camera.width - 1)))


n = differ = 0
for kind in ("car", "person", "stop sign", "tree"):
    for azimuth_deg in np.arange(25.0, 40.0, 0.25):
        for range_m in (3, 5, 10, 20, 40, 80):
            a = np.radians(azimuth_deg)
            corners = footprint_m(PlacedObject(kind, (range_m * np.sin(a), range_m * np.cos(a))))
            old, new = undistorted_pinhole(corners), _in_camera_view(corners, camera, extrinsics)
            n += 1
            if old != new:
                differ += 1
                print(kind, azimuth_deg, range_m, "old", old, "new", new)
print(n, "cases,", differ, "differ")
