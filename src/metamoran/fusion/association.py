"""Associate moving (Doppler) detections with camera instances by azimuth overlap.

A camera instance covers an azimuth span (from its mask and the extrinsics); a Doppler
detection covers its azimuth estimate plus or minus half the array's beamwidth. When
the two overlap, the detection is the instance's radar return: if the static
(camera-guided) path fails for that object, its depth comes from the Doppler range
(status ``ok`` with a note), as the paper does for moving objects (Sec. 4.3, 8.2).

References
----------
Paper Sec. 4.3 ("moving objects": Doppler processing detects and ranges moving objects
far below the static clutter) and Sec. 5 (azimuth spans of instances).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..radar.array import AntennaArray
from ..radar.config import RadarConfig
from .moving import MovingDetection

__all__ = [
    "MovingMatch",
    "azimuth_half_beamwidth_rad",
    "associate_moving",
    "doppler_depth_note",
    "apply_doppler_depths",
]


@dataclass(frozen=True)
class MovingMatch:
    """One instance-detection pair: indices into the two input lists."""

    instance_index: int
    detection_index: int
    overlap_rad: float


def azimuth_half_beamwidth_rad(
    config: RadarConfig, array: AntennaArray, *, azimuth_rad: float = 0.0
) -> float:
    """Half the Rayleigh beamwidth of the virtual ULA at ``azimuth_rad``.

    ``lambda / (N d cos(az)) / 2`` with ``N`` ULA elements of pitch ``d``: about 0.67 deg
    at boresight for the MMWCAS (86 elements at lambda/2; the paper's 1.4 deg).
    """
    n_elements = len(array.azimuth_ula()[0])
    aperture_m = n_elements * array.element_spacing_m
    return 0.5 * config.wavelength_m / (aperture_m * max(math.cos(azimuth_rad), 0.1))


def associate_moving(
    detections: Sequence[MovingDetection],
    spans_rad: Sequence[tuple[float, float]],
    *,
    half_beamwidth_rad: float = math.radians(0.7),
    expected_depth_m: Sequence[float | None] | None = None,
    depth_tolerance: float = 0.5,
) -> list[MovingMatch]:
    """Match moving detections to instances whose azimuth spans they overlap.

    Parameters
    ----------
    detections : sequence of MovingDetection
        From :func:`metamoran.fusion.moving.detect_moving`.
    spans_rad : sequence of (float, float)
        Azimuth interval ``(min, max)`` of each instance in the radar frame
        (``AngularSpan.azimuth_min_rad, azimuth_max_rad``).
    half_beamwidth_rad : float
        A detection covers ``azimuth +/- half_beamwidth_rad``; default the MMWCAS value
        (:func:`azimuth_half_beamwidth_rad` at boresight, rounded up).
    expected_depth_m : sequence of float or None, optional
        A coarse depth per instance (e.g. monocular). When given, a detection whose
        range differs from it by more than ``depth_tolerance`` times the expected
        depth is not matched, and among overlapping detections the closest in range
        wins.
    depth_tolerance : float
        Relative tolerance on ``expected_depth_m`` (monocular depth is off by tens of
        percent at long range; REFERENCE.md §3).

    Returns
    -------
    list of MovingMatch
        At most one detection per instance and one instance per detection; pairs are
        taken greedily, largest angular overlap first, then highest SNR.
    """
    if expected_depth_m is not None and len(expected_depth_m) != len(spans_rad):
        raise ValueError(
            f"expected_depth_m has {len(expected_depth_m)} entries for {len(spans_rad)} spans"
        )
    candidates = []
    for i, (low, high) in enumerate(spans_rad):
        if not low <= high:
            raise ValueError(f"span {i} is not (min, max): {(low, high)}")
        expected = None if expected_depth_m is None else expected_depth_m[i]
        for j, det in enumerate(detections):
            overlap = _overlap(
                (low, high),
                (det.azimuth_rad - half_beamwidth_rad, det.azimuth_rad + half_beamwidth_rad),
            )
            if overlap < 0.0:
                continue
            depth_gap = 0.0
            if expected is not None and np.isfinite(expected) and expected > 0:
                depth_gap = abs(det.range_m - expected) / expected
                if depth_gap > depth_tolerance:
                    continue
            candidates.append((depth_gap, -overlap, -det.snr_db, i, j, overlap))
    candidates.sort()
    used_instances, used_detections, matches = set(), set(), []
    for *_, i, j, overlap in candidates:
        if i in used_instances or j in used_detections:
            continue
        used_instances.add(i)
        used_detections.add(j)
        matches.append(MovingMatch(instance_index=i, detection_index=j, overlap_rad=overlap))
    return sorted(matches, key=lambda m: m.instance_index)


def _overlap(a: tuple[float, float], b: tuple[float, float]) -> float:
    """Length of the intersection of two intervals (negative: the gap between them)."""
    return min(a[1], b[1]) - max(a[0], b[0])


def doppler_depth_note(detection: MovingDetection) -> str:
    """The note an object gets when its depth comes from a Doppler detection."""
    return (
        f"depth from Doppler detection: range {detection.range_m:.2f} m, "
        f"velocity {detection.velocity_mps:+.2f} m/s, SNR {detection.snr_db:.1f} dB "
        "(static path found no peak)"
    )


def apply_doppler_depths(
    objects: list,
    detections: Sequence[MovingDetection],
    *,
    half_beamwidth_rad: float = math.radians(0.7),
) -> list[MovingMatch]:
    """Give camera objects that the static path could not range a Doppler depth.

    Parameters
    ----------
    objects : list of ObjectResult
        Objects of a fusion run (:mod:`metamoran.fusion.result`); only those with
        status ``not_found`` and an ``azimuth_deg`` span are considered.
    detections : sequence of MovingDetection
    half_beamwidth_rad : float
        See :func:`associate_moving`.

    Returns
    -------
    list of MovingMatch
        The matches applied; ``instance_index`` indexes ``objects``. Each matched
        object gets ``status = "ok"``, ``depth_m`` = the detection's range, its
        position as a one-point depth image and a note (:func:`doppler_depth_note`).
    """
    candidates = [
        i for i, obj in enumerate(objects)
        if obj.status == "not_found" and obj.azimuth_deg is not None
    ]
    spans = [tuple(math.radians(a) for a in objects[i].azimuth_deg) for i in candidates]
    matches = associate_moving(detections, spans, half_beamwidth_rad=half_beamwidth_rad)
    applied = []
    for match in matches:
        index = candidates[match.instance_index]
        det = detections[match.detection_index]
        obj = objects[index]
        obj.status = "ok"
        obj.depth_m = float(det.range_m)
        obj.points_m = det.position_m[None, :]
        obj.notes.append(doppler_depth_note(det))
        applied.append(MovingMatch(index, match.detection_index, match.overlap_rad))
    return applied
