"""Evaluate one scene: simulate (or load) its bundle, run the pipeline, score it.

:func:`evaluate_scene` is the function the Dask runner ships to its workers. It returns a
JSON-able record whose ``kind`` says which of the paper's experiments it feeds:

``depth``        per object: depth error of Metamoran, naive fusion and monocular at the
                 same point, and the imaging error of each method's point cloud
                 (Sec. 10.1, 10.3); long-range static cars are ``depth`` scenes too.
                 Every :data:`BYSTANDER_SCENE_EVERY`-th simulated depth scene is ranged
                 as ``metamoran run`` ranges by default (every car, person and stop
                 sign) and also carries ``bystanders``: the same scores for the scene's
                 other cars, persons and signs
                 (:func:`metamoran.sim.bundle.bystander_truths`)
``moving``       Doppler detection of a moving object: detected, range error, SNR (Sec. 10.2)
``radar_only``   depth error and car vs person/sign class (Sec. 10.4)
``reflectivity`` / ``orientation``  beamformed peak of the object (Sec. 9.1, 9.2)

References
----------
Paper Sec. 9 (microbenchmarks), Sec. 10.1 ("Depth error is measured at the same point in
each of these approaches ... to the depth provided by the lidar"), Sec. 10.3 (imaging
error: modified Hausdorff distance to the lidar's point cloud), Sec. 10.2, Sec. 10.4.
"""

from __future__ import annotations

import math
import time

import numpy as np

from ..types import OBJECT_LABELS, Capture, ObjectTruth
from .metrics import modified_hausdorff_m

__all__ = [
    "evaluate_scene",
    "SIMULATED_CAMERA_READ",
    "pipeline_reads_image",
    "simulated_scene_capture",
    "score_capture",
    "object_lidar_points",
    "LIDAR_WINDOW_BEFORE_M",
    "CLASS_DEPTH_EXTENT_M",
    "MOVING_TOLERANCE_CELLS",
    "SPAN_GUARD_DEG",
    "BYSTANDER_SCENE_EVERY",
    "scores_bystanders",
]

LIDAR_WINDOW_BEFORE_M = 0.25
"""Lidar points of an object may lie this far before its truth depth, metres (about 8
sigma of the VLP-16's 3 cm ranging noise, REFERENCE.md §2)."""

CLASS_DEPTH_EXTENT_M = {"car": 5.0, "person": 0.8, "stop sign": 0.6}
"""How far behind its nearest point an object's surface extends along the line of
sight, metres: a car's length (4.5-5 m, any orientation), a person's and a sign's
(pole included) footprint with margin. Bounds the lidar depth window of the object."""

GROUND_CLEARANCE_M = 0.15
"""Lidar points closer than this to the ground plane are ground, not object, metres."""

SPAN_GUARD_DEG = 0.7
"""Margin added on each side of an object's azimuth span when selecting its lidar points
or radar peaks: half the array's 1.4 degree resolution (REFERENCE.md §2)."""

MOVING_TOLERANCE_CELLS = 3
"""A moving object counts as detected when a Doppler detection lies within its azimuth
span and within this many range resolution cells (plus the class's depth extent) of its
true nearest point (paper Sec. 10.2: errors up to 1.5 m at 60 cm resolution)."""

MOVING_DEPTH_EXTENT_M = {"car": 2.5, "person": 0.5, "stop sign": 0.3}
"""Half-length of a moving object along its track, metres: its strongest moving
scatterer may lie this far behind the nearest point."""


BYSTANDER_SCENE_EVERY = 4
"""Simulated depth scenes whose index is a multiple of this are ranged with every car,
person and stop sign an object and score the others too. The targets' results are the
same either way (the pipeline ranges each object as if it were alone); ranging all of a
scene's objects costs ~3x the target alone, and a quarter of the scenes (46 of the
paper suite's 176, with 115 other objects in view) keeps the suite within its 10
minutes."""


SIMULATED_CAMERA_READ = {
    "depth-los": True, "depth-plos": True, "long-range-static": True,
    "long-range-moving": False, "radar-only": False, "reflectivity": False,
    "orientation": False,
}
"""Whether the scoring of a simulated scenario reads the camera products (segmentation,
monocular depth). The depth experiments run the camera-guided pipeline; the moving
experiment reads the radar frame, configuration, array and extrinsics
(:func:`metamoran.fusion.moving.moving_objects`); radar-only has no camera by design;
the microbenchmarks read the radar frame and the truth. Leaving the render out leaves
every other product bit-identical (each has its own random stream,
:func:`metamoran.sim.bundle.simulate_products`). The RGB image is simulated only when
the pipeline would read it (:func:`pipeline_reads_image`)."""


