import pytest

from metamoran.types import CLUTTER_LABELS, OBJECT_LABELS
from metamoran.vision.labels import label_role, vocabulary_from_id2label, vocabulary_label


@pytest.mark.parametrize(("model_label", "ours"), [
    # COCO panoptic (things and merged stuff)
    ("car", "car"), ("person", "person"), ("stop sign", "stop sign"), ("train", "train"),
    ("building-other-merged", "building"), ("fence-merged", "fence"),
    ("wall-other-merged", "wall"), ("wall-brick", "wall"), ("wall-stone", "wall"),
    ("house", "building"), ("roof", "building"),
    ("tree-merged", "tree"), ("truck", "truck"), ("pavement-merged", "pavement"),
    ("sky-other-merged", "sky"), ("door-stuff", "door"),
    # Cityscapes / KITTI
    ("traffic sign", "stop sign"), ("rider", "person"), ("pole", "pole"),
    ("vegetation", "tree"), ("sidewalk", "sidewalk"),
    # ADE20K synonyms lists and odd spellings
    ("car, auto, automobile, machine, motorcar", "car"),
    ("person, individual, someone, somebody, mortal, soul", "person"),
    ("building, edifice", "building"), ("fence, fencing", "fence"),
    ("streetlight, street lamp", "pole"), ("  Stop Sign ", "stop sign"),
    ("traffic_light", "traffic light"),
])
def test_model_labels_map_to_vocabulary(model_label, ours):
    assert vocabulary_label(model_label) == ours


def test_roles_follow_capture_format():
    assert all(label_role(label) == "object" for label in OBJECT_LABELS)
    assert all(label_role(label) == "clutter" for label in CLUTTER_LABELS)
    assert label_role(vocabulary_label("sky-other-merged")) == "background"
    assert label_role(vocabulary_label("road")) == "background"
    for occluder in ("cart", "tree", "truck", "bicycle"):
        assert label_role(vocabulary_label(occluder)) == "occluder"


def test_id2label_keys_become_ints():
    mapping = vocabulary_from_id2label({"0": "person", "2": "car", "119": "fence-merged"})
    assert mapping == {0: "person", 2: "car", 119: "fence"}
