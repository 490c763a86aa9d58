"""The two vision front-end interfaces and the checks every implementation shares.

A :class:`Segmenter` turns a camera frame into instance masks with labels in the
project's vocabulary; a :class:`DepthEstimator` turns it into a metric depth map. The
pipeline needs both (paper Sec. 4.1, "Image Pre-Processing"): the masks give the angular
span of each object of interest and of strong clutter, the depth map the object's
internal depth variation (its contour, Sec. 5.1).
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from ..errors import InputError
from ..types import Segmentation

__all__ = ["Segmenter", "DepthEstimator", "check_image_rgb", "check_depth_map"]


class Segmenter(ABC):
    """Instance segmentation of one camera frame.

    Implementations set ``name`` (their key in :data:`metamoran.vision.registry.SEGMENTERS`).
    """

    name: str = ""

    @abstractmethod
    def segment(self, image_rgb: np.ndarray) -> Segmentation:
        """Segment ``image_rgb`` (uint8, H x W x 3).

        Returns
        -------
        Segmentation
            Instances with boolean H x W masks, labels in the project's vocabulary
            (:func:`metamoran.vision.labels.vocabulary_label`) and scores in [0, 1].
        """


class DepthEstimator(ABC):
    """Monocular metric depth of one camera frame.

    Implementations set ``name`` (their key in
    :data:`metamoran.vision.registry.DEPTH_ESTIMATORS`).
    """

    name: str = ""

    @abstractmethod
    def estimate(self, image_rgb: np.ndarray) -> np.ndarray:
        """Estimate depth for ``image_rgb`` (uint8, H x W x 3).

        Returns
        -------
        ndarray, float32, shape (H, W)
            Depth along the camera's optical axis in metres, NaN where unknown.
        """


def check_image_rgb(image_rgb: np.ndarray, *, path: object = None) -> np.ndarray:
    """Return ``image_rgb`` as a C-contiguous uint8 H x W x 3 array, or raise.

    Raises
    ------
    InputError
        If the array is not uint8 with shape (H, W, 3), H, W > 0.
    """
    image = np.asarray(image_rgb)
    if image.dtype != np.uint8 or image.ndim != 3 or image.shape[2] != 3 or 0 in image.shape:
        raise InputError(path, "camera image", expected="uint8 array of shape (H, W, 3)",
                         found=f"{image.dtype} array of shape {image.shape}")
    return np.ascontiguousarray(image)


def check_depth_map(depth_m: np.ndarray, shape_hw: tuple[int, int], *,
                    path: object = None) -> np.ndarray:
    """Return ``depth_m`` as float32 H x W with NaN where not finite or not positive.

    Raises
    ------
    InputError
        If ``depth_m`` is not a real 2-D array of shape ``shape_hw``.
    """
    depth = np.asarray(depth_m)
    if depth.ndim != 2 or tuple(depth.shape) != tuple(shape_hw) or not (
            np.issubdtype(depth.dtype, np.floating) or np.issubdtype(depth.dtype, np.integer)):
        raise InputError(path, "depth map", expected=f"real array of shape {tuple(shape_hw)}",
                         found=f"{depth.dtype} array of shape {depth.shape}")
    depth = depth.astype(np.float32, copy=True)
    with np.errstate(invalid="ignore"):
        depth[~(np.isfinite(depth) & (depth > 0))] = np.nan
    return depth