def pipeline_reads_image(capture: Capture) -> bool:
    """Whether :func:`metamoran.fusion.pipeline.run_pipeline` would look at the image.

    It reads the pixels only to name why the camera cannot guide the radar when the
    segmentation holds no object of interest with pixels (Sec. 7.2: a dark or washed-out
    frame, :func:`metamoran.fusion.radar_only.camera_failure_reason`); a segmentation
    that holds one is trusted whatever the frame looks like. Without a segmentation the
    failure is named from the missing products, again without the pixels.
    """
    if capture.segmentation is None or capture.mono_depth_m is None:
        return False
    return not any(inst.label in OBJECT_LABELS and np.any(inst.mask)
                   for inst in capture.segmentation.instances)


def evaluate_scene(spec: dict) -> dict:
    """Simulate or load one scene, run the pipeline on it and score it.

    Parameters
    ----------
    spec : dict
        ``{"scenario", "seed", "index", ...}`` of :func:`metamoran.eval.suite.paper_suite`
        (simulated in memory), or ``{"capture": path, ...}`` of a real capture bundle.

    Returns
    -------
    dict
        JSON-able: ``kind``, ``spec``, ``timing_s`` (wall seconds: ``simulate``, the
        pipeline stages, ``scene`` = the whole evaluation), ``cpu_s`` (CPU seconds of
        this process: ``simulate``, ``score``, ``scene``) and the kind's scores (see
        the module docstring).

    Notes
    -----
    A simulated scene is built by :func:`metamoran.sim.bundle.simulated_capture`: the
    same :class:`~metamoran.types.Capture` that loading the bundle ``metamoran
    simulate`` writes gives (tested field by field), without the disk round trip, with
    only the processed radar frame, without the camera products where the scoring does
    not read them (:data:`SIMULATED_CAMERA_READ`) and without the RGB image unless the
    pipeline would look at it (:func:`pipeline_reads_image`).
    """
    wall_start, cpu_start = time.perf_counter(), time.process_time()
    if "capture" in spec:
        from ..io.capture import load_capture

        capture = load_capture(spec["capture"])
        scenario = spec.get("scenario", "captures")
    else:
        scenario = spec["scenario"]
        capture = simulated_scene_capture(spec)
    bystanders = None
    if scores_bystanders(spec) and capture.truth:
        bystanders = _simulated_bystanders(spec, capture)
    simulate_wall_s = time.perf_counter() - wall_start
    simulate_cpu_s = time.process_time() - cpu_start
    record = score_capture(capture, scenario=scenario, spec=spec, bystanders=bystanders)
    timing = record.setdefault("timing_s", {})
    timing["simulate"] = round(simulate_wall_s, 4)  # a real bundle: its loading
    timing["scene"] = round(time.perf_counter() - wall_start, 4)
    scene_cpu_s = time.process_time() - cpu_start
    record["cpu_s"] = {"simulate": round(simulate_cpu_s, 4),
                       "score": round(scene_cpu_s - simulate_cpu_s, 4),
                       "scene": round(scene_cpu_s, 4)}
    return record


def scores_bystanders(spec: dict) -> bool:
    """Whether :func:`evaluate_scene` ranges every car, person and sign of scene ``spec``
    and scores the others too: a simulated depth scene whose index is a multiple of
    :data:`BYSTANDER_SCENE_EVERY` (a scene without a target scores none)."""
    return ("capture" not in spec and bool(SIMULATED_CAMERA_READ.get(spec.get("scenario")))
            and int(spec.get("index", 0)) % BYSTANDER_SCENE_EVERY == 0)


def simulated_scene_capture(spec: dict) -> Capture:
    """The capture of a simulated scene spec ``{"scenario", "seed", "index"}``, with
    what the scoring reads (see :func:`evaluate_scene`'s Notes)."""
    from ..sim.bundle import N_FRAMES, PROCESSED_FRAME, simulated_capture

    scenario = spec["scenario"]
    moving_frames = spec_moving_frames(spec)
    scene = {"seed": int(spec["seed"]), "index": int(spec.get("index", 0))}
    if moving_frames > 1:  # the processed frame and those after it
        scene.update(frames=tuple(range(PROCESSED_FRAME, PROCESSED_FRAME + moving_frames)),
                     n_frames=max(N_FRAMES, PROCESSED_FRAME + moving_frames))
    camera = SIMULATED_CAMERA_READ.get(scenario, True)
    capture = simulated_capture(scenario, **scene, camera=camera, image=False)
    if camera and pipeline_reads_image(capture):  # rare: simulate it with its image
        capture = simulated_capture(scenario, **scene, camera=True, image=True)
    return capture


