"""Associate moving (Doppler) detections with camera instances by azimuth overlap.

A camera instance covers an azimuth span (from its mask and the extrinsics); a Doppler
detection covers its azimuth estimate plus or minus half the array's beamwidth. When
the two overlap, the detection is the instance's radar return: if the static
(camera-guided) path fails for that object, its depth comes from the Doppler range
(status ``ok`` with a note), as the paper does for moving objects (Sec. 5.3, 10.2).

References
----------
Paper Sec. 5.3 ("moving objects": Doppler processing detects and ranges moving objects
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
    "DOPPLER_DEPTH_CONFIDENCE",
    "STATIC_CONFIDENCE_KEPT",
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
    depth_windows_m: Sequence[tuple[float, float] | None] | None = None,
    movers: Sequence[int] | None = None,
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
    depth_windows_m : sequence of (float, float) or None, optional
        Per instance, the depths it may lie at (its search window): a detection whose
        range is outside is not matched to it.
    movers : sequence of int, optional
        The mover of each detection
        (:func:`metamoran.fusion.moving.groups.mover_groups`, the ``mover`` of
        ``result.json``); default: each detection its own.

    Returns
    -------
    list of MovingMatch
        At most one detection per instance and one instance per detection; pairs are
        taken greedily, largest angular overlap first, then highest SNR. A detection
        taken also uses up the others of its mover (a walker's limbs give several
        Doppler lines at one range and azimuth), so a second instance cannot take
        another line of the same mover.
    """
    for name, per_span in (("expected_depth_m", expected_depth_m),
                           ("depth_windows_m", depth_windows_m)):
        if per_span is not None and len(per_span) != len(spans_rad):
            raise ValueError(f"{name} has {len(per_span)} entries for {len(spans_rad)} spans")
    if movers is not None and len(movers) != len(detections):
        raise ValueError(f"movers has {len(movers)} entries for {len(detections)} detections")
    candidates = []
    for i, (low, high) in enumerate(spans_rad):
        if not low <= high:
            raise ValueError(f"span {i} is not (min, max): {(low, high)}")
        expected = None if expected_depth_m is None else expected_depth_m[i]
        window = None if depth_windows_m is None else depth_windows_m[i]
        for j, det in enumerate(detections):
            if window is not None and not window[0] <= det.range_m <= window[1]:
                continue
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
    group = list(range(len(detections))) if movers is None else list(movers)
    used_instances, used_groups, matches = set(), set(), []
    for *_, i, j, overlap in candidates:
        if i in used_instances or group[j] in used_groups:
            continue
        used_instances.add(i)
        used_groups.add(group[j])
        matches.append(MovingMatch(instance_index=i, detection_index=j, overlap_rad=overlap))
    return sorted(matches, key=lambda m: m.instance_index)


def _overlap(a: tuple[float, float], b: tuple[float, float]) -> float:
    """Length of the intersection of two intervals (negative: the gap between them)."""
    return min(a[1], b[1]) - max(a[0], b[0])


def doppler_depth_note(detection: MovingDetection, *,
                       static_depth_m: float | None = None) -> str:
    """The note an object gets when its depth comes from a Doppler detection."""
    found = ("static path found no peak" if static_depth_m is None else
             f"the static path, blind to movers, gave {static_depth_m:.2f} m")
    return (
        f"depth from Doppler detection: range {detection.range_m:.2f} m, "
        f"velocity {detection.velocity_mps:+.2f} m/s, SNR {detection.snr_db:.1f} dB "
        f"({found})"
    )


DOPPLER_DEPTH_CONFIDENCE = 0.95
"""``confidence`` of a depth taken from a Doppler detection: the share of those depths
within :data:`~metamoran.fusion.confidence.GROSS_ERROR_M` of the truth, ``(k + 1) /
(n + 2)`` = 35 / 37, over the camera-segmented moving targets of the development seeds
that the rule gave a Doppler depth (``long-range-moving`` seeds 41-44, indices 0-17,
56-103 m: 34 of 35; notes/long-range.md, session 8). A static object that takes an
unsegmented mover's range is not in that count."""

STATIC_CONFIDENCE_KEPT = 0.9
"""An ``ok`` static depth with at least this ``confidence`` is kept even with a moving
detection in the object's span. Chosen on the development seeds (notes/long-range.md,
session 8). With the final code there: 42 of 46 segmented moving targets had a wrong
static depth, 35 were replaced by their Doppler range and 37 of 46 end within 2 m; in
constructed scenes with a walker 5 m behind each static target, on its line of sight,
6 of 35 right static depths are replaced by the walker's. (Before the heatmap fix, 0.85
traded 30 of 40 fixed for 5 of 34 lost, 0.9 34 for 6, 0.95 38 for 16.)"""

