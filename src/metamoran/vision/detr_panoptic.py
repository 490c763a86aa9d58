"""DETR panoptic segmentation from a local transformers checkpoint.

References
----------
Carion et al., "End-to-End Object Detection with Transformers", ECCV 2020 (panoptic
head, Sec. 4.4). Paper Sec. 4.1. Checkpoints such as DETR-ResNet-50-panoptic, saved
with ``save_pretrained`` to a local directory.
"""

from __future__ import annotations

from typing import Any

from ._panoptic import QueryPanopticSegmenter

__all__ = ["DetrPanopticSegmenter"]


class DetrPanopticSegmenter(QueryPanopticSegmenter):
    """Panoptic segmentation with transformers' ``DetrForSegmentation``.

    Parameters and options: see :class:`metamoran.vision._panoptic.QueryPanopticSegmenter`.
    """

    name = "detr-panoptic"
    _model_class_name = "DetrForSegmentation"
    _model_types = ("detr",)

    def _query_logits(self, outputs: Any) -> tuple[Any, Any]:
        return outputs.logits[0], outputs.pred_masks[0]