def _simulated_bystanders(spec: dict, capture: Capture) -> tuple[ObjectTruth, ...]:
    """Truth of the segmented cars, persons and signs that are not the scene's target,
    leaving out masks cut by the image edge (their truth would be the part in view)."""
    from ..fusion.geometry import mask_cut_by_frame
    from ..sim.bundle import bystander_truths

    targets = {int(t.id) for t in capture.truth or ()}
    ids = tuple(int(inst.id) for inst in capture.segmentation.instances
                if inst.label in OBJECT_LABELS and inst.id not in targets
                and np.any(inst.mask) and not mask_cut_by_frame(inst.mask))
    if not ids:
        return ()
    return bystander_truths(spec["scenario"], seed=int(spec["seed"]),
                            index=int(spec.get("index", 0)), ids=ids)


def score_capture(capture: Capture, *, scenario: str, spec: dict | None = None,
                  bystanders: tuple[ObjectTruth, ...] | None = None) -> dict:
    """Score one loaded capture as experiment ``scenario`` (see :func:`evaluate_scene`).

    ``bystanders``: truth of the capture's other cars, persons and signs (a simulated
    depth scene); when given, every car, person and sign is ranged and the depth
    record also scores them (``bystanders``).
    """
    spec = dict(spec or {})
    moving_frames = spec_moving_frames(spec)
    if scenario in ("reflectivity", "orientation"):
        record = _score_microbenchmark(capture, scenario, spec)
    elif scenario == "long-range-moving":
        record = _score_moving(capture, moving_frames=moving_frames)
    elif scenario == "radar-only":
        record = _score_radar_only(capture, moving_frames=moving_frames)
    else:
        record = _score_depth(capture, bystanders=bystanders, moving_frames=moving_frames)
    record.update(scenario=scenario, spec=spec)
    return record


# --- depth and imaging (Sec. 10.1, 10.3, 10.2 static) -----------------------------------


def spec_moving_frames(spec: dict) -> int:
    """Frames the moving detector integrates for scene ``spec``: its ``moving_frames``
    (``metamoran eval --moving-frames``), 1 when absent."""
    return int(spec.get("moving_frames", 1))


def _pipeline_options(truth: tuple[ObjectTruth, ...] | None, *, moving_frames: int = 1):
    """Range only the ground-truth objects (the others of their class are not ranged;
    each object's result is the same either way); use the shipped weak-reflection
    bounds, or none when that table is not installed."""
    from ..fusion.pipeline import PipelineOptions
    from ..fusion.weak import load_bounds

    ids = None if not truth else tuple(int(t.id) for t in truth)
    notes = []
    try:
        load_bounds()
        use_bounds = True
    except FileNotFoundError:
        use_bounds = False
        notes.append("weak-reflection bounds table missing: Sec. 5.3 bound not applied")
    return PipelineOptions(object_ids=ids, use_weak_bounds=use_bounds,
                           moving_frames=moving_frames), notes


def _score_depth(capture: Capture, *, bystanders: tuple[ObjectTruth, ...] | None = None,
                 moving_frames: int = 1) -> dict:
    from dataclasses import replace

    from ..fusion.pipeline import run_pipeline

    options, notes = _pipeline_options(capture.truth, moving_frames=moving_frames)
    if bystanders is not None:  # as `metamoran run` ranges by default
        options = replace(options, object_ids=None)
    result = run_pipeline(capture, options=options)
    ground_z_m = _ground_height_m(capture.lidar_m)
    truths = list(capture.truth or [])
    if not truths:  # a real bundle without truth.json: truth from the lidar
        truths = [_lidar_truth(capture, obj, ground_z_m) for obj in result.objects]
        truths = [t for t in truths if t is not None]
    record = {"kind": "depth", "mode": result.mode,
              "objects": _score_objects(capture, truths, result, ground_z_m),
              "notes": notes, "timing_s": _rounded(result.timing_s)}
    if bystanders is not None:
        record["bystanders"] = _score_objects(capture, bystanders, result, ground_z_m)
    return record


