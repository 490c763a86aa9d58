"""Segmentation and depth already in the capture (files written by a recorder or tool).

The capture bundle may carry the vision front-end's outputs (CAPTURE_FORMAT.md):
``segmentation.json`` (COCO RLE instances) and ``mono_depth.npy`` (float32 H x W metres,
NaN unknown). Depth may also come as a 16-bit PNG in KITTI's convention (depth x 256,
0 = no value), as KITTI's ground truth and many depth tools write it.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image

from ..errors import InputError
from ..types import Segmentation
from .base import DepthEstimator, Segmenter, check_depth_map, check_image_rgb

__all__ = ["SegmentationFile", "DepthFile", "read_depth_file", "KITTI_DEPTH_SCALE_PER_M"]

KITTI_DEPTH_SCALE_PER_M = 256.0
"""KITTI depth PNGs store ``round(depth_m * 256)`` as uint16, 0 = no measurement
(KITTI depth devkit, ``readme.txt``: "depth(u,v) = ((float)I(u,v))/256.0")."""


class SegmentationFile(Segmenter):
    """Return the instances of a ``segmentation.json`` (no model runs).

    Parameters
    ----------
    path : path-like
        A ``segmentation.json`` in the CAPTURE_FORMAT.md layout.
    """

    name = "file"

    def __init__(self, path: str | Path) -> None:
        from ..io.segmentation import read_segmentation

        self.path = Path(path)
        self.segmentation = read_segmentation(self.path)

    def segment(self, image_rgb: np.ndarray) -> Segmentation:
        """The file's instances, after checking their masks match the image size.

        Raises
        ------
        InputError
            If a mask's size differs from the image's (H, W).
        """
        image = check_image_rgb(image_rgb)
        for instance in self.segmentation.instances:
            if instance.mask.shape != image.shape[:2]:
                raise InputError(self.path, f"mask size of instance {instance.id}",
                                 expected=list(image.shape[:2]), found=list(instance.mask.shape))
        return self.segmentation


class DepthFile(DepthEstimator):
    """Return the depth map of a ``mono_depth.npy`` or KITTI 16-bit PNG (no model runs).

    Parameters
    ----------
    path : path-like
        ``.npy`` (float H x W metres, NaN unknown) or ``.png`` (uint16, depth x 256).
    """

    name = "file"

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self.depth_m = read_depth_file(self.path)

    def estimate(self, image_rgb: np.ndarray) -> np.ndarray:
        """The file's depth map, after checking it has the image's size."""
        image = check_image_rgb(image_rgb)
        if self.depth_m.shape != image.shape[:2]:
            raise InputError(self.path, "depth map size", expected=list(image.shape[:2]),
                             found=list(self.depth_m.shape))
        return self.depth_m.copy()


def read_depth_file(path: str | Path) -> np.ndarray:
    """Read a depth map in metres from ``.npy`` or a KITTI-convention 16-bit ``.png``.

    Parameters
    ----------
    path : path-like

    Returns
    -------
    ndarray, float32, shape (H, W)
        Metres; NaN where the file has NaN, a non-positive value or (PNG) 0.

    Raises
    ------
    InputError
        On a missing file, another suffix, a non-2-D or non-real array, or a PNG that
        is not single-channel 16-bit.
    """
    path = Path(path)
    if not path.is_file():
        raise InputError(path, "depth file", expected="an existing file", found="no such file")
    suffix = path.suffix.lower()
    if suffix == ".npy":
        return _read_depth_npy(path)
    if suffix == ".png":
        return _read_depth_png(path)
    raise InputError(path, "depth file type", expected=".npy or .png", found=suffix or "none")


def _read_depth_npy(path: Path) -> np.ndarray:
    try:
        depth = np.load(path, allow_pickle=False)
    except (ValueError, OSError) as exc:
        raise InputError(path, "depth array", expected="a .npy float array",
                         found=str(exc)) from exc
    if depth.ndim != 2:
        raise InputError(path, "depth array shape", expected="(H, W)", found=depth.shape)
    return check_depth_map(depth, depth.shape, path=path)


def _read_depth_png(path: Path) -> np.ndarray:
    with Image.open(path) as image:
        mode = image.mode
        values = np.asarray(image)
    if mode not in ("I;16", "I;16B", "I;16L", "I") or values.ndim != 2:
        raise InputError(path, "depth PNG", expected="16-bit single channel (KITTI depth x 256)",
                         found=f"mode {mode}, shape {values.shape}")
    if values.dtype.kind not in "ui" or values.min(initial=0) < 0 or values.max(initial=0) > 65535:
        raise InputError(path, "depth PNG values", expected="uint16",
                         found=f"{values.dtype} in [{values.min()}, {values.max()}]")
    depth_m = values.astype(np.float32) / np.float32(KITTI_DEPTH_SCALE_PER_M)
    depth_m[values == 0] = np.nan
    return depth_m
