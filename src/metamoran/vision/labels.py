"""Map the class names of segmentation models to the project's vocabulary.

The pipeline reads three kinds of label (CAPTURE_FORMAT.md, "segmentation.json"):
objects of interest (``car``, ``person``, ``stop sign``), strong clutter (``building``,
``fence``, ``pole``, ``wall``, ``train``) and everything else, which keeps a readable
name (``tree``, ``truck``, ``cart``) and counts as an occluder. Models name their classes
in their training set's own way: COCO panoptic (``building-other-merged``,
``wall-brick``), Cityscapes / KITTI (``traffic sign``, ``rider``), ADE20K (comma-separated
synonyms, ``car, auto, automobile, machine, motorcar``). :func:`vocabulary_label`
normalises all of them.

Background surfaces (sky, road, ground, water) are segmented by panoptic models but are
neither objects nor occluders: they lie behind or beneath every object. Segmenters drop
them by default (:data:`BACKGROUND_LABELS`).
"""

from __future__ import annotations

import re
from collections.abc import Mapping

from ..types import CLUTTER_LABELS, OBJECT_LABELS

__all__ = [
    "OBJECT_LABELS",
    "CLUTTER_LABELS",
    "BACKGROUND_LABELS",
    "vocabulary_label",
    "vocabulary_from_id2label",
    "label_role",
]

BACKGROUND_LABELS = frozenset({
    "sky", "road", "pavement", "sidewalk", "ground", "terrain", "grass", "dirt", "sand",
    "gravel", "snow", "sea", "river", "water", "floor", "ceiling", "playingfield",
    "platform", "railroad", "field", "earth", "mountain", "hill",
})
"""Labels (after :func:`vocabulary_label`) of surfaces behind or below every object.

Sources: COCO-panoptic stuff classes (``sky-other-merged``, ``road``,
``pavement-merged``, ``grass-merged``, ...), Cityscapes (``road``, ``sidewalk``,
``terrain``, ``sky``) and ADE20K (``earth, ground``, ``field``).
"""

_SYNONYMS = {
    # Objects of interest. Cityscapes / KITTI have no stop-sign class, only "traffic
    # sign"; the paper's objects of interest are "cars, persons, traffic signs" and its
    # segmenter was trained on KITTI (Sec. 4.1), so a traffic sign is the sign object.
    "traffic sign": "stop sign",
    "stopsign": "stop sign",
    "rider": "person",
    "pedestrian": "person",
    "automobile": "car",
    # Strong clutter (Sec. 5.2: "buildings, fences and lamp posts").
    "house": "building",
    "roof": "building",
    "skyscraper": "building",
    "edifice": "building",
    "streetlight": "pole",
    "street lamp": "pole",
    "lamp post": "pole",
    "lamppost": "pole",
    "fencing": "fence",
    "guard rail": "fence",
    "guardrail": "fence",
    # Vegetation keeps a readable common name.
    "vegetation": "tree",
}

_STUFF_SUFFIXES = ("-merged", "-other", "-stuff")
_WALL_PREFIX = "wall-"


def vocabulary_label(model_label: str) -> str:
    """The project's label for a segmentation model's class name.

    Parameters
    ----------
    model_label : str
        The class name from the model's ``config.id2label``.

    Returns
    -------
    str
        ``car``, ``person``, ``stop sign``, a strong-clutter label, or the class's
        readable base name (lower case, COCO ``-merged`` / ``-other`` / ``-stuff``
        suffixes and ADE20K synonyms removed), e.g. ``tree-merged`` -> ``tree``.

    Notes
    -----
    Rules, in order: lower-case and strip; keep the first of comma-separated ADE20K
    synonyms; replace ``_`` by a space except in known spellings; strip COCO-panoptic
    suffixes repeatedly (``building-other-merged`` -> ``building``); any
    ``wall-<material>`` is ``wall``; then the synonym table (``traffic sign`` ->
    ``stop sign``, ``house`` -> ``building``, ``streetlight`` -> ``pole``, ...).

    References
    ----------
    Paper Sec. 4.1 (segmentation labels) and Sec. 5.2 (strong reflectors: buildings,
    fences, lamp posts); CAPTURE_FORMAT.md, "segmentation.json".
    """
    label = str(model_label).strip().lower()
    label = label.split(",")[0].strip()
    if label in _SYNONYMS:
        return _SYNONYMS[label]
    label = label.replace("_", " ")
    stripped = True
    while stripped:
        stripped = False
        for suffix in _STUFF_SUFFIXES:
            if label.endswith(suffix):
                label = label[: -len(suffix)]
                stripped = True
    if label.startswith(_WALL_PREFIX):
        label = "wall"
    label = re.sub(r"\s+", " ", label).strip()
    return _SYNONYMS.get(label, label)


def vocabulary_from_id2label(id2label: Mapping[int | str, str]) -> dict[int, str]:
    """Map a model config's ``id2label`` (keys may be strings in JSON) to our labels."""
    return {int(class_id): vocabulary_label(name) for class_id, name in id2label.items()}


def label_role(label: str) -> str:
    """``"object"``, ``"clutter"``, ``"background"`` or ``"occluder"`` for a label.

    ``label`` is in the project's vocabulary (pass model names through
    :func:`vocabulary_label` first). Whether an object-of-interest instance is the one
    being ranged or out-of-interest clutter is the pipeline's decision, not the label's.
    """
    if label in OBJECT_LABELS:
        return "object"
    if label in CLUTTER_LABELS:
        return "clutter"
    if label in BACKGROUND_LABELS:
        return "background"
    return "occluder"
