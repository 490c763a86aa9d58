"""ZoeDepth metric depth from a local transformers checkpoint.

References
----------
Bhat et al., "ZoeDepth: Zero-shot Transfer by Combining Relative and Metric Depth",
2023 (the AdaBins authors; ZoeD-K and ZoeD-NK predict metres). Paper Sec. 4.1.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ._depth import TransformersDepthEstimator

__all__ = ["ZoeDepthEstimator"]

_ZOEDEPTH_PAD_FACTOR = 3
"""ZoeDepth pads each side by ``int(sqrt(size / 2) * 3)`` pixels (reflect) before
resizing (transformers ``ZoeDepthImageProcessor.pad_image``, after the original
``zoedepth/models/depth_model.py``)."""


class ZoeDepthEstimator(TransformersDepthEstimator):
    """Metric depth with ``ZoeDepthForDepthEstimation``.

    Parameters
    ----------
    model_dir : path-like
        Local checkpoint directory.
    device : {"auto", "cpu", "cuda"}
    """

    name = "zoedepth"
    _model_class_name = "ZoeDepthForDepthEstimation"
    _model_types = ("zoedepth",)

    def _valid_box(self, image_hw: tuple[int, int], inputs: Any,
                   image: np.ndarray) -> tuple[float, float, float, float]:
        if not getattr(self.processor, "do_pad", False):
            return 0.0, 0.0, 1.0, 1.0
        image_h, image_w = image_hw
        pad_h = int(np.sqrt(image_h / 2) * _ZOEDEPTH_PAD_FACTOR)
        pad_w = int(np.sqrt(image_w / 2) * _ZOEDEPTH_PAD_FACTOR)
        full_h, full_w = image_h + 2 * pad_h, image_w + 2 * pad_w
        return pad_h / full_h, pad_w / full_w, image_h / full_h, image_w / full_w
