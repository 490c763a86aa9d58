"""Pick a segmenter or depth estimator by name.

``SEGMENTERS[name](...)`` / ``DEPTH_ESTIMATORS[name](...)`` construct one; the
constructors differ (a model directory, a file, a simulator render), see each class.
:func:`load_segmenter` / :func:`load_depth_estimator` open a local transformers model
directory and, with ``kind="auto"``, choose the implementation from its ``config.json``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ..errors import InputError
from ._hf import read_model_type
from .base import DepthEstimator, Segmenter
from .depth_anything import DepthAnythingEstimator
from .detr_panoptic import DetrPanopticSegmenter
from .dpt import DptDepthEstimator
from .files import DepthFile, SegmentationFile
from .mask2former import Mask2FormerSegmenter
from .sim import SimDepthEstimator, SimSegmenter
from .zoedepth import ZoeDepthEstimator

__all__ = [
    "SEGMENTERS",
    "DEPTH_ESTIMATORS",
    "MODEL_SEGMENTERS",
    "MODEL_DEPTH_ESTIMATORS",
    "load_segmenter",
    "load_depth_estimator",
    "detect_kind",
]

SEGMENTERS: dict[str, type[Segmenter]] = {
    "file": SegmentationFile,
    "mask2former": Mask2FormerSegmenter,
    "detr-panoptic": DetrPanopticSegmenter,
    "sim": SimSegmenter,
}
"""Segmenter classes by name."""

DEPTH_ESTIMATORS: dict[str, type[DepthEstimator]] = {
    "file": DepthFile,
    "depth-anything": DepthAnythingEstimator,
    "zoedepth": ZoeDepthEstimator,
    "dpt": DptDepthEstimator,
    "sim": SimDepthEstimator,
}
"""Depth estimator classes by name."""

MODEL_SEGMENTERS = ("mask2former", "detr-panoptic")
"""The names in :data:`SEGMENTERS` that load a transformers model directory."""

MODEL_DEPTH_ESTIMATORS = ("depth-anything", "zoedepth", "dpt")
"""The names in :data:`DEPTH_ESTIMATORS` that load a transformers model directory."""


def load_segmenter(model_dir: str | Path, *, kind: str = "auto", device: str = "auto",
                   **options: Any) -> Segmenter:
    """Open a local transformers segmentation model.

    Parameters
    ----------
    model_dir : path-like
        Directory written by ``save_pretrained`` (model and image processor).
    kind : {"auto", "mask2former", "detr-panoptic"}
        ``auto`` reads ``model_type`` from ``config.json``.
    device : {"auto", "cpu", "cuda"}
    **options
        Passed to the segmenter (``score_threshold``, ``keep_background``, ...).

    Raises
    ------
    InputError
        If the directory holds no supported model.
    """
    return _load_model("segmentation", model_dir, kind=kind, device=device, options=options)


def load_depth_estimator(model_dir: str | Path, *, kind: str = "auto", device: str = "auto",
                         **options: Any) -> DepthEstimator:
    """Open a local transformers metric depth model.

    Parameters
    ----------
    model_dir : path-like
        Directory written by ``save_pretrained`` (model and image processor).
    kind : {"auto", "depth-anything", "zoedepth", "dpt"}
        ``auto`` reads ``model_type`` from ``config.json``.
    device : {"auto", "cpu", "cuda"}
    **options
        Passed to the estimator (``assume_metric=True`` for DPT).
    """
    return _load_model("depth", model_dir, kind=kind, device=device, options=options)


def detect_kind(model_dir: str | Path, *, task: str) -> str:
    """The registry name of the implementation for a local model directory.

    Parameters
    ----------
    model_dir : path-like
        Directory with a transformers ``config.json``.
    task : {"segmentation", "depth"}

    Returns
    -------
    str
        A name in :data:`MODEL_SEGMENTERS` or :data:`MODEL_DEPTH_ESTIMATORS`.

    Raises
    ------
    InputError
        If no implementation accepts the directory's ``model_type``.
    """
    names, table = _model_table(task)
    model_type = read_model_type(model_dir)
    for name in names:
        if model_type in table[name]._model_types:
            return name
    accepted = sorted(t for name in names for t in table[name]._model_types)
    raise InputError(Path(model_dir) / "config.json", "model_type",
                     expected=" or ".join(accepted), found=model_type)


def _model_table(task: str) -> tuple[tuple[str, ...], dict[str, type]]:
    """(names that load a model directory, registry) of ``task``."""
    if task == "segmentation":
        return MODEL_SEGMENTERS, SEGMENTERS
    if task == "depth":
        return MODEL_DEPTH_ESTIMATORS, DEPTH_ESTIMATORS
    raise ValueError(f"task must be 'segmentation' or 'depth', got {task!r}")


def _load_model(task: str, model_dir: str | Path, *, kind: str, device: str,
                options: dict[str, Any]) -> Any:
    names, table = _model_table(task)
    if kind == "auto":
        kind = detect_kind(model_dir, task=task)
    if kind not in names:
        raise ValueError(f"kind must be 'auto' or one of {names}, got {kind!r}")
    return table[kind](model_dir, device=device, **options)
