"""Simulate one scenario scene, or a scene file's, as a capture: written as a bundle, or
held in memory.

:func:`simulate_products` is the one implementation: it builds the scene
(:mod:`metamoran.sim.scenarios`, or :mod:`metamoran.sim.scene_file` for a scene placed
by hand), the radar frames (:mod:`metamoran.sim.radar_signal`),
the camera render, segmentation and monocular depth (sim-camera's
:mod:`~metamoran.sim.camera` and :mod:`~metamoran.sim.vision_errors`), a VLP-16 sweep
(:mod:`~metamoran.sim.lidar`) and the ground truth (:func:`object_truth`).

- :func:`simulate_capture` writes them with
  :func:`metamoran.io.bundle.write_capture_bundle` (temporary folder renamed into
  place); the radar part is exactly the TI MMWCAS files plus ``*.mmwave.json``. This is
  what ``metamoran simulate`` writes.
- :func:`simulated_capture` returns the :class:`~metamoran.types.Capture` that
  :func:`metamoran.io.capture.load_capture` reads back from that bundle, without the
  disk round trip (PNG, RLE, MMWCAS chip files) and, optionally, with only the frames
  and products a consumer reads (the evaluation: frame 1, and no camera render for the
  radar-only experiments). The values are identical (``tests/test_eval_simulation.py``).
"""

from __future__ import annotations

from dataclasses import dataclass
from os import PathLike
from pathlib import Path

import numpy as np

from ..radar.array import AntennaArray, mmwcas_array
from ..radar.config import RadarConfig
from ..types import OBJECT_LABELS, CameraModel, Capture, Extrinsics, ObjectTruth, Segmentation
from .radar_signal import simulate_scene
from .scenarios import make_scene, scene_camera, scene_config
from .scene import Scene, SceneObject
from .scene_file import SceneSpec, scene_from_spec

__all__ = [
    "simulate_capture",
    "simulated_capture",
    "simulate_products",
    "SimulatedProducts",
    "SimulatedFrames",
    "object_truth",
    "bystander_truths",
    "N_FRAMES",
    "PROCESSED_FRAME",
    "BAD_FIRST_FRAME_LOOPS",
]

N_FRAMES = 2
"""Frames per simulated capture: frame 0 (bad, as on a TDA2 card) and frame 1."""

BAD_FIRST_FRAME_LOOPS = 0.5
"""Fraction of frame 0's loops left zero: the TDA2 capture card's first frame is often
incomplete (DMA start-up; TI's processing scripts skip it, REFERENCE.md §1). Frame 1,
the one ``capture.json`` names, is complete."""

PROCESSED_FRAME = 1
"""The frame ``capture.json`` names (``radar.frame``) and the pipeline processes."""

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


def bystander_truths(
    scenario: str, *, seed: int, index: int = 0, ids: tuple[int, ...] | None = None,
) -> tuple[ObjectTruth, ...]:
    """Ground truth of the scene's *other* cars, persons and stop signs.

    ``truth.json`` (CAPTURE_FORMAT.md) holds the scene's objects of interest only: the
    paper scores one target per capture. The parked cars and bystanders of the sites are
    segmented with the same labels, and ``metamoran run`` ranges them too; this gives
    their truth for the evaluation, from the same scene and at the same instant as
    :func:`simulate_products`' truth (the middle of frame :data:`PROCESSED_FRAME`).

    Parameters
    ----------
    scenario, seed, index
        The scene, as for :func:`simulate_products`.
    ids : tuple of int, optional
        Only these instance ids (default: every such object).

    Returns
    -------
    tuple of ObjectTruth
        :func:`object_truth` of each object with a label in
        :data:`metamoran.types.OBJECT_LABELS` that is not of interest.
    """
    scene = make_scene(scenario, seed=seed, index=index)
    time_s = _processed_frame_mid_s(scene_config(scene))
    return tuple(
        object_truth(scene, o, time_s=time_s) for o in scene.objects
        if o.label in OBJECT_LABELS and not o.of_interest
        and (ids is None or o.instance_id in ids))


def _processed_frame_mid_s(config: RadarConfig) -> float:
    """Middle of the processed frame, seconds after frame 0 starts: the instant the
    truth is given at (moving objects have moved since t = 0)."""
    return PROCESSED_FRAME * config.frame_period_s + 0.5 * config.n_loops * config.loop_period_s


