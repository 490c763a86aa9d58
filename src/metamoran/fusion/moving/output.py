"""Camera cue and ``result.json``: pan/tilt, the ``moving`` list and the pipeline hook.

Detections beyond the camera's useful range cue a pan/tilt/zoom camera (paper
Sec. 5.3); :func:`moving_objects` is the hook of ``run_pipeline`` and hands the
detections to :mod:`metamoran.fusion.association` for camera objects without a depth.
"""

from __future__ import annotations

import math

import numpy as np

from ...types import Capture
from .detect import detect_moving
from .groups import mover_groups
from .record import MovingDetection

__all__ = ["CAMERA_USEFUL_RANGE_M", "pan_tilt_rad", "moving_to_json", "moving_objects"]


CAMERA_USEFUL_RANGE_M = 80.0
"""Range beyond which the camera's vision priors are not trusted, metres.

Source: REFERENCE.md §3: the metric monocular depth models (AdaBins, Depth Anything V2
outdoor) are trained to 80 m and no public model reports error beyond 80 m; objects
detected farther out get a pan/tilt cue for a zoom camera instead (paper Sec. 5.3).
"""


def pan_tilt_rad(
    detection: MovingDetection, *, camera_position_m: np.ndarray | None = None
) -> tuple[float, float]:
    """Pan and tilt that point a camera at ``camera_position_m`` to the detection.

    Parameters
    ----------
    detection : MovingDetection
    camera_position_m : array-like (3,), optional
        Camera centre in the radar frame (``Extrinsics.translation_m``); the origin
        when absent.

    Returns
    -------
    pan_rad, tilt_rad : float
        Pan = atan2(x, y) and tilt = atan2(z, hypot(x, y)) of the camera-to-target
        vector in the radar frame's axes (pan positive right, tilt positive up).

    References
    ----------
    Paper Sec. 5.3: Doppler detections cue a pan/tilt/zoom camera.
    """
    offset = detection.position_m
    if camera_position_m is not None:
        offset = offset - np.asarray(camera_position_m, dtype=float)
    return (
        float(math.atan2(offset[0], offset[1])),
        float(math.atan2(offset[2], math.hypot(offset[0], offset[1]))),
    )


def moving_to_json(
    detections: list[MovingDetection],
    *,
    camera_useful_range_m: float = CAMERA_USEFUL_RANGE_M,
    camera_position_m: np.ndarray | None = None,
    movers: list[int] | None = None,
) -> list[dict]:
    """The ``moving`` list of ``result.json`` (CAPTURE_FORMAT.md, extended compatibly).

    Each entry has the contract's keys ``range_m``, ``azimuth_deg``, ``velocity_mps``,
    ``snr_db`` and the optional ``elevation_deg``; detections beyond
    ``camera_useful_range_m`` also carry ``pan_deg`` and ``tilt_deg`` (see
    :func:`pan_tilt_rad`) to point a zoom camera, and those only several frames together
    showed carry ``frames_integrated`` (their number). With ``movers`` (one group index
    per detection, :func:`~metamoran.fusion.moving.groups.mover_groups`) each entry
    carries it as ``mover``.
    """
    if movers is not None and len(movers) != len(detections):
        raise ValueError(f"movers has {len(movers)} entries for {len(detections)} detections")
    entries = []
    for k, det in enumerate(detections):
        entry = {
            "range_m": round(det.range_m, 3),
            "azimuth_deg": round(math.degrees(det.azimuth_rad), 3),
            "velocity_mps": round(det.velocity_mps, 3),
            "snr_db": round(det.snr_db, 2),
            "elevation_deg": round(math.degrees(det.elevation_rad), 3),
        }
        if det.range_m > camera_useful_range_m:
            pan_rad, tilt_rad = pan_tilt_rad(det, camera_position_m=camera_position_m)
            entry["pan_deg"] = round(math.degrees(pan_rad), 3)
            entry["tilt_deg"] = round(math.degrees(tilt_rad), 3)
        if det.frames_integrated > 1:
            entry["frames_integrated"] = int(det.frames_integrated)
        if movers is not None:
            entry["mover"] = int(movers[k])
        entries.append(entry)
    return entries


def moving_objects(
    capture: Capture,
    *,
    cube: np.ndarray | None = None,
    objects: list | None = None,
    camera_useful_range_m: float = CAMERA_USEFUL_RANGE_M,
    **detect_options: object,
) -> list[dict]:
    """Pipeline hook: the ``moving`` list of ``result.json`` for one capture.

    Parameters
    ----------
    capture : Capture
        The capture (its config, array and extrinsics are used).
    cube : ndarray, optional
        The (calibrated) frame, or consecutive frames from it (frames, loops, tx, rx,
        samples) for the frame-integrating detector; ``capture.radar_cube()`` when
        absent.
    objects : list of ObjectResult, optional
        The camera objects of a fusion run. Those without a depth (status
        ``not_found``) whose azimuth span overlaps a moving detection get the
        detection's range as depth, status ``ok`` and a note
        (:func:`metamoran.fusion.association.apply_doppler_depths`, one object per
        mover); changed in place.
    camera_useful_range_m : float
        Detections beyond this range carry a pan/tilt cue (:func:`moving_to_json`).
    **detect_options
        Passed to :func:`detect_moving`.

    Returns
    -------
    list of dict
        :func:`moving_to_json` of :func:`detect_moving`, each entry with its ``mover``
        (:func:`~metamoran.fusion.moving.groups.mover_groups`: the detections of one
        walker's limbs share it).
    """
    cube = capture.radar_cube() if cube is None else cube
    detections = detect_moving(cube, capture.config, capture.array, **detect_options)
    movers = mover_groups(detections, capture.config, capture.array)
    if objects:
        from ..association import apply_doppler_depths

        apply_doppler_depths(objects, detections, movers=movers)
    camera_position_m = None
    if capture.extrinsics is not None:
        camera_position_m = capture.extrinsics.translation_m
    return moving_to_json(
        detections,
        camera_useful_range_m=camera_useful_range_m,
        camera_position_m=camera_position_m,
        movers=movers,
    )
