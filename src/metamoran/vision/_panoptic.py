"""Panoptic segmentation from query-based transformers models (private).

Mask2Former and DETR-panoptic both predict, for each of Q object queries, class logits
(``num_labels + 1``, the last being "no object") and a low-resolution mask logit map.
:class:`QueryPanopticSegmenter` runs such a model and merges the queries into
non-overlapping instances with the panoptic inference of the reference implementation
(Detectron2's MaskFormer / Mask2Former ``panoptic_inference``; the paper used a
Detectron2 panoptic model, Sec. 4.1), on the real-image part of the model input.

transformers' own ``post_process_panoptic_segmentation`` differs in three ways that
matter here: it thresholds the *score-weighted* mask probabilities, so a query with a
class score below ``mask_threshold`` never has a mask; it gives every pixel to some
query, even where no mask is confident; and it resizes the padded model input's masks
onto the image (Mask2Former's even resizes them to 384 x 384 first), which shifts them
when the processor padded the image at the bottom or right (``pixel_mask``).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ..types import Instance, Segmentation
from ._hf import import_torch, load_local_model, valid_region_hw
from .base import Segmenter, check_image_rgb
from .labels import BACKGROUND_LABELS, vocabulary_from_id2label


class QueryPanopticSegmenter(Segmenter):
    """Base of the query-based panoptic segmenters; subclasses name the model class.

    Parameters
    ----------
    model_dir : path-like
        Local directory holding ``config.json``, the weights and
        ``preprocessor_config.json`` (``save_pretrained`` of model and image processor).
    device : {"auto", "cpu", "cuda"}
        Where to run; ``auto`` picks CUDA when available.
    score_threshold : float
        Minimum class probability of a query to become an instance (0.8, Detectron2's
        ``OBJECT_MASK_THRESHOLD`` for MaskFormer / Mask2Former panoptic).
    mask_threshold : float
        Mask probability above which a pixel belongs to a query's mask.
    overlap_threshold : float
        Minimum fraction of a query's own mask that must survive the pixel-wise
        competition with other queries for it to be kept (0.8, Detectron2's
        ``OVERLAP_THRESHOLD``).
    keep_background : bool
        Keep sky, road, ground, water segments (:data:`labels.BACKGROUND_LABELS`).
    """

    _model_class_name = ""
    _model_types: tuple[str, ...] = ()

    def __init__(self, model_dir: str | Path, *, device: str = "auto",
                 score_threshold: float = 0.8, mask_threshold: float = 0.5,
                 overlap_threshold: float = 0.8, keep_background: bool = False) -> None:
        for option, value in (("score_threshold", score_threshold),
                              ("mask_threshold", mask_threshold),
                              ("overlap_threshold", overlap_threshold)):
            if not 0.0 <= value <= 1.0:
                raise ValueError(f"{option} must be in [0, 1], got {value}")
        self.model_dir = Path(model_dir)
        self.model, self.processor, self.device = load_local_model(
            self.model_dir, self._model_class_name, self._model_types, device)
        self.id2label = {int(k): str(v) for k, v in self.model.config.id2label.items()}
        """Class id -> the model's own class name (from its config)."""
        self.id2vocabulary = vocabulary_from_id2label(self.id2label)
        """Class id -> label in the project's vocabulary."""
        self.score_threshold = float(score_threshold)
        self.mask_threshold = float(mask_threshold)
        self.overlap_threshold = float(overlap_threshold)
        self.keep_background = bool(keep_background)

    def _query_logits(self, outputs: Any) -> tuple[Any, Any]:
        """(class logits (Q, C+1), mask logits (Q, h, w)) of the first image."""
        raise NotImplementedError

    def segment(self, image_rgb: np.ndarray) -> Segmentation:
        """Segment one frame into instances (paper Sec. 4.1).

        Parameters
        ----------
        image_rgb : ndarray, uint8, shape (H, W, 3)

        Returns
        -------
        Segmentation
            One instance per surviving query, ids 1, 2, ... in query order, labels
            mapped by :func:`metamoran.vision.labels.vocabulary_label`, boolean H x W
            masks that do not overlap.

        Notes
        -----
        Detectron2's panoptic inference (no fusion of stuff segments; see
        :func:`_merge_queries`), computed at the resolution the model saw (the resized
        image without its padding) and upsampled to H x W by nearest neighbour: the
        model has no detail finer than its input, and the per-query masks never need
        H x W x Q memory.

        References
        ----------
        Cheng et al., "Per-Pixel Classification is Not All You Need for Semantic
        Segmentation" (MaskFormer, NeurIPS 2021), panoptic inference; paper Sec. 4.1.
        """
        image = check_image_rgb(image_rgb)
        torch = import_torch()
        inputs = self.processor(images=image, return_tensors="pt")
        pixel_values = inputs["pixel_values"].to(self.device)
        with torch.no_grad():
            outputs = self.model(pixel_values=pixel_values)
        class_logits, mask_logits = self._query_logits(outputs)
        valid_hw = valid_region_hw(inputs.get("pixel_mask"), tuple(pixel_values.shape[-2:]))
        segment_map, segments = _merge_queries(
            class_logits, mask_logits, padded_hw=tuple(pixel_values.shape[-2:]),
            valid_hw=valid_hw, score_threshold=self.score_threshold,
            mask_threshold=self.mask_threshold, overlap_threshold=self.overlap_threshold)
        segment_map = _resize_nearest(segment_map, image.shape[:2])
        return self._instances(segment_map, segments)

    def _instances(self, segment_map: np.ndarray,
                   segments: list[tuple[int, int, float]]) -> Segmentation:
        """Turn the segment map into :class:`Instance` records with our labels."""
        instances = []
        for segment_id, class_id, score in segments:
            label = self.id2vocabulary.get(class_id, f"class {class_id}")
            if label in BACKGROUND_LABELS and not self.keep_background:
                continue
            mask = segment_map == segment_id
            if mask.any():
                instances.append(Instance(id=segment_id, label=label, score=score, mask=mask))
        return Segmentation(instances=tuple(instances))


