"""The simulator's vision error models as a segmenter and a depth estimator.

The simulator knows the truth (which object each pixel sees, and its depth) and
degrades it the way real front-ends err; the error models live in
:mod:`metamoran.sim.vision_errors` (paper Sec. 4.1 for the errors a real segmenter and
AdaBins make). These wrappers are constructed with the ground-truth render of the frame, since
the error models need it, and then answer like any other front-end.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import InputError
from ..types import Segmentation
from .base import DepthEstimator, Segmenter, check_depth_map, check_image_rgb

__all__ = ["SimSegmenter", "SimDepthEstimator"]


class SimSegmenter(Segmenter):
    """Segmentation = simulator truth passed through its segmentation error model.

    Parameters
    ----------
    render : object
        The frame's ground-truth render, with ``instance_map`` (int H x W, 0 = no object)
        and ``labels`` (``{instance_id: label}``), e.g. a
        :class:`metamoran.sim.camera.CameraRender`.
    rng : numpy.random.Generator or int or None
        Random source (or seed) of the error model.
    **error_options
        Passed on to ``metamoran.sim.vision_errors.segmentation_with_errors``.
    """

    name = "sim"

    def __init__(self, render: Any, *, rng: np.random.Generator | int | None = None,
                 **error_options: Any) -> None:
        self.instance_map = _instance_map(render)
        self.labels = dict(render.labels)
        self.rng = np.random.default_rng(rng)
        self.error_options = error_options

    def segment(self, image_rgb: np.ndarray) -> Segmentation:
        """Apply the error model to the truth of the frame ``image_rgb`` was rendered in."""
        from ..sim.vision_errors import segmentation_with_errors

        image = check_image_rgb(image_rgb)
        _check_same_frame(self.instance_map.shape, image.shape[:2])
        return segmentation_with_errors(self.instance_map, self.labels, rng=self.rng,
                                        **self.error_options)


class SimDepthEstimator(DepthEstimator):
    """Monocular depth = simulator z-depth passed through its depth error model.

    Parameters
    ----------
    render : object
        Ground-truth render with ``z_depth_m`` (float H x W, camera-frame z, NaN for sky),
        ``instance_map`` and ``labels``.
    rng : numpy.random.Generator or int or None
        Random source (or seed) of the error model.
    **error_options
        Passed on to ``metamoran.sim.vision_errors.mono_depth_with_errors``.
    """

    name = "sim"

    def __init__(self, render: Any, *, rng: np.random.Generator | int | None = None,
                 **error_options: Any) -> None:
        self.instance_map = _instance_map(render)
        self.z_depth_m = np.asarray(render.z_depth_m, dtype=np.float32)
        if self.z_depth_m.shape != self.instance_map.shape:
            raise InputError(None, "render z_depth_m shape",
                             expected=self.instance_map.shape, found=self.z_depth_m.shape)
        self.labels = dict(render.labels)
        self.rng = np.random.default_rng(rng)
        self.error_options = error_options

    def estimate(self, image_rgb: np.ndarray) -> np.ndarray:
        """Apply the error model to the true z-depth of the frame of ``image_rgb``."""
        from ..sim.vision_errors import mono_depth_with_errors

        image = check_image_rgb(image_rgb)
        _check_same_frame(self.instance_map.shape, image.shape[:2])
        depth_m = mono_depth_with_errors(self.z_depth_m, self.instance_map, self.labels,
                                         rng=self.rng, **self.error_options)
        return check_depth_map(depth_m, image.shape[:2])


def _instance_map(render: Any) -> np.ndarray:
    instance_map = np.asarray(render.instance_map)
    if instance_map.ndim != 2 or instance_map.dtype.kind not in "iu":
        raise InputError(None, "render instance_map", expected="integer (H, W) array",
                         found=f"{instance_map.dtype} array of shape {instance_map.shape}")
    return instance_map


def _check_same_frame(truth_hw: tuple[int, ...], image_hw: tuple[int, ...]) -> None:
    if tuple(truth_hw) != tuple(image_hw):
        raise InputError(None, "image size against the simulator render",
                         expected=list(truth_hw), found=list(image_hw))