RADAR_ONLY_STATUS = "radar_only"
"""Status of a depth scene's object when the pipeline fell back to radar-only mode (the
camera failed, e.g. the segmentation missed the object): radar-only objects are
numbered by the radar, strongest first, and carry no camera identity, so none is the
object's result (matching them by id scored a lamp post at 10 m as a person at 58 m)."""


def _score_objects(capture: Capture, truths, result, ground_z_m: float) -> list[dict]:
    camera_ids = result.mode != "radar_only"
    by_id = {obj.id: obj for obj in result.objects} if camera_ids else {}
    passband_m = capture.config.if_passband_range_m
    scored = []
    for truth in truths:
        entry = _score_object(capture, truth, by_id.get(truth.id), ground_z_m)
        if not camera_ids:
            entry["status"] = RADAR_ONLY_STATUS
        visible = truth.extra.get("visible_fraction")
        entry.update(beyond_passband=bool(truth.depth_m > passband_m),
                     visible_fraction=None if visible is None else float(visible))
        scored.append(entry)
    return scored


def _score_object(capture: Capture, truth: ObjectTruth, obj, ground_z_m: float) -> dict:
    entry = {
        "id": int(truth.id), "label": truth.label, "los": bool(truth.los),
        "truth_depth_m": float(truth.depth_m),
        "distance_m": float(truth.extra.get("distance_m", truth.depth_m)),
        "range_resolution_m": float(capture.config.range_resolution_m),
        "status": "missing" if obj is None else obj.status,
        "depth_m": {}, "depth_error_m": {}, "imaging_error_m": {},
    }
    lidar = object_lidar_points(capture.lidar_m, truth, ground_z_m=ground_z_m)
    entry["n_lidar_points"] = int(len(lidar))
    if obj is None:
        return entry
    entry["confidence"] = _finite(obj.confidence)
    depths = {
        "metamoran": obj.depth_m if obj.status == "ok" else None,
        "naive_fusion": obj.naive_fusion_depth_m,
        "monocular": obj.monocular_depth_m,
    }
    clouds = _method_clouds(capture, obj)
    for method, depth in depths.items():
        entry["depth_m"][method] = _finite(depth)
        entry["depth_error_m"][method] = (None if _finite(depth) is None
                                          else float(depth - truth.depth_m))
        cloud = clouds.get(method)
        entry["imaging_error_m"][method] = (
            None if cloud is None or len(cloud) == 0 or len(lidar) == 0
            else _finite(modified_hausdorff_m(cloud, lidar)))
    return entry


def _method_clouds(capture: Capture, obj) -> dict[str, np.ndarray]:
    """Each method's point cloud of the object.

    Metamoran: its depth image. Monocular: every mask pixel at its monocular depth.
    Naive fusion: the same monocular shape moved radially so that its reference point
    sits at the naive radar depth (camera shape + strongest in-span radar peak).
    """
    from ..fusion.imaging import shifted_mono_points

    clouds = {"metamoran": np.reshape(obj.points_m, (-1, 3)) if obj.status == "ok" else None}
    inst = next((i for i in capture.segmentation.instances if i.id == obj.id), None) \
        if capture.segmentation is not None else None
    mono = obj.monocular_depth_m
    if inst is None or capture.mono_depth_m is None or mono is None:
        return clouds
    args = (inst.mask, capture.mono_depth_m, capture.camera, capture.extrinsics)
    clouds["monocular"] = shifted_mono_points(*args, reference_range_m=mono, depth_m=mono)
    if obj.naive_fusion_depth_m is not None:
        clouds["naive_fusion"] = shifted_mono_points(*args, reference_range_m=mono,
                                                     depth_m=obj.naive_fusion_depth_m)
    return clouds


