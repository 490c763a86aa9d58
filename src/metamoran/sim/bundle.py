"""Assemble one simulated capture bundle (CAPTURE_FORMAT.md) from a scenario scene.

:func:`simulate_capture` builds the scene (:mod:`metamoran.sim.scenarios`), the radar
frames (:mod:`metamoran.sim.radar_signal`), the camera render, segmentation and
monocular depth (sim-camera's :mod:`~metamoran.sim.camera` and
:mod:`~metamoran.sim.vision_errors`), a VLP-16 sweep (:mod:`~metamoran.sim.lidar`) and
the ground truth (:func:`object_truth`), and writes them with
:func:`metamoran.io.bundle.write_capture_bundle` (temporary folder renamed into place).
The radar part is exactly the TI MMWCAS files plus ``*.mmwave.json``.
"""

from __future__ import annotations

from os import PathLike
from pathlib import Path

import numpy as np

from ..radar.array import AntennaArray, mmwcas_array
from ..types import ObjectTruth
from .radar_signal import simulate_scene
from .scenarios import make_scene, scene_camera, scene_config
from .scene import Scene, SceneObject

__all__ = ["simulate_capture", "object_truth", "N_FRAMES", "BAD_FIRST_FRAME_LOOPS"]

N_FRAMES = 2
"""Frames per simulated capture: frame 0 (bad, as on a TDA2 card) and frame 1."""

BAD_FIRST_FRAME_LOOPS = 0.5
"""Fraction of frame 0's loops left zero: the TDA2 capture card's first frame is often
incomplete (DMA start-up; TI's processing scripts skip it, REFERENCE.md §1). Frame 1,
the one ``capture.json`` names, is complete."""

_TRUTH_SPACING_M = 0.04
"""Surface sampling used to find an object's nearest visible point (4 cm: finer than the
4.2 cm range bins of the finest configuration)."""

_LOS_BLOCKED_FRACTION = 0.02
"""An object counts as partly occluded (``los = false``) when more than 2 % of its
radar-visible surface is hidden behind other objects."""


def object_truth(
    scene: Scene,
    obj: SceneObject,
    *,
    array: AntennaArray | None = None,
    tolerance_m: float = 0.02,
    time_s: float = 0.0,
) -> ObjectTruth:
    """Ground truth of one object of interest as seen from the radar.

    Parameters
    ----------
    scene : Scene
        The whole scene (other objects may hide parts of ``obj``).
    obj : SceneObject
        The object of interest.
    array : AntennaArray, optional
        Unused except for documentation symmetry; the radar origin is the array centre.
    tolerance_m : float
        A surface point is visible when the first hit along the ray from the radar
        origin lies within this distance of it.
    time_s : float
        Time after the scene's reference instant (the start of frame 0) at which the
        truth is wanted; a moving object's depth is advanced by its radial velocity
        times ``time_s`` (exact for motion along the line of sight, and within
        |v|^2 t^2 / (2 R) of the exact value otherwise: < 1 cm for 15 m/s, 0.15 s, 60 m).

    Returns
    -------
    ObjectTruth
        ``depth_m`` = range from the radar origin to the nearest surface point seen by
        the radar (CAPTURE_FORMAT.md, the paper's d*), ``azimuth_deg`` the span of the
        visible surface, ``los`` False when more than 2 % of the self-visible surface is
        hidden by other objects, ``velocity_mps`` the radial velocity of the object's
        centre (positive away). ``extra``: ``distance_m`` (footprint centre),
        ``visible_fraction``, ``rcs_dbsm`` (incoherent total of its scatterers), ``time_s``.
    """
    from .geometry import cast_rays, surface_points

    del array
    samples = surface_points(obj.primitives, _TRUTH_SPACING_M)
    points = samples.points_m
    distance = np.linalg.norm(points, axis=1)
    directions = points / distance[:, None]
    primitives = [tuple(o.primitives) for o in scene.objects]
    own = next(k for k, o in enumerate(scene.objects) if o is obj)
    t_all, hit_all = cast_rays(primitives, np.zeros(3), directions)
    t_own, _ = cast_rays([primitives[own]], np.zeros(3), directions)
    self_visible = t_own >= distance - tolerance_m
    visible = self_visible & (t_all >= distance - tolerance_m)
    hidden_by_other = self_visible & ~visible
    n_self = max(int(self_visible.sum()), 1)
    blocked_fraction = float(hidden_by_other.sum()) / n_self
    chosen = visible if visible.any() else self_visible
    if not chosen.any():
        chosen = np.ones(len(points), bool)
    depth = float(distance[chosen].min())
    azimuth = np.degrees(np.arctan2(points[chosen, 0], points[chosen, 1]))
    centre = np.mean(points, axis=0)
    radial = float(obj.velocity_mps @ (centre / np.linalg.norm(centre)))
    depth += radial * float(time_s)
    rcs = obj.scatterers.total_rcs_dbsm if obj.scatterers is not None else float("-inf")
    return ObjectTruth(
        id=obj.instance_id, label=obj.label, depth_m=depth,
        los=bool(blocked_fraction <= _LOS_BLOCKED_FRACTION),
        moving=bool(np.linalg.norm(obj.velocity_mps) > 0), velocity_mps=radial,
        azimuth_deg=(float(azimuth.min()), float(azimuth.max())),
        extra={"distance_m": float(np.hypot(centre[0], centre[1])),
               "visible_fraction": float(visible.sum()) / n_self,
               "rcs_dbsm": float(rcs), "time_s": float(time_s)},
    )