@dataclass(frozen=True)
class SimulatedProducts:
    """Everything one simulated scene gives a capture, before it is written.

    Parameters
    ----------
    scenario : str
        The scenario's name, or the scene file's (:attr:`SceneSpec.name`).
    seed, index : int
        The scene's identity (:func:`metamoran.sim.scenarios.make_scene`).
    config : RadarConfig
        The radar configuration; ``n_frames`` is the capture's frame count
        (:data:`N_FRAMES` by default).
    frames : ndarray of complex64, shape (n_kept, loops, tx, rx, samples)
        Int16-valued ADC counts of frames ``frame_numbers``, TX-id order.
    frame_numbers : tuple of int
        Which of the capture's ``config.n_frames`` frames ``frames`` holds.
    camera : CameraModel
    extrinsics : Extrinsics
    image : ndarray of uint8 (H, W, 3) or None
        None for a camera that failed (radar-only) or was not rendered.
    segmentation : Segmentation or None
    mono_depth_m : ndarray of float32 (H, W) or None
    lidar_m : ndarray of float32 (N, 3) or None
    truth : tuple of ObjectTruth
        The objects of interest, at the middle of the processed frame.
    """

    scenario: str
    seed: int
    index: int
    config: RadarConfig
    frames: np.ndarray
    frame_numbers: tuple[int, ...]
    camera: CameraModel
    extrinsics: Extrinsics
    image: np.ndarray | None
    segmentation: Segmentation | None
    mono_depth_m: np.ndarray | None
    lidar_m: np.ndarray | None
    truth: tuple[ObjectTruth, ...]


class SimulatedFrames:
    """In-memory :class:`~metamoran.types.FrameSource` of a simulated capture.

    Holds the frames that were simulated (``frame_numbers``) of a capture of
    ``n_frames`` frames; asking for one that was not simulated raises ``ValueError``.
    ``frame(i)`` returns a copy, complex64 (loops, tx, rx, samples), TX-id order, as
    :meth:`metamoran.io.mmwcas.MmwcasFrames.frame` does.
    """

    def __init__(self, frames: np.ndarray, frame_numbers: tuple[int, ...], n_frames: int):
        if len(frames) != len(frame_numbers):
            raise ValueError(f"{len(frames)} frames for frame numbers {frame_numbers}")
        self._position_of = {int(f): k for k, f in enumerate(frame_numbers)}
        self._frames = frames
        self._n_frames = int(n_frames)

    @property
    def n_frames(self) -> int:
        return self._n_frames

    def frame(self, index: int) -> np.ndarray:
        """Frame ``index``, complex64 (loops, tx, rx, samples), TX-id order (a copy)."""
        if isinstance(index, bool) or not isinstance(index, int | np.integer):
            raise TypeError(f"frame index must be an integer, got {type(index).__name__}")
        if int(index) not in self._position_of:
            raise ValueError(f"frame {index} was not simulated (simulated: "
                             f"{sorted(self._position_of)} of 0..{self._n_frames - 1})")
        return self._frames[self._position_of[int(index)]].copy()

    def __len__(self) -> int:
        return self._n_frames