def object_lidar_points(
    lidar_m: np.ndarray | None,
    truth: ObjectTruth,
    *,
    ground_z_m: float,
    guard_deg: float = SPAN_GUARD_DEG,
) -> np.ndarray:
    """The lidar points of one object: inside its azimuth span (plus a guard), within
    ``[depth - LIDAR_WINDOW_BEFORE_M, depth + class extent]`` of the radar, above ground.

    Parameters
    ----------
    lidar_m : ndarray (N, 3) or None
        The bundle's ground-truth cloud in the radar frame.
    truth : ObjectTruth
    ground_z_m : float
        Ground height (:func:`_ground_height_m`).
    guard_deg : float
        Margin on each side of the span.

    Returns
    -------
    ndarray (M, 3)
    """
    if lidar_m is None or len(lidar_m) == 0:
        return np.zeros((0, 3))
    points = np.asarray(lidar_m, dtype=float)
    azimuth_deg = np.degrees(np.arctan2(points[:, 0], points[:, 1]))
    range_m = np.linalg.norm(points, axis=1)
    low, high = truth.azimuth_deg
    extent = CLASS_DEPTH_EXTENT_M.get(truth.label, 3.0)
    keep = ((azimuth_deg >= low - guard_deg) & (azimuth_deg <= high + guard_deg)
            & (range_m >= truth.depth_m - LIDAR_WINDOW_BEFORE_M)
            & (range_m <= truth.depth_m + extent)
            & (points[:, 2] > ground_z_m + GROUND_CLEARANCE_M))
    return points[keep]


def _ground_height_m(lidar_m: np.ndarray | None) -> float:
    """Ground height from the lidar: the 10th percentile of point heights (most of a
    VLP-16 sweep's lower beams hit the ground); -inf without lidar."""
    if lidar_m is None or len(lidar_m) == 0:
        return -math.inf
    return float(np.percentile(np.asarray(lidar_m)[:, 2], 10))


def _lidar_truth(capture: Capture, obj, ground_z_m: float) -> ObjectTruth | None:
    """Truth of a real bundle without ``truth.json``: the nearest lidar point above the
    ground within the object's azimuth span (paper Sec. 10.1: "to the depth provided by the
    lidar")."""
    if obj.azimuth_deg is None or capture.lidar_m is None or len(capture.lidar_m) == 0:
        return None
    points = np.asarray(capture.lidar_m, dtype=float)
    azimuth_deg = np.degrees(np.arctan2(points[:, 0], points[:, 1]))
    low, high = obj.azimuth_deg
    inside = ((azimuth_deg >= low) & (azimuth_deg <= high)
              & (points[:, 2] > ground_z_m + GROUND_CLEARANCE_M))
    if not np.any(inside):
        return None
    depth = float(np.min(np.linalg.norm(points[inside], axis=1)))
    return ObjectTruth(id=obj.id, label=obj.label, depth_m=depth, los=True, moving=False,
                       velocity_mps=0.0, azimuth_deg=(float(low), float(high)),
                       extra={"source": "lidar"})


# --- moving objects (Sec. 10.2) ---------------------------------------------------------


def _score_moving(capture: Capture, *, moving_frames: int = 1) -> dict:
    """Doppler detection of the moving object, through the pipeline's moving hook
    (:func:`metamoran.fusion.moving.moving_objects`, the stage that finds objects beyond
    the camera's range; ``moving_frames`` consecutive frames from the processed one); the
    static matched filter is not run for these scenes."""
    from ..fusion.moving import moving_objects

    start = time.perf_counter()
    cube = capture.radar_cube() if moving_frames == 1 else capture.radar_cubes(moving_frames)
    detections = moving_objects(capture, cube=cube)
    elapsed = time.perf_counter() - start
    resolution = capture.config.range_resolution_m
    objects = []
    for truth in capture.truth or []:
        if not truth.moving:
            continue
        match = _match_moving(detections, truth, resolution)
        entry = {"id": int(truth.id), "label": truth.label,
                 "truth_depth_m": float(truth.depth_m),
                 "range_resolution_m": float(resolution), "detected": match is not None,
                 "range_m": None, "range_error_m": None, "snr_db": None}
        if match is not None:
            entry.update(range_m=float(match["range_m"]),
                         range_error_m=float(match["range_m"] - truth.depth_m),
                         snr_db=float(match["snr_db"]))
        objects.append(entry)
    return {"kind": "moving", "objects": objects, "n_detections": len(detections),
            "timing_s": {"moving": round(elapsed, 4), "total": round(elapsed, 4)}}


def _match_moving(detections: list[dict], truth: ObjectTruth, resolution_m: float):
    low, high = truth.azimuth_deg
    tolerance = MOVING_TOLERANCE_CELLS * resolution_m
    extent = MOVING_DEPTH_EXTENT_M.get(truth.label, 1.0)
    best, best_error = None, math.inf
    for det in detections:
        if not low - SPAN_GUARD_DEG * 2 <= det["azimuth_deg"] <= high + SPAN_GUARD_DEG * 2:
            continue
        error = det["range_m"] - truth.depth_m
        if -tolerance <= error <= extent + tolerance and abs(error) < best_error:
            best, best_error = det, abs(error)
    return best


