"""Mask2Former panoptic segmentation from a local transformers checkpoint.

References
----------
Cheng et al., "Masked-attention Mask Transformer for Universal Image Segmentation",
CVPR 2022. Paper Sec. 4.1 (the paper used a Detectron2 panoptic model; any COCO- or
Cityscapes-panoptic Mask2Former checkpoint saved with ``save_pretrained`` works here).
"""

from __future__ import annotations

from typing import Any

from ._panoptic import QueryPanopticSegmenter

__all__ = ["Mask2FormerSegmenter"]


class Mask2FormerSegmenter(QueryPanopticSegmenter):
    """Panoptic segmentation with transformers' ``Mask2FormerForUniversalSegmentation``.

    Parameters and options: see :class:`metamoran.vision._panoptic.QueryPanopticSegmenter`.
    """

    name = "mask2former"
    _model_class_name = "Mask2FormerForUniversalSegmentation"
    _model_types = ("mask2former",)

    def _query_logits(self, outputs: Any) -> tuple[Any, Any]:
        return outputs.class_queries_logits[0], outputs.masks_queries_logits[0]