def simulate_products(
    scenario: str | SceneSpec,
    *,
    seed: int,
    index: int = 0,
    camera: bool | None = None,
    image: bool = True,
    lidar: bool = True,
    frames: tuple[int, ...] | None = None,
    n_frames: int = N_FRAMES,
) -> SimulatedProducts:
    """Simulate scene ``index`` of ``scenario``: radar frames, camera products, lidar,
    truth.

    Parameters
    ----------
    scenario : str or SceneSpec
        A name of :data:`metamoran.sim.scenarios.SCENARIOS`, or a scene file
        (:func:`metamoran.sim.scene_file.read_scene_file`).
    seed : int
        Seed of the scene, noise, camera and vision errors.
    index : int
        Scene number within the scenario (for a scene file: another draw of the same
        placement, its own phases, gait, site clutter and noise).
    camera : bool, optional
        Render the camera image, segmentation and monocular depth. Default: True except
        for ``radar-only`` (the camera-failure mode of paper Sec. 7.2) and a scene file
        with ``"camera": false``. The camera model and extrinsics are always given.
    image : bool
        With the camera, shade the RGB image too. False: segmentation and monocular
        depth only (identical, :func:`metamoran.sim.camera.render` ``shade``), for
        consumers that never look at the pixels.
    lidar : bool
        Simulate the VLP-16 sweep.
    frames : tuple of int, optional
        Radar frames to compute, of the capture's ``n_frames`` (default: all).
    n_frames : int
        Frames in the capture (:data:`N_FRAMES` by default; more for the moving
        detector's frame integration, ``metamoran run --moving-frames``). Frames 0 and 1
        are bit-identical whatever the number (each frame has its own noise stream).

    Returns
    -------
    SimulatedProducts

    Notes
    -----
    Each product has its own random stream (radar noise, camera, lidar), seeded by
    ``(seed, index, stream)``, so leaving the camera or lidar out, or computing only
    some frames (:func:`~metamoran.sim.radar_signal.simulate_frames` ``keep_frames``),
    leaves every other product bit-identical. Frames: frame 0 half empty as a TDA2
    card's first frame often is; frame :data:`PROCESSED_FRAME` is complete. The radar
    is ideally calibrated (no channel mismatch).
    """
    n_frames = _checked_n_frames(n_frames)
    scene, name, camera_default = _scene_of(scenario, seed=seed, index=index)
    config = scene_config(scene).with_(n_frames=n_frames)
    array = mmwcas_array()
    lost_loops = int(config.n_loops * BAD_FIRST_FRAME_LOOPS)
    kept = tuple(range(n_frames)) if frames is None else tuple(int(f) for f in frames)
    cube = simulate_scene(scene, config=config, array=array, n_frames=n_frames,
                          seed=_stream_seed(seed, index, 1),
                          empty_leading_loops=(lost_loops, 0), keep_frames=kept)
    camera_model, extrinsics = scene_camera(scene)
    use_camera = camera_default if camera is None else bool(camera)
    shade = bool(image)
    rgb = segmentation = mono_depth = None
    if use_camera:
        rgb, segmentation, mono_depth = _camera_products(scene, camera_model, extrinsics,
                                                         seed=_stream_seed(seed, index, 2),
                                                         shade=shade)
        mono_depth = np.asarray(mono_depth, dtype=np.float32)
    lidar_m = None
    if lidar:
        from .lidar import simulate_lidar

        lidar_m = simulate_lidar(scene, rng=np.random.default_rng(_stream_seed(seed, index, 3)),
                                 azimuth_fov_deg=120.0)
        lidar_m = np.asarray(lidar_m, dtype=np.float32)
    frame_mid_s = _processed_frame_mid_s(config)
    truth = tuple(object_truth(scene, o, time_s=frame_mid_s) for o in scene.objects
                  if o.of_interest)
    return SimulatedProducts(
        scenario=name, seed=int(seed), index=int(index), config=config, frames=cube,
        frame_numbers=kept, camera=camera_model, extrinsics=extrinsics, image=rgb,
        segmentation=segmentation, mono_depth_m=mono_depth, lidar_m=lidar_m, truth=truth,
    )


def simulate_capture(
    scenario: str | SceneSpec,
    out_dir: str | PathLike,
    *,
    seed: int,
    index: int = 0,
    camera: bool | None = None,
    lidar: bool = True,
    n_frames: int = N_FRAMES,
) -> Path:
    """Simulate scene ``index`` of ``scenario`` and write its capture bundle.

    Parameters
    ----------
    scenario : str or SceneSpec
        A name of :data:`metamoran.sim.scenarios.SCENARIOS`, or a scene file
        (:func:`metamoran.sim.scene_file.read_scene_file`).
    out_dir : path-like
        Bundle directory (created atomically; an existing one is replaced when done).
    seed : int
        Seed of the scene, noise, camera and vision errors.
    index : int
        Scene number within the scenario.
    camera : bool, optional
        Write the camera image, segmentation and monocular depth. Default: True except
        for ``radar-only`` (the camera-failure mode of paper Sec. 7.2) and a scene file
        with ``"camera": false``.
    lidar : bool
        Write the VLP-16 sweep ``lidar.npy``.
    n_frames : int
        Radar frames in the capture (:data:`N_FRAMES`: the bad first frame and the
        processed one; more for ``metamoran run --moving-frames``).

    Returns
    -------
    Path
        ``out_dir``.

    Notes
    -----
    The products of :func:`simulate_products` (all ``n_frames`` frames);
    ``capture.json`` selects frame :data:`PROCESSED_FRAME`. The radar is ideally
    calibrated (no channel mismatch), so no ``radar_calibration.json`` is written.
    """
    from ..io.bundle import write_capture_bundle

    products = simulate_products(scenario, seed=seed, index=index, camera=camera,
                                 lidar=lidar, n_frames=n_frames)
    frames = products.frames
    # the cube already holds int16 ADC words: hand them over as (I, Q) int16 pairs
    frames_iq = np.stack([frames.real, frames.imag], axis=-1).astype(np.int16)
    return write_capture_bundle(
        out_dir, config=products.config, frames=frames_iq, camera=products.camera,
        image=products.image, extrinsics=products.extrinsics,
        segmentation=products.segmentation, mono_depth_m=products.mono_depth_m,
        lidar_m=products.lidar_m, truth=products.truth, frame_index=PROCESSED_FRAME,
    )