# --- radar-only (Sec. 10.4) -------------------------------------------------------------


def _radar_only_class(label: str) -> str:
    return "car" if label == "car" else "person/sign"


def _score_radar_only(capture: Capture, *, moving_frames: int = 1) -> dict:
    from ..fusion.pipeline import PipelineOptions, run_pipeline

    result = run_pipeline(capture, options=PipelineOptions(moving_frames=moving_frames))
    objects = []
    for truth in capture.truth or []:
        entry = {"id": int(truth.id), "label": truth.label,
                 "true_class": _radar_only_class(truth.label),
                 "truth_depth_m": float(truth.depth_m), "predicted_class": None,
                 "depth_m": None, "depth_error_m": None}
        candidates = [o for o in result.objects if o.status == "ok" and o.depth_m is not None]
        if candidates:
            centre = 0.5 * (truth.azimuth_deg[0] + truth.azimuth_deg[1])
            obj = min(candidates, key=lambda o: abs(o.depth_m - truth.depth_m)
                      + 0.1 * abs(0.5 * sum(o.azimuth_deg or (centre, centre)) - centre))
            entry.update(predicted_class=obj.label, depth_m=float(obj.depth_m),
                         depth_error_m=float(obj.depth_m - truth.depth_m))
        objects.append(entry)
    return {"kind": "radar_only", "mode": result.mode, "objects": objects,
            "n_found": len(result.objects), "timing_s": _rounded(result.timing_s)}


# --- microbenchmarks (Sec. 9.1, 9.2) ----------------------------------------------------


def _score_microbenchmark(capture: Capture, scenario: str, spec: dict) -> dict:
    """Beamformed peak of the (single) object from the radar data itself: the largest
    magnitude of the windowed range-azimuth heatmap inside the object's span and depth
    window (the heatmap is normalised to per-sample amplitude, fusion.heatmap)."""
    from ..fusion.heatmap import range_azimuth_heatmap
    from ..fusion.template import elevation_zero_channels, static_channel_data

    start = time.perf_counter()
    channels = elevation_zero_channels(capture.array)
    samples = static_channel_data(capture.radar_cube(), channels)
    heatmap = range_azimuth_heatmap(samples, capture.config, channels,
                                    element_spacing_m=capture.array.element_spacing_m)
    objects = []
    for truth in capture.truth or []:
        low, high = np.radians(np.asarray(truth.azimuth_deg) + [-SPAN_GUARD_DEG,
                                                                  SPAN_GUARD_DEG])
        columns = (heatmap.azimuth_rad >= low) & (heatmap.azimuth_rad <= high)
        extent = CLASS_DEPTH_EXTENT_M.get(truth.label, 3.0)
        rows = ((heatmap.range_m >= truth.depth_m - 0.5)
                & (heatmap.range_m <= truth.depth_m + extent))
        block = heatmap.magnitude[np.ix_(rows, columns)]
        peak = float(block.max()) if block.size else None
        objects.append({"id": int(truth.id), "label": truth.label,
                        "truth_depth_m": float(truth.depth_m),
                        "distance_m": float(truth.extra.get("distance_m", truth.depth_m)),
                        "peak": peak, "noise_floor": heatmap.noise_floor(),
                        "yaw_deg": _yaw_deg(scenario, spec)})
    elapsed = time.perf_counter() - start
    return {"kind": scenario, "objects": objects,
            "timing_s": {"heatmap": round(elapsed, 4), "total": round(elapsed, 4)}}


def _yaw_deg(scenario: str, spec: dict) -> float | None:
    """The orientation microbenchmark's commanded yaw of scene ``index``."""
    if scenario != "orientation" or "index" not in spec:
        return None
    from ..sim.scenarios import ORIENTATION_CAR_YAWS_DEG, ORIENTATION_SIGN_YAWS_DEG

    yaws = ORIENTATION_SIGN_YAWS_DEG + ORIENTATION_CAR_YAWS_DEG
    return float(yaws[int(spec["index"]) % len(yaws)])


# --- helpers ----------------------------------------------------------------------------


def _finite(value) -> float | None:
    if value is None:
        return None
    value = float(value)
    return value if math.isfinite(value) else None


def _rounded(timing: dict) -> dict:
    return {k: round(float(v), 4) for k, v in timing.items()}