_DEPTHLESS_STATUSES = ("not_found", "occluded")
"""Statuses of objects the static path gave no depth."""


def apply_doppler_depths(
    objects: list,
    detections: Sequence[MovingDetection],
    *,
    half_beamwidth_rad: float = math.radians(0.7),
    static_confidence_kept: float = STATIC_CONFIDENCE_KEPT,
    movers: Sequence[int] | None = None,
) -> list[MovingMatch]:
    """Give camera objects with a moving detection in their span its Doppler depth.

    Parameters
    ----------
    objects : list of ObjectResult
        Objects of a fusion run (:mod:`metamoran.fusion.result`); those with an
        ``azimuth_deg`` span and status ``not_found``, ``occluded``, or ``ok`` with a
        ``confidence`` below ``static_confidence_kept`` are considered.
        ``diagnostics["search_window_m"]`` (the depths the object may lie at), when
        present, bounds the detections it can take; its monocular depth ranks
        competing ones.
    detections : sequence of MovingDetection
    half_beamwidth_rad : float
        See :func:`associate_moving`.
    static_confidence_kept : float
        See :data:`STATIC_CONFIDENCE_KEPT` (1.01: every static depth may be replaced;
        0: only objects without one, the rule before session 8).
    movers : sequence of int, optional
        See :func:`associate_moving`.

    Returns
    -------
    list of MovingMatch
        The matches applied; ``instance_index`` indexes ``objects``. Each matched
        object gets ``status = "ok"``, ``depth_m`` = the detection's range,
        ``confidence`` = :data:`DOPPLER_DEPTH_CONFIDENCE`, a depth image (its static
        one moved radially to the new depth, else the detection's position) and a
        note (:func:`doppler_depth_note`). An object whose static depth lies within
        its class's depth extent of the detection keeps it (the two are one
        reflector) and is not listed.

    Notes
    -----
    The static path ranges the zero-Doppler component of each channel, the mean over
    a frame's loops (:func:`metamoran.fusion.template.static_channel_data`). A moving
    object's return changes phase from loop to loop and cancels in that mean, so its
    static depth, where there is one, belongs to another reflector in its span: the
    Doppler detection in the span is the object (paper Sec. 5.3). A static object
    with an unsegmented mover in its span and search window cannot be told from a
    moving one this way; a confident static depth is therefore kept
    (:data:`STATIC_CONFIDENCE_KEPT`, with both sides of the trade measured).
    """
    from .contour import CLASS_EXTENT_M

    candidates = [i for i, obj in enumerate(objects) if obj.azimuth_deg is not None
                  and (obj.status in _DEPTHLESS_STATUSES
                       or (obj.status == "ok" and obj.confidence < static_confidence_kept))]
    spans = [tuple(math.radians(a) for a in objects[i].azimuth_deg) for i in candidates]
    matches = associate_moving(
        detections, spans, half_beamwidth_rad=half_beamwidth_rad,
        expected_depth_m=[objects[i].monocular_depth_m for i in candidates],
        depth_tolerance=math.inf,
        depth_windows_m=[objects[i].diagnostics.get("search_window_m") for i in candidates],
        movers=movers)
    applied = []
    for match in matches:
        index = candidates[match.instance_index]
        det = detections[match.detection_index]
        obj = objects[index]
        static_m = obj.depth_m if obj.status == "ok" else None
        if static_m is not None and abs(static_m - det.range_m) <= CLASS_EXTENT_M.get(
                obj.label, 1.0):
            continue
        obj.diagnostics["static_choice"] = {"status": obj.status, "depth_m": static_m,
                                            "confidence": obj.confidence}
        obj.points_m = _moved_depth_image(obj, det, static_m)
        obj.status, obj.depth_m = "ok", float(det.range_m)
        obj.confidence = DOPPLER_DEPTH_CONFIDENCE
        obj.notes.append(doppler_depth_note(det, static_depth_m=static_m))
        applied.append(MovingMatch(index, match.detection_index, match.overlap_rad))
    return applied


def _moved_depth_image(obj, detection: MovingDetection, static_m: float | None) -> np.ndarray:
    """The object's monocular-shape points moved radially from its static depth to the
    detection's range (ShiftByDepth, Algorithm 1), or the detection's position alone."""
    dense = obj.diagnostics.get("dense_m")
    if static_m is None or dense is None or not len(dense):
        return detection.position_m[None, :]
    ranges = np.linalg.norm(dense, axis=1)
    return dense * ((ranges + detection.range_m - static_m) / ranges)[:, None]