def simulated_capture(
    scenario: str | SceneSpec,
    *,
    seed: int,
    index: int = 0,
    camera: bool | None = None,
    image: bool = True,
    lidar: bool = True,
    frames: tuple[int, ...] | None = (PROCESSED_FRAME,),
    n_frames: int = N_FRAMES,
) -> Capture:
    """The :class:`~metamoran.types.Capture` of a simulated scene, built in memory.

    Parameters
    ----------
    scenario, seed, index, camera, lidar, n_frames
        As in :func:`simulate_capture`.
    image : bool
        With the camera, shade the RGB image (False: ``image`` is None, everything
        else unchanged; :func:`simulate_products`).
    frames : tuple of int, optional
        Radar frames to simulate (default: only :data:`PROCESSED_FRAME`, the one the
        pipeline reads; None: all ``n_frames``).

    Returns
    -------
    Capture
        ``root`` is a descriptive non-existent path (``<simulated ...>``); ``frames`` a
        :class:`SimulatedFrames`. Every field equals what
        :func:`metamoran.io.capture.load_capture` reads from the bundle
        :func:`simulate_capture` writes for the same arguments (each frame that was
        simulated, bit for bit), as ``tests/test_eval_simulation.py`` checks.

    Notes
    -----
    Saves the bundle's write and read: the PNG encoding and decoding of the image, the
    RLE of every mask, the MMWCAS chip files (12-25 MB), and, with the default
    ``frames``, the signal and quantisation of frame 0.
    """
    products = simulate_products(scenario, seed=seed, index=index, camera=camera,
                                 image=image, lidar=lidar, frames=frames, n_frames=n_frames)
    root = Path(f"<simulated {products.scenario} seed={int(seed)} index={int(index)}>")
    return Capture(
        root=root, config=products.config, array=mmwcas_array(),
        frames=SimulatedFrames(products.frames, products.frame_numbers,
                               products.config.n_frames),
        frame_index=PROCESSED_FRAME, camera=products.camera, image=products.image,
        extrinsics=products.extrinsics, segmentation=products.segmentation,
        mono_depth_m=products.mono_depth_m, lidar_m=products.lidar_m, truth=products.truth,
    )


def _scene_of(scenario: str | SceneSpec, *, seed: int, index: int) -> tuple[Scene, str, bool]:
    """The scene of a scenario name or a scene file, its name, and whether its camera
    works by default (not for ``radar-only``, nor for a file saying ``"camera": false``)."""
    if isinstance(scenario, SceneSpec):
        return scene_from_spec(scenario, seed=seed, index=index), scenario.name, scenario.camera
    return make_scene(scenario, seed=seed, index=index), scenario, scenario != "radar-only"


def _checked_n_frames(n_frames: int) -> int:
    """``n_frames`` of a simulated capture: an integer holding the processed frame."""
    if isinstance(n_frames, bool) or not isinstance(n_frames, int | np.integer) or (
            n_frames <= PROCESSED_FRAME):
        raise ValueError(f"n_frames: expected an integer >= {PROCESSED_FRAME + 1} (frame "
                         f"{PROCESSED_FRAME} is the processed one), found {n_frames!r}")
    return int(n_frames)


def _stream_seed(seed: int, index: int, stream: int) -> list[int]:
    """Independent random streams per product (noise, camera, lidar) of one scene."""
    return [int(seed), int(index), 0xB0DE, stream]


def _camera_products(scene: Scene, camera_model, extrinsics, *, seed: list[int],
                     shade: bool = True):
    """Render the scene (the RGB image only when ``shade``), then segmentation and
    monocular depth with realistic errors."""
    from .camera import render
    from .vision_errors import mono_depth_with_errors, segmentation_with_errors

    rng = np.random.default_rng(seed)
    frame = render(scene, camera_model, extrinsics, rng=rng, shade=shade)
    labels = {k: v for k, v in frame.labels.items() if v != "ground"}
    segmentation = segmentation_with_errors(frame.instance_map, labels, rng=rng)
    mono_depth = mono_depth_with_errors(frame.z_depth_m, frame.instance_map, labels, rng=rng)
    return frame.rgb, segmentation, mono_depth
