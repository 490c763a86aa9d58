"""DPT metric depth from a local transformers checkpoint.

References
----------
Ranftl et al., "Vision Transformers for Dense Prediction", ICCV 2021. The MiDaS-trained
DPT checkpoints predict relative inverse depth; only a DPT fine-tuned to metric depth
(e.g. on KITTI, output in metres) fits a metric front-end. Paper Sec. 4.1.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ._depth import TransformersDepthEstimator
from .depth_anything import centre_padding_box

__all__ = ["DptDepthEstimator"]


class DptDepthEstimator(TransformersDepthEstimator):
    """Metric depth with ``DPTForDepthEstimation``.

    Parameters
    ----------
    model_dir : path-like
        Local checkpoint directory.
    assume_metric : bool
        Must be True: a DPT config does not say whether the head predicts metres or
        relative inverse depth (MiDaS), so the caller vouches that it is metric.
    device : {"auto", "cpu", "cuda"}
    """

    name = "dpt"
    _model_class_name = "DPTForDepthEstimation"
    _model_types = ("dpt",)

    def __init__(self, model_dir: str | Path, *, assume_metric: bool = False,
                 device: str = "auto") -> None:
        if not assume_metric:
            raise ValueError(
                "DPT checkpoints do not declare metric output (MiDaS DPT predicts relative "
                "inverse depth); pass assume_metric=True (CLI --assume-metric) for a DPT "
                "fine-tuned to depth in metres")
        super().__init__(model_dir, device=device)

    def _valid_box(self, image_hw: tuple[int, int], inputs: Any,
                   image: np.ndarray) -> tuple[float, float, float, float]:
        return centre_padding_box(self.processor, inputs, image)
