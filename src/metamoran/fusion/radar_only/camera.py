"""When the radar-only mode applies (:func:`camera_failure_reason`): no image, a dark,
washed-out or contrast-free frame, or a segmentation with no object of interest.
"""

from __future__ import annotations

import numpy as np

from ...types import OBJECT_LABELS, Segmentation

DARK_MEAN_LUMINANCE = 0.08
"""Mean luminance (0-1) below which a frame is too dark to segment.

Chosen for 8-bit frames: 0.08 is about 20/255, a night-time or lens-covered frame;
an exposed outdoor frame has a mean of 0.2-0.6 (the paper's Sec. 7.2 "poor lighting").
"""

BRIGHT_MEAN_LUMINANCE = 0.92
"""Mean luminance (0-1) above which a frame is washed out (glare, fog, overexposure)."""

MIN_RMS_CONTRAST = 0.03
"""RMS contrast (std of luminance, 0-1) below which a frame has no usable structure.

Segmentation fails "if there is no contrast between the object and the background"
(paper Sec. 7.2); 0.03 is about 8 grey levels of 8 bits, below the texture of any
lit outdoor scene.
"""


def camera_failure_reason(
    image: np.ndarray | None,
    segmentation: Segmentation | None = None,
    *,
    dark_mean: float = DARK_MEAN_LUMINANCE,
    bright_mean: float = BRIGHT_MEAN_LUMINANCE,
    min_contrast: float = MIN_RMS_CONTRAST,
    labels: tuple[str, ...] = OBJECT_LABELS,
    check_segmentation: bool = True,
) -> str | None:
    """Why the camera cannot guide the radar, or ``None`` when it can.

    Parameters
    ----------
    image : ndarray (H, W, 3) or (H, W), uint8 or float in [0, 1], or None
        The camera frame; ``None`` means no image (camera failure).
    segmentation : Segmentation, optional
        The instance segmentation of the frame.
    dark_mean, bright_mean : float
        Bounds on the mean luminance (Rec. 601 luma, 0-1).
    min_contrast : float
        Minimum RMS contrast (standard deviation of luminance, 0-1).
    labels : tuple of str
        Labels of objects of interest.
    check_segmentation : bool
        Also fail when ``segmentation`` is missing or holds no non-empty instance with
        a label in ``labels``.

    Returns
    -------
    str or None
        A short reason (``"no image"``, ``"dark frame (mean 0.03)"``, ...), or ``None``.

    References
    ----------
    Paper Sec. 7.2: camera failure from lighting, weather, or no contrast.
    """
    if image is None:
        return "no image"
    luminance = _luminance(np.asarray(image))
    mean, contrast = float(luminance.mean()), float(luminance.std())
    if mean < dark_mean:
        return f"dark frame (mean luminance {mean:.3f} < {dark_mean})"
    if mean > bright_mean:
        return f"washed-out frame (mean luminance {mean:.3f} > {bright_mean})"
    if contrast < min_contrast:
        return f"no contrast (RMS contrast {contrast:.3f} < {min_contrast})"
    if check_segmentation:
        if segmentation is None:
            return "no segmentation"
        usable = [
            inst for inst in segmentation.instances
            if inst.label in labels and np.any(inst.mask)
        ]
        if not usable:
            return "segmentation found no object of interest"
    return None


def _luminance(image: np.ndarray) -> np.ndarray:
    values = image.astype(np.float64)
    if np.issubdtype(image.dtype, np.integer):
        values = values / float(np.iinfo(image.dtype).max)
    if values.ndim == 3:
        values = values[..., :3] @ np.array([0.299, 0.587, 0.114])
    return values