def simulate_capture(
    scenario: str,
    out_dir: str | PathLike,
    *,
    seed: int,
    index: int = 0,
    camera: bool | None = None,
    lidar: bool = True,
) -> Path:
    """Simulate scene ``index`` of ``scenario`` and write its capture bundle.

    Parameters
    ----------
    scenario : str
        A name of :data:`metamoran.sim.scenarios.SCENARIOS`.
    out_dir : path-like
        Bundle directory (created atomically; an existing one is replaced when done).
    seed : int
        Seed of the scene, noise, camera and vision errors.
    index : int
        Scene number within the scenario.
    camera : bool, optional
        Write the camera image, segmentation and monocular depth. Default: True except
        for ``radar-only`` (the camera-failure mode of paper Sec. 6.2).
    lidar : bool
        Write the VLP-16 sweep ``lidar.npy``.

    Returns
    -------
    Path
        ``out_dir``.

    Notes
    -----
    Frames: :data:`N_FRAMES` frames, the first one half empty as a TDA2 card's first
    frame often is; ``capture.json`` selects frame 1. The radar is ideally calibrated
    (no channel mismatch), so no ``radar_calibration.json`` is written.
    """
    from ..io.bundle import write_capture_bundle

    scene = make_scene(scenario, seed=seed, index=index)
    config = scene_config(scene).with_(n_frames=N_FRAMES)
    array = mmwcas_array()
    lost_loops = int(config.n_loops * BAD_FIRST_FRAME_LOOPS)
    frames = simulate_scene(scene, config=config, array=array, n_frames=N_FRAMES,
                            seed=_stream_seed(seed, index, 1),
                            empty_leading_loops=(lost_loops, 0))
    camera_model, extrinsics = scene_camera(scene)
    use_camera = (scenario != "radar-only") if camera is None else bool(camera)
    image = segmentation = mono_depth = None
    if use_camera:
        image, segmentation, mono_depth = _camera_products(scene, camera_model, extrinsics,
                                                           seed=_stream_seed(seed, index, 2))
    lidar_m = None
    if lidar:
        from .lidar import simulate_lidar

        lidar_m = simulate_lidar(scene, rng=np.random.default_rng(_stream_seed(seed, index, 3)),
                                 azimuth_fov_deg=120.0)
    # truth at the middle of the processed frame 1 (moving objects have moved since t = 0)
    frame_mid_s = config.frame_period_s + 0.5 * config.n_loops * config.loop_period_s
    truth = [object_truth(scene, o, time_s=frame_mid_s) for o in scene.objects
             if o.of_interest]
    # the cube already holds int16 ADC words: hand them over as (I, Q) int16 pairs
    frames_iq = np.stack([frames.real, frames.imag], axis=-1).astype(np.int16)
    return write_capture_bundle(
        out_dir, config=config, frames=frames_iq, camera=camera_model, image=image,
        extrinsics=extrinsics, segmentation=segmentation, mono_depth_m=mono_depth,
        lidar_m=lidar_m, truth=truth, frame_index=1,
    )


def _stream_seed(seed: int, index: int, stream: int) -> list[int]:
    """Independent random streams per product (noise, camera, lidar) of one scene."""
    return [int(seed), int(index), 0xB0DE, stream]


def _camera_products(scene: Scene, camera_model, extrinsics, *, seed: list[int]):
    """Render the scene, then segmentation and monocular depth with realistic errors."""
    from .camera import render
    from .vision_errors import mono_depth_with_errors, segmentation_with_errors

    rng = np.random.default_rng(seed)
    frame = render(scene, camera_model, extrinsics, rng=rng)
    labels = {k: v for k, v in frame.labels.items() if v != "ground"}
    segmentation = segmentation_with_errors(frame.instance_map, labels, rng=rng)
    mono_depth = mono_depth_with_errors(frame.z_depth_m, frame.instance_map, labels, rng=rng)
    return frame.rgb, segmentation, mono_depth
