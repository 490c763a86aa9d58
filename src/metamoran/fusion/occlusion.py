"""Partial occlusion: which instances hide part of an object, and which peak to take.

References
----------
Paper Sec. 7.1: "For a known obstruction type, the obstruction can be detected as a
target object and then removed as clutter ... In the case of an unknown obstruction, we
instead fall back to segmentation masks ... If the mask corresponding to the
object-of-interest is not distorted then it should be in the foreground, and we choose
the closer peak. If the mask is distorted then we choose the peak further away."
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage

from ..types import CLUTTER_LABELS, OBJECT_LABELS, Instance

__all__ = ["GROUND_STANDING_LABELS", "OcclusionAssessment", "assess_occlusion",
           "candidate_peaks", "choose_peak", "ground_contact_order", "peak_lobe"]

KNOWN_OCCLUDER_LABELS = OBJECT_LABELS + CLUTTER_LABELS
"""Classes the pipeline can range (and so cancel) itself; anything else is unknown."""

GROUND_STANDING_LABELS = ("car", "person", "cart", "bicycle", "motorcycle", "bus", "truck")
"""Classes whose visible mask reaches the ground they stand on (wheels, feet, a cart's
legs), so that its lowest pixel is where the object meets the ground unless something
nearer hides it. A stop sign is not one: a segmenter's stop-sign mask is the plate (COCO's
class), metres above the ground. Measured on car, person and cart pairs only
(notes/fusion-accuracy.md, session 20); the other vehicles stand on wheels as a car does."""


@dataclass(frozen=True)
class OcclusionAssessment:
    """What the masks say about an object's visibility.

    ``truncated``: an instance adjacent to the object's mask lies in front of it (by
    :func:`ground_contact_order` where it decides, else by a smaller monocular depth), so
    the object's mask is cut: the object is behind.
    ``in_front_of``: adjacent instances the object hides (the object is foreground).
    ``mono_depth_m``: the object's median monocular depth; ``in_front_of_mono_depth_m``:
    that of each instance of ``in_front_of`` (NaN where unknown).
    ``occluders_within_width``: where each instance in front borders the mask (its
    pixels within ``adjacency_px`` of it), it lies between the mask's own leftmost and
    rightmost columns (the mask goes on on both sides of it), so it hides part of the
    object's height, not its width: the mask's azimuth span is the object's.
    """

    truncated: bool
    known_occluders: tuple[int, ...] = ()
    unknown_occluders: tuple[int, ...] = ()
    in_front_of: tuple[int, ...] = ()
    notes: tuple[str, ...] = field(default_factory=tuple)
    mono_depth_m: float = float("nan")
    in_front_of_mono_depth_m: tuple[float, ...] = ()
    occluders_within_width: bool = False


def assess_occlusion(
    target: Instance,
    instances: tuple[Instance, ...],
    mono_depth_m: np.ndarray,
    *,
    adjacency_px: int = 3,
    depth_gap_m: float = 0.3,
    contact_margin_px: int = 1,
) -> OcclusionAssessment:
    """Find instances adjacent to ``target`` and decide which side is in front.

    Parameters
    ----------
    target : Instance
    instances : tuple of Instance
        All instances of the frame.
    mono_depth_m : ndarray, shape (H, W)
    adjacency_px : int, optional
        Masks closer than this (dilation radius) are adjacent.
    depth_gap_m : float, optional
        Median monocular depths must differ by more than this (and by 3 %) to order
        a pair the ground-contact cue does not order; otherwise the pair is not an
        occlusion.
    contact_margin_px : int, optional
        ``margin_px`` of :func:`ground_contact_order`.

    Returns
    -------
    OcclusionAssessment

    Notes
    -----
    A pair of ground-standing instances is ordered by where they meet the ground
    (:func:`ground_contact_order`), any other pair by monocular medians. On the 291
    adjacent ground-standing pairs of the development seeds (depth-los and depth-plos,
    seeds 41-44) the monocular medians ordered 186 right and 81 wrong, the contact cue
    243 right and 11 wrong (17 left to the medians); of the 237 carts beside a car or
    person (all in front of it), the medians ordered 73 behind it, the cue with the
    medians where it does not decide 14 (notes/fusion-accuracy.md, session 20).
    """
    grown = ndimage.binary_dilation(target.mask, iterations=adjacency_px)
    target_depth = _median_depth(target.mask, mono_depth_m)
    known, unknown, behind, behind_depth, notes = [], [], [], [], []
    within_width = True
    for other in instances:
        if other.id == target.id or not np.any(grown & other.mask):
            continue
        other_depth = _median_depth(other.mask, mono_depth_m)
        order = ground_contact_order(target, other, margin_px=contact_margin_px)
        if order == 0:
            gap = max(depth_gap_m, 0.03 * target_depth)
            order = (-1 if other_depth < target_depth - gap
                     else int(other_depth > target_depth + gap))
            why = f"{other_depth:.1f} m vs {target_depth:.1f} m monocular"
        else:
            why = "meets the ground {} in the image".format("lower" if order < 0 else "higher")
        if order < 0:
            (known if other.label in KNOWN_OCCLUDER_LABELS else unknown).append(other.id)
            notes.append(f"mask cut by {other.label} {other.id} in front ({why})")
            within_width &= _within_columns(other.mask & grown, target.mask, adjacency_px)
        elif order > 0:
            behind.append(other.id)
            behind_depth.append(other_depth)
    truncated = bool(known or unknown)
    return OcclusionAssessment(truncated, tuple(known), tuple(unknown),
                               tuple(behind), tuple(notes), mono_depth_m=target_depth,
                               in_front_of_mono_depth_m=tuple(behind_depth),
                               occluders_within_width=truncated and within_width)


def _within_columns(inner: np.ndarray, outer: np.ndarray, margin_px: int) -> bool:
    """Whether ``outer`` reaches more than ``margin_px`` columns beyond ``inner``'s on
    both sides (both masks non-empty)."""
    inner_cols = np.flatnonzero(inner.any(axis=0))
    outer_cols = np.flatnonzero(outer.any(axis=0))
    return bool(inner_cols.size and outer_cols.size
                and outer_cols[0] < inner_cols[0] - margin_px
                and outer_cols[-1] > inner_cols[-1] + margin_px)


def ground_contact_order(target: Instance, other: Instance, *, margin_px: int = 1) -> int:
    """Which of two ground-standing instances is nearer, from where each meets the ground.

    Parameters
    ----------
    target, other : Instance
    margin_px : int, optional
        The lowest rows must differ by more than this many pixels (one pixel: the
        quantisation of the row) to order the pair.

    Returns
    -------
    int
        -1 when ``other`` is in front of ``target``, +1 when it is behind, 0 when the
        cue does not decide: either label is not in :data:`GROUND_STANDING_LABELS`,
        either mask reaches the image's lower border (cut there), or the lowest rows
        differ by ``margin_px`` or less.

    Notes
    -----
    A camera above a flat ground images a ground point at depth z at
    ``v = v_0 + f h / z`` rows below the horizon (h its height), so the nearer of two
    ground contacts is the lower in the image ("height in the image", a depth cue
    of its own, Hoiem, Efros & Hebert, IJCV 2008). The lowest visible pixel of the
    nearer object is its own contact, unless a third instance hides it; that of the
    farther one is at or above its own contact, which is higher still. Nothing else is
    assumed: not the camera's height nor its pitch, only that the image is upright and
    both stand on the same ground.
    """
    if target.label not in GROUND_STANDING_LABELS or other.label not in GROUND_STANDING_LABELS:
        return 0
    height = target.mask.shape[0]
    target_row, other_row = _lowest_row(target.mask), _lowest_row(other.mask)
    if min(target_row, other_row) < 0 or max(target_row, other_row) >= height - 1:
        return 0
    if abs(other_row - target_row) <= margin_px:
        return 0
    return -1 if other_row > target_row else 1


def _lowest_row(mask: np.ndarray) -> int:
    """Index of the lowest image row holding a pixel of ``mask`` (-1 when empty)."""
    rows = np.flatnonzero(mask.any(axis=1))
    return int(rows[-1]) if rows.size else -1


def candidate_peaks(
    depths_m: np.ndarray, power: np.ndarray, *, relative_level: float = 0.1,
    min_separation_m: float = 0.5,
) -> np.ndarray:
    """Depths of local maxima of P(d) within ``relative_level`` of its maximum."""
    local = np.r_[False, (power[1:-1] >= power[:-2]) & (power[1:-1] >= power[2:]), False]
    if power.size and np.argmax(power) in (0, power.size - 1):
        local[np.argmax(power)] = True
    strong = local & (power >= relative_level * power.max())
    order = np.argsort(power[strong])[::-1]
    chosen: list[float] = []
    for d in depths_m[strong][order]:
        if all(abs(d - c) >= min_separation_m for c in chosen):
            chosen.append(float(d))
    return np.sort(np.array(chosen))


def peak_lobe(power: np.ndarray, low: int, high: int) -> tuple[int, int]:
    """``[low, high]`` grown down the monotone flanks of ``power`` falling away from it,
    to the next valley on either side (indices, inclusive)."""
    while low > 0 and power[low - 1] < power[low]:
        low -= 1
    while high + 1 < power.size and power[high + 1] < power[high]:
        high += 1
    return low, high


def choose_peak(
    depths_m: np.ndarray,
    power: np.ndarray,
    occlusion: OcclusionAssessment,
    *,
    occluder: tuple[float, float] | None = None,
    margin_m: float = 0.3,
    consistency_m: float = 1.0,
) -> tuple[float, str]:
    """d* with the foreground/background rule of Sec. 7.1.

    Parameters
    ----------
    depths_m, power : ndarray
        P(d), with the returns of other segmented instances already set to 0 by the
        pipeline (a return another instance explains is not the object's).
    occlusion : OcclusionAssessment
    occluder : (float, float), optional
        ``(depth, far edge)`` of the unknown occluder in front, ranged with its own
        contour.
    margin_m : float, optional
        The object is searched beyond the occluder's far edge plus this margin (the
        occluder's own range sidelobes and unresolved tail lie just behind its edge).
    consistency_m : float, optional
        The occluder's ranging is trusted only if it puts the occluder in front of, or
        within this distance of, the strongest peak of ``power``: the strongest return
        that no other segmented instance explains (the pipeline has set those to 0).
        An occluder "ranged" behind it contradicts the masks (it is in front) and its
        ranging is ignored.

    Returns
    -------
    depth_m : float
    why : str
        The strongest peak without unknown adjacent instances; when the mask is cut by an
        unknown occluder in front, the strongest non-zero peak behind the occluder (the
        farthest candidate if it could not be ranged or nothing is left behind it); when
        the object hides an instance behind it, the closest candidate, unless the
        strongest peak's depth matches the object's monocular depth better than the
        hidden instance's (:func:`_strongest_is_the_object`).

    Notes
    -----
    The consistency reference used to be the strongest peak of the raw P(d), assumed to
    be the object: with two carts it was the other cart, and the correct ranging of the
    flagged one was thrown away (notes/fusion-accuracy.md, "Session 2, lead": plos 33).
    On a P(d) from which the returns of every ranged segmented instance are removed,
    the strongest peak left is the best candidate for the object, not another cart.
    """
    best = float(depths_m[int(np.argmax(power))])
    if occlusion.unknown_occluders:
        if occluder is not None:
            occluder_depth, edge = occluder
            if occluder_depth > best + consistency_m:
                return best, (f"strongest unexplained peak (occluder ranged at "
                              f"{occluder_depth:.2f} m, behind it: inconsistent, ignored)")
            behind = (depths_m > edge + margin_m) & (power > 0)
            if np.any(behind):
                depth = float(depths_m[behind][int(np.argmax(power[behind]))])
                return depth, f"peak behind the occluder (ends at {edge:.2f} m)"
        peaks = candidate_peaks(depths_m, power)
        return (float(peaks.max()) if peaks.size else best), "farther peak (mask truncated)"
    if occlusion.in_front_of and not occlusion.truncated:
        if _strongest_is_the_object(best, occlusion):
            return best, "strongest peak (its depth matches the object's monocular depth)"
        peaks = candidate_peaks(depths_m, power)
        return (float(peaks.min()) if peaks.size else best), "closer peak (object in front)"
    return best, "strongest peak"


def _strongest_is_the_object(best_m: float, occlusion: OcclusionAssessment) -> bool:
    """Whether the strongest peak at ``best_m`` is the object rather than an instance it
    hides, judged by monocular depth ratios.

    The closer-peak rule of Sec. 7.1 chooses between two returns, the foreground
    object's and the hidden instance's behind it. It is needed only when the strongest
    peak may be the instance behind. Monocular depth is poor in absolute terms (the
    search window spans 0.4-2.5x) but orders and scales a scene consistently, so the
    strongest peak is taken to be the object's when its depth is nearer, in ratio
    (``|ln(best / mono)|``), to the object's monocular depth than to that of every
    instance behind it. Then the closer candidates are returns in front of the object
    (near-range clutter gains (R_obj / R)^4 over it) and are not chosen. Without
    monocular depths (NaN) the rule applies as before (notes/fusion-accuracy.md,
    Session 5).
    """
    object_m = occlusion.mono_depth_m
    behind_m = np.asarray(occlusion.in_front_of_mono_depth_m, dtype=float)
    behind_m = behind_m[np.isfinite(behind_m) & (behind_m > 0)]
    if not (np.isfinite(object_m) and object_m > 0 and best_m > 0) or behind_m.size == 0:
        return False
    return bool(abs(np.log(best_m / object_m)) < np.min(np.abs(np.log(best_m / behind_m))))


def _median_depth(mask: np.ndarray, depth_m: np.ndarray) -> float:
    values = depth_m[mask]
    values = values[np.isfinite(values) & (values > 0)]
    return float(np.median(values)) if values.size else float("nan")
