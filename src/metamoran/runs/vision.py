"""The local vision models of a run: each loaded on first use, kept for a batch."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from .loading import load_for_run
from .settings import RunSettings

__all__ = ["VisionModels", "with_vision"]


class VisionModels:
    """The local vision models of ``settings.segmenter_dir`` and ``settings.depth_dir``,
    each loaded on first use and kept for the captures that follow (one batch loads each
    once)."""

    def __init__(self, settings: RunSettings) -> None:
        self._settings = settings
        self._segmenter = None
        self._depth_estimator = None

    def segmenter(self):
        """The :class:`~metamoran.vision.base.Segmenter` of ``settings.segmenter_dir``."""
        if self._segmenter is None:
            from ..vision.registry import load_segmenter

            self._segmenter = load_segmenter(self._settings.segmenter_dir)
        return self._segmenter

    def depth_estimator(self):
        """The depth estimator of ``settings.depth_dir``."""
        if self._depth_estimator is None:
            from ..vision.registry import load_depth_estimator

            self._depth_estimator = load_depth_estimator(self._settings.depth_dir)
        return self._depth_estimator


def with_vision(capture: Path, loaded, settings: RunSettings, models: VisionModels,
                progress: Callable[[str], None]):
    """The capture after the models wrote what it lacks into its folder (segmentation,
    then monocular depth), when the settings name them and it has an image; reloaded."""
    from ..vision.capture import estimate_capture_depth, segment_capture

    if (loaded.segmentation is None and settings.segmenter_dir is not None
            and loaded.image is not None):
        progress("segmenting the camera image")
        segment_capture(capture, models.segmenter())
        loaded = load_for_run(capture, settings, progress)
    if (loaded.mono_depth_m is None and settings.depth_dir is not None
            and loaded.image is not None):
        progress("estimating monocular depth")
        estimate_capture_depth(capture, models.depth_estimator())
        loaded = load_for_run(capture, settings, progress)
    return loaded
