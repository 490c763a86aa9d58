"""Metric monocular depth from transformers depth-estimation models (private).

:class:`TransformersDepthEstimator` runs a ``*ForDepthEstimation`` model loaded from a
local directory and maps its ``predicted_depth`` back onto the camera image: the image
processors resize (keeping the aspect ratio, to a multiple of the patch size) and some
pad (ZoeDepth reflect-pads the original image; DPT can centre-pad the resized one), so
the padding is cropped off before the prediction is resized to H x W.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ._hf import import_torch, load_local_model
from .base import DepthEstimator, check_depth_map, check_image_rgb


class TransformersDepthEstimator(DepthEstimator):
    """Base of the transformers depth estimators; subclasses name the model class.

    Parameters
    ----------
    model_dir : path-like
        Local directory holding ``config.json``, the weights and
        ``preprocessor_config.json`` (``save_pretrained`` of model and image processor).
    device : {"auto", "cpu", "cuda"}
        Where to run; ``auto`` picks CUDA when available.
    """

    _model_class_name = ""
    _model_types: tuple[str, ...] = ()

    def __init__(self, model_dir: str | Path, *, device: str = "auto") -> None:
        self.model_dir = Path(model_dir)
        self.model, self.processor, self.device = load_local_model(
            self.model_dir, self._model_class_name, self._model_types, device)
        self._check_metric()

    def _check_metric(self) -> None:
        """Raise if the loaded model does not predict metric depth."""

    def _valid_box(self, image_hw: tuple[int, int], inputs: Any,
                   image: np.ndarray) -> tuple[float, float, float, float]:
        """(top, left, height, width) of the image inside the model input, as fractions."""
        return 0.0, 0.0, 1.0, 1.0

    def estimate(self, image_rgb: np.ndarray) -> np.ndarray:
        """Metric depth of one frame (paper Sec. 4.1, "Monocular Depth Estimation").

        Parameters
        ----------
        image_rgb : ndarray, uint8, shape (H, W, 3)

        Returns
        -------
        ndarray, float32, shape (H, W)
            Depth along the optical axis in metres; NaN where the model gives a
            non-positive or non-finite value.

        Notes
        -----
        The prediction is cropped to the image's part of the model input and resized
        to H x W bilinearly (``align_corners=False``). Bilinear interpolation, unlike
        the bicubic of transformers' ``post_process_depth_estimation``, never leaves
        the range of its inputs, so it creates no negative or overshooting depths at
        object edges.
        """
        image = check_image_rgb(image_rgb)
        torch = import_torch()
        inputs = self.processor(images=image, return_tensors="pt")
        pixel_values = inputs["pixel_values"].to(self.device)
        with torch.no_grad():
            predicted = self.model(pixel_values=pixel_values).predicted_depth
        predicted = predicted.reshape(predicted.shape[-2:]).float()
        box = self._valid_box(image.shape[:2], inputs, image)
        depth_m = _crop_and_resize(predicted, box, image.shape[:2])
        return check_depth_map(depth_m, image.shape[:2])


def _crop_and_resize(predicted: Any, box: tuple[float, float, float, float],
                     image_hw: tuple[int, int]) -> np.ndarray:
    """Resize so that ``box`` becomes ``image_hw`` pixels, crop it out, return numpy."""
    torch = import_torch()
    top_f, left_f, height_f, width_f = box
    image_h, image_w = image_hw
    full_h = max(int(round(image_h / height_f)), image_h)
    full_w = max(int(round(image_w / width_f)), image_w)
    top = min(int(round(top_f * full_h)), full_h - image_h)
    left = min(int(round(left_f * full_w)), full_w - image_w)
    resized = torch.nn.functional.interpolate(
        predicted[None, None], size=(full_h, full_w), mode="bilinear", align_corners=False
    )[0, 0, top:top + image_h, left:left + image_w]
    return resized.cpu().numpy()
