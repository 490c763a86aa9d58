"""Vision front-end: instance segmentation and monocular metric depth (paper Sec. 4.1).

Interfaces (:mod:`.base`): ``Segmenter.segment(image_rgb) -> Segmentation`` and
``DepthEstimator.estimate(image_rgb) -> float32 H x W metres (NaN unknown)``, on a uint8
H x W x 3 camera frame. Labels are mapped to the project's vocabulary by :mod:`.labels`.

Implementations, by registry name (:mod:`.registry`: ``SEGMENTERS``, ``DEPTH_ESTIMATORS``):

Segmenters:

- ``file``: :class:`.files.SegmentationFile`, the capture's ``segmentation.json``;
- ``mask2former``: :class:`.mask2former.Mask2FormerSegmenter` (transformers, panoptic);
- ``detr-panoptic``: :class:`.detr_panoptic.DetrPanopticSegmenter` (transformers);
- ``sim``: :class:`.sim.SimSegmenter`, simulator truth through its error model.

Depth estimators:

- ``file``: :class:`.files.DepthFile`, ``mono_depth.npy`` or a KITTI 16-bit PNG;
- ``depth-anything``: :class:`.depth_anything.DepthAnythingEstimator` (metric models);
- ``zoedepth``: :class:`.zoedepth.ZoeDepthEstimator`;
- ``dpt``: :class:`.dpt.DptDepthEstimator` (metric fine-tunes only);
- ``sim``: :class:`.sim.SimDepthEstimator`, simulator z-depth through its error model.

The transformers models load only from a local directory (``save_pretrained`` output,
``local_files_only=True``); torch and transformers (the ``metamoran[vision]`` extra) are
imported only when such a model is constructed, so this package imports without them.
:func:`.registry.load_segmenter` / :func:`.registry.load_depth_estimator` pick the class
from the directory's ``config.json``. :func:`.capture.segment_capture` and
:func:`.capture.estimate_capture_depth` run a front-end on a capture bundle and store
``segmentation.json`` / ``mono_depth.npy`` in it.
"""

from .base import DepthEstimator, Segmenter
from .capture import estimate_capture_depth, read_capture_image, segment_capture
from .labels import label_role, vocabulary_label
from .registry import DEPTH_ESTIMATORS, SEGMENTERS, load_depth_estimator, load_segmenter

__all__ = [
    "Segmenter",
    "DepthEstimator",
    "SEGMENTERS",
    "DEPTH_ESTIMATORS",
    "load_segmenter",
    "load_depth_estimator",
    "segment_capture",
    "estimate_capture_depth",
    "read_capture_image",
    "vocabulary_label",
    "label_role",
]