def _merge_queries(class_logits: Any, mask_logits: Any, *, padded_hw: tuple[int, int],
                   valid_hw: tuple[int, int], score_threshold: float, mask_threshold: float,
                   overlap_threshold: float) -> tuple[np.ndarray, list[tuple[int, int, float]]]:
    """Merge query masks into a segment-id map (0 = none) on the valid input region.

    Detectron2 ``panoptic_inference`` (MaskFormer / Mask2Former): keep queries whose
    best class is not "no object" and whose probability exceeds ``score_threshold``;
    upsample their mask probabilities (sigmoid of the logits) bilinearly to the padded
    model input and crop its padding; give each pixel to the query maximising
    ``score * mask_probability``; keep a query if the pixels it wins are at least
    ``overlap_threshold`` of its own mask (probability >= ``mask_threshold``), and give
    it the won pixels inside its own mask. Pixels no kept query claims stay 0.
    """
    torch = import_torch()
    probabilities = torch.softmax(class_logits.float(), dim=-1)
    scores, class_ids = probabilities.max(dim=-1)
    no_object_id = class_logits.shape[-1] - 1
    keep = (class_ids != no_object_id) & (scores > score_threshold)
    valid_h, valid_w = valid_hw
    segment_map = np.zeros((valid_h, valid_w), dtype=np.int32)
    if not bool(keep.any()):
        return segment_map, []
    scores, class_ids = scores[keep], class_ids[keep]
    mask_probabilities = torch.nn.functional.interpolate(
        mask_logits[keep][None].float().sigmoid(), size=padded_hw, mode="bilinear",
        align_corners=False,
    )[0, :, :valid_h, :valid_w]
    owner = (mask_probabilities * scores[:, None, None]).argmax(dim=0)
    n_queries = mask_probabilities.shape[0]
    own_area = (mask_probabilities >= mask_threshold).flatten(1).sum(dim=1)
    won_area = torch.bincount(owner.flatten(), minlength=n_queries)
    # A pixel is in its owner's final mask when the owner's own probability passes too.
    in_final = mask_probabilities.gather(0, owner[None])[0] >= mask_threshold
    final_area = torch.bincount(owner[in_final], minlength=n_queries)
    valid = (own_area > 0) & (won_area > 0) & (final_area > 0)
    valid &= won_area >= overlap_threshold * own_area.clamp(min=1)
    segment_of_query = torch.zeros(n_queries, dtype=torch.int64, device=owner.device)
    segment_of_query[valid] = torch.arange(1, int(valid.sum()) + 1, device=owner.device)
    segment_map = (segment_of_query[owner] * in_final).to(torch.int32).cpu().numpy()
    segments = [(int(segment_of_query[q]), int(class_ids[q]), float(scores[q]))
                for q in torch.nonzero(valid).flatten().tolist()]
    return segment_map, segments


def _resize_nearest(label_map: np.ndarray, shape_hw: tuple[int, int]) -> np.ndarray:
    """Nearest-neighbour resize of an integer map, pixel centres aligned."""
    in_h, in_w = label_map.shape
    out_h, out_w = shape_hw
    rows = np.minimum(((np.arange(out_h) + 0.5) * in_h / out_h).astype(np.int64), in_h - 1)
    cols = np.minimum(((np.arange(out_w) + 0.5) * in_w / out_w).astype(np.int64), in_w - 1)
    return label_map[rows[:, None], cols[None, :]]
