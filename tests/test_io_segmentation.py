import json

import numpy as np
import pytest
from pycocotools import mask as coco_mask

from metamoran.errors import InputError
from metamoran.io.segmentation import (
    _runs_of_compressed,
    decode_mask,
    encode_mask,
    read_segmentation,
    segmentation_dict,
    write_segmentation,
)
from metamoran.types import Instance, Segmentation


def _masks():
    rng = np.random.default_rng(0)
    blob = np.zeros((37, 53), dtype=bool)
    blob[4:20, 30:51] = True
    return [blob, rng.random((37, 53)) < 0.3, np.zeros((37, 53), bool), np.ones((37, 53), bool)]


def test_write_read_round_trip_compressed(tmp_path):
    segmentation = Segmentation(instances=tuple(
        Instance(id=k + 1, label=label, score=0.25 * k, mask=mask)
        for k, (label, mask) in enumerate(zip(("car", "person", "stop sign", "building"),
                                              _masks(), strict=True))))
    path = write_segmentation(tmp_path / "segmentation.json", segmentation)
    doc = json.loads(path.read_text())
    assert all(isinstance(i["mask"]["counts"], str) for i in doc["instances"])
    assert doc["instances"][0]["mask"]["size"] == [37, 53]
    back = read_segmentation(path, image_shape=(37, 53))
    assert [(i.id, i.label, i.score) for i in back.instances] == [
        (1, "car", 0.0), (2, "person", 0.25), (3, "stop sign", 0.5), (4, "building", 0.75)]
    for want, got in zip(segmentation.instances, back.instances, strict=True):
        assert got.mask.dtype == bool and got.mask.shape == (37, 53)
        np.testing.assert_array_equal(got.mask, want.mask)


def test_uncompressed_counts_are_column_major():
    # 3 x 2 mask, column-major runs: 1 background, 3 foreground, 2 background
    mask = decode_mask({"size": [3, 2], "counts": [1, 3, 2]})
    assert mask.tolist() == [[False, True], [True, False], [True, False]]
    # our compressed string decodes to the same as pycocotools' own encoder
    assert encode_mask(mask)["counts"] == coco_mask.encode(
        np.asfortranarray(mask.astype(np.uint8)))["counts"].decode()


def _column_major_runs(mask):
    """COCO run lengths written out plainly: background first, column by column."""
    flat = mask.T.reshape(-1)
    runs, current, length = [], False, 0
    for pixel in flat:
        if pixel == current:
            length += 1
        else:
            runs.append(length)
            current, length = pixel, 1
    runs.append(length)
    return runs


def test_compressed_string_run_decoder_matches_plain_runs():
    for mask in _masks():
        rle = encode_mask(mask)
        assert _runs_of_compressed(rle["counts"], path=None, where="m") == \
            _column_major_runs(mask)
        np.testing.assert_array_equal(decode_mask(rle), mask)


def test_counts_not_summing_to_image_size(tmp_path):
    path = tmp_path / "s.json"
    path.write_text(json.dumps({"instances": [
        {"id": 1, "label": "car", "score": 0.9, "mask": {"size": [3, 2], "counts": [1, 3]}}]}))
    with pytest.raises(InputError, match=r"s\.json: instances\[0\]\.mask\.counts \(expected "
                                         r"runs summing to H\*W = 6, found 4\)"):
        read_segmentation(path)


def test_compressed_string_with_wrong_total_is_refused_before_decoding(tmp_path):
    rle = encode_mask(np.ones((4, 4), dtype=bool))
    path = tmp_path / "s.json"
    path.write_text(json.dumps({"instances": [
        {"id": 1, "label": "car", "score": 0.9, "mask": {"size": [3, 3], "counts":
                                                          rle["counts"]}}]}))
    with pytest.raises(InputError, match=r"runs summing to H\*W = 9, found 16"):
        read_segmentation(path)


def test_mask_size_differs_from_image_shape(tmp_path):
    path = write_segmentation(tmp_path / "s.json", Segmentation(instances=(
        Instance(id=1, label="car", score=1.0, mask=np.ones((4, 5), bool)),)))
    with pytest.raises(InputError, match=r"instances\[0\]\.mask\.size \(expected \[5, 4\]"):
        read_segmentation(path, image_shape=(5, 4))


def test_missing_field_and_wrong_type(tmp_path):
    good = segmentation_dict(Segmentation(instances=(
        Instance(id=1, label="car", score=1.0, mask=np.ones((4, 5), bool)),)))
    path = tmp_path / "s.json"
    missing = json.loads(json.dumps(good))
    del missing["instances"][0]["label"]
    path.write_text(json.dumps(missing))
    with pytest.raises(InputError, match=r"s\.json: instances\[0\]\.label \(expected present"):
        read_segmentation(path)
    wrong = json.loads(json.dumps(good))
    wrong["instances"][0]["id"] = 1.5
    path.write_text(json.dumps(wrong))
    with pytest.raises(InputError, match=r"instances\[0\]\.id \(expected integer, found "
                                         r"number 1\.5\)"):
        read_segmentation(path)


def test_duplicate_instance_ids(tmp_path):
    instance = Instance(id=1, label="car", score=1.0, mask=np.ones((2, 2), bool))
    path = write_segmentation(tmp_path / "s.json", Segmentation(instances=(instance,) * 2))
    with pytest.raises(InputError, match=r"instances\[1\]\.id \(expected unique"):
        read_segmentation(path)


def test_invalid_json(tmp_path):
    path = tmp_path / "s.json"
    path.write_text("{not json")
    with pytest.raises(InputError, match=r"s\.json: JSON \(expected valid JSON"):
        read_segmentation(path)
