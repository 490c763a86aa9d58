"""Depth Anything (V1 / V2) metric depth from a local transformers checkpoint.

References
----------
Yang et al., "Depth Anything V2", NeurIPS 2024; the metric outdoor models are fine-tuned
on Virtual KITTI to ``max_depth`` = 80 m (REFERENCE.md Sec. 3: no public model reports
errors beyond 80 m). Paper Sec. 4.1 (the paper used AdaBins, also trained to 80 m).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import InputError
from ._depth import TransformersDepthEstimator

__all__ = ["DepthAnythingEstimator"]


class DepthAnythingEstimator(TransformersDepthEstimator):
    """Metric depth with ``DepthAnythingForDepthEstimation``.

    Parameters
    ----------
    model_dir : path-like
        Local checkpoint directory; its config must have
        ``depth_estimation_type = "metric"`` (relative models predict disparity, not
        metres, and are refused).
    device : {"auto", "cpu", "cuda"}
    """

    name = "depth-anything"
    _model_class_name = "DepthAnythingForDepthEstimation"
    _model_types = ("depth_anything",)

    def _check_metric(self) -> None:
        found = getattr(self.model.config, "depth_estimation_type", None)
        if found != "metric":
            raise InputError(self.model_dir / "config.json", "depth_estimation_type",
                             expected="metric", found=found)

    def _valid_box(self, image_hw: tuple[int, int], inputs: Any,
                   image: np.ndarray) -> tuple[float, float, float, float]:
        return centre_padding_box(self.processor, inputs, image)


def centre_padding_box(processor: Any, inputs: Any,
                       image: np.ndarray) -> tuple[float, float, float, float]:
    """Fractional box of the image inside a DPT-processor input (centre padding).

    ``DPTImageProcessor`` with ``do_pad`` pads the resized image symmetrically to a
    multiple of ``size_divisor``; the unpadded size comes from running the processor
    again without padding.
    """
    padded_h, padded_w = inputs["pixel_values"].shape[-2:]
    if not getattr(processor, "do_pad", False):
        return 0.0, 0.0, 1.0, 1.0
    unpadded = processor(images=image, do_pad=False, return_tensors="pt")["pixel_values"]
    resized_h, resized_w = unpadded.shape[-2:]
    top, left = (padded_h - resized_h) // 2, (padded_w - resized_w) // 2
    return top / padded_h, left / padded_w, resized_h / padded_h, resized_w / padded_w
