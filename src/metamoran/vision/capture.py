"""Run a segmenter or depth estimator on a capture bundle and store the result in it.

The pipeline (``metamoran run --segmenter/--depth-model``) and the ``metamoran segment``
/ ``metamoran depth`` commands call these when a capture lacks ``segmentation.json`` or
``mono_depth.npy``. The camera frame is read with Pillow straight from
``capture.json``'s ``camera.image``; the output file is written atomically and its key
added to ``capture.json``, which is rewritten atomically with all its other keys kept
(CAPTURE_FORMAT.md, "Capture directory").
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import TypeVar

import numpy as np
from PIL import Image

from ..errors import InputError
from ..io.atomic import atomic_save_npy, atomic_write_json
from ..io.capture import MANIFEST_NAME
from ..types import Segmentation
from .base import DepthEstimator, Segmenter, check_depth_map

__all__ = [
    "MANIFEST_NAME",
    "read_capture_image",
    "segment_capture",
    "estimate_capture_depth",
]

_DEFAULT_FILES = {"segmentation": "segmentation.json", "mono_depth": "mono_depth.npy"}
_EIGHT_BIT_MODES = ("RGB", "RGBA", "L", "P", "LA")
_T = TypeVar("_T")


def read_capture_image(capture_dir: str | Path) -> np.ndarray:
    """The capture's camera frame as uint8 H x W x 3 RGB.

    Parameters
    ----------
    capture_dir : path-like
        A capture bundle with ``capture.json`` naming ``camera.image``.

    Returns
    -------
    ndarray, uint8, shape (H, W, 3)

    Raises
    ------
    InputError
        If ``capture.json`` has no camera image, the file is missing or not an 8-bit
        image, or its size differs from ``camera.width`` x ``camera.height``.
    """
    capture_dir = Path(capture_dir)
    return _read_capture_image(capture_dir, _read_manifest(capture_dir / MANIFEST_NAME))


def _read_capture_image(capture_dir: Path, manifest: dict) -> np.ndarray:
    manifest_path = capture_dir / MANIFEST_NAME
    camera = manifest.get("camera")
    name = camera.get("image") if isinstance(camera, dict) else None
    if not isinstance(name, str) or not name:
        raise InputError(manifest_path, "camera.image", expected="an image file name",
                         found="absent (no camera frame in this capture)")
    image_path = capture_dir / name
    if not image_path.is_file():
        raise InputError(image_path, "camera image", expected="an existing file",
                         found="no such file")
    image = _read_rgb8(image_path)
    _check_image_size(manifest_path, camera, image)
    return image


def segment_capture(capture_dir: str | Path, segmenter: Segmenter) -> Segmentation:
    """Segment the capture's camera frame; write ``segmentation.json`` and its key.

    Parameters
    ----------
    capture_dir : path-like
        The capture bundle.
    segmenter : Segmenter
        Any implementation (:data:`metamoran.vision.registry.SEGMENTERS`).

    Returns
    -------
    Segmentation
        What was written.

    Notes
    -----
    The file name is ``capture.json``'s ``segmentation`` value when present, else
    ``segmentation.json``; an existing file of that name is replaced.

    References
    ----------
    Paper Sec. 4.1 ("Image Segmentation"); CAPTURE_FORMAT.md, "segmentation.json".
    """
    from ..io.segmentation import write_segmentation

    def segment(image: np.ndarray) -> Segmentation:
        segmentation = segmenter.segment(image)
        _check_segmentation(segmentation, image.shape[:2])
        return segmentation

    return _store_in_capture(Path(capture_dir), "segmentation", segment, write_segmentation)


def estimate_capture_depth(capture_dir: str | Path, estimator: DepthEstimator) -> np.ndarray:
    """Estimate depth for the capture's camera frame; write ``mono_depth.npy`` and its key.

    Parameters
    ----------
    capture_dir : path-like
        The capture bundle.
    estimator : DepthEstimator
        Any implementation (:data:`metamoran.vision.registry.DEPTH_ESTIMATORS`).

    Returns
    -------
    ndarray, float32, shape (H, W)
        What was written: metres, NaN unknown.

    Notes
    -----
    The file name is ``capture.json``'s ``mono_depth`` value when present, else
    ``mono_depth.npy``; it must end in ``.npy``. An existing file is replaced.

    References
    ----------
    Paper Sec. 4.1 ("Monocular Depth Estimation"); CAPTURE_FORMAT.md, "mono_depth.npy".
    """
    def estimate(image: np.ndarray) -> np.ndarray:
        return check_depth_map(estimator.estimate(image), image.shape[:2])

    return _store_in_capture(Path(capture_dir), "mono_depth", estimate, atomic_save_npy,
                             suffix=".npy")


def _store_in_capture(capture_dir: Path, key: str, compute: Callable[[np.ndarray], _T],
                      write: Callable[[Path, _T], object], *, suffix: str = "") -> _T:
    """Read the camera frame, ``compute`` on it, ``write`` the result, add ``key``.

    ``capture.json`` is read once; the output name is checked before ``compute`` runs,
    so that a bad name fails before the model does its work.
    """
    manifest = _read_manifest(capture_dir / MANIFEST_NAME)
    name = _output_name(capture_dir, manifest, key, suffix=suffix)
    result = compute(_read_capture_image(capture_dir, manifest))
    write(capture_dir / name, result)
    _set_manifest_key(capture_dir, manifest, key, name)
    return result


def _read_manifest(manifest_path: Path) -> dict:
    if not manifest_path.is_file():
        raise InputError(manifest_path, "capture manifest", expected="capture.json",
                         found="no such file")
    try:
        manifest = json.loads(manifest_path.read_text(encoding="utf-8"))
    except json.JSONDecodeError as exc:
        raise InputError(manifest_path, "capture manifest", expected="JSON",
                         found=f"syntax error at line {exc.lineno}") from exc
    if not isinstance(manifest, dict):
        raise InputError(manifest_path, "capture manifest", expected="a JSON object",
                         found=type(manifest).__name__)
    return manifest


def _read_rgb8(image_path: Path) -> np.ndarray:
    try:
        with Image.open(image_path) as image:
            mode = image.mode
            if mode not in _EIGHT_BIT_MODES:
                raise InputError(image_path, "camera image mode", expected="8-bit RGB",
                                 found=mode)
            rgb = np.asarray(image.convert("RGB"), dtype=np.uint8)
    except OSError as exc:
        raise InputError(image_path, "camera image", expected="a readable image",
                         found=str(exc)) from exc
    return np.ascontiguousarray(rgb)


def _check_image_size(manifest_path: Path, camera: dict, image: np.ndarray) -> None:
    height, width = image.shape[:2]
    for key, found in (("width", width), ("height", height)):
        expected = camera.get(key)
        if expected is not None and expected != found:
            raise InputError(manifest_path, f"camera.{key} against the image",
                             expected=expected, found=found)


def _check_segmentation(segmentation: Segmentation, shape_hw: tuple[int, int]) -> None:
    for instance in segmentation.instances:
        mask = np.asarray(instance.mask)
        if mask.shape != tuple(shape_hw) or mask.dtype != bool:
            raise ValueError(f"instance {instance.id}: mask must be bool {tuple(shape_hw)}, "
                             f"got {mask.dtype} {mask.shape}")


def _output_name(capture_dir: Path, manifest: dict, key: str, *, suffix: str) -> str:
    """``manifest[key]`` (default :data:`_DEFAULT_FILES`), a name ending in ``suffix``."""
    value = manifest.get(key)
    if value is None:
        return _DEFAULT_FILES[key]
    if not isinstance(value, str) or not value or Path(value).is_absolute() or ".." in Path(
            value).parts:
        raise InputError(capture_dir / MANIFEST_NAME, key,
                         expected="a file name inside the capture", found=value)
    if not value.endswith(suffix):
        raise InputError(capture_dir / MANIFEST_NAME, key, expected=f"a {suffix} file name",
                         found=value)
    return value


def _set_manifest_key(capture_dir: Path, manifest: dict, key: str, name: str) -> None:
    """Rewrite ``capture.json`` atomically with ``key: name``, every other key kept.

    ``manifest`` is the document read at the start of the call (the output is written
    into the capture in between, ``capture.json`` itself is not).
    """
    if manifest.get(key) == name:
        return
    atomic_write_json(capture_dir / MANIFEST_NAME, {**manifest, key: name})
