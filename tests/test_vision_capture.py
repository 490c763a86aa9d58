import json

import numpy as np
import pytest
from PIL import Image

from metamoran.errors import InputError
from metamoran.io.segmentation import read_segmentation
from metamoran.types import Instance, Segmentation
from metamoran.vision.base import DepthEstimator, Segmenter
from metamoran.vision.capture import (
    estimate_capture_depth,
    read_capture_image,
    segment_capture,
)


class _HalfSegmenter(Segmenter):
    """Labels the left half of any image a car and records what it saw."""

    name = "half"

    def segment(self, image_rgb):
        self.seen = image_rgb
        mask = np.zeros(image_rgb.shape[:2], dtype=bool)
        mask[:, : image_rgb.shape[1] // 2] = True
        return Segmentation((Instance(id=1, label="car", score=0.75, mask=mask),))


class _RowDepth(DepthEstimator):
    """Depth = 10 m + row index (float64, one unknown pixel), to test the writer."""

    name = "rows"

    def estimate(self, image_rgb):
        h, w = image_rgb.shape[:2]
        depth = 10.0 + np.repeat(np.arange(h, dtype=np.float64)[:, None], w, axis=1)
        depth[0, 0] = -1.0
        return depth


def _capture(tmp_path, *, height=12, width=16, mode="RGB", extra=None):
    rng = np.random.default_rng(1)
    rgb = rng.integers(0, 256, (height, width, 3), dtype=np.uint8)
    Image.fromarray(rgb).convert(mode).save(tmp_path / "image.png")
    manifest = {"format": "metamoran.capture", "version": 1,
                "radar": {"board": "mmwcas", "data": "radar/", "frame": 1},
                "camera": {"image": "image.png", "width": width, "height": height,
                           "K": [[20, 0, 8], [0, 20, 6], [0, 0, 1]], "dist": [0, 0, 0, 0, 0]},
                "truth": "truth.json", **(extra or {})}
    (tmp_path / "capture.json").write_text(json.dumps(manifest))
    return tmp_path, rgb, manifest


def test_read_capture_image_from_manifest(tmp_path):
    root, rgb, _ = _capture(tmp_path)
    np.testing.assert_array_equal(read_capture_image(root), rgb)
    root, _, _ = _capture(tmp_path, mode="RGBA")
    image = read_capture_image(root)
    assert image.dtype == np.uint8 and image.shape == (12, 16, 3)


def test_segment_capture_writes_file_and_keeps_manifest_keys(tmp_path):
    root, rgb, manifest = _capture(tmp_path)
    segmenter = _HalfSegmenter()
    result = segment_capture(root, segmenter)
    np.testing.assert_array_equal(segmenter.seen, rgb)
    stored = read_segmentation(root / "segmentation.json", image_shape=(12, 16))
    assert [(i.id, i.label, i.score) for i in stored.instances] == [(1, "car", 0.75)]
    np.testing.assert_array_equal(stored.instances[0].mask, result.instances[0].mask)
    new_manifest = json.loads((root / "capture.json").read_text())
    assert new_manifest == {**manifest, "segmentation": "segmentation.json"}
    assert not [p for p in root.iterdir() if p.name.startswith(".")]  # no temp files left


def test_estimate_capture_depth_writes_float32_and_respects_manifest_name(tmp_path):
    root, _, manifest = _capture(tmp_path, extra={"mono_depth": "depth/mono.npy"})
    depth = estimate_capture_depth(root, _RowDepth())
    stored = np.load(root / "depth" / "mono.npy")
    assert stored.dtype == np.float32 and stored.shape == (12, 16)
    assert np.isnan(stored[0, 0]) and np.isnan(stored).sum() == 1
    assert stored[5, 3] == 15.0
    np.testing.assert_array_equal(stored, depth)
    assert json.loads((root / "capture.json").read_text()) == manifest


def test_bad_output_name_fails_before_the_model_runs(tmp_path):
    class _MustNotRun(DepthEstimator):
        name = "must-not-run"

        def estimate(self, image_rgb):
            raise AssertionError("estimator ran although the output name is bad")

    root, _, manifest = _capture(tmp_path, extra={"mono_depth": "mono.png"})
    with pytest.raises(InputError, match=r"capture\.json: mono_depth \(expected a \.npy file"
                                         r" name, found mono\.png\)"):
        estimate_capture_depth(root, _MustNotRun())
    assert json.loads((root / "capture.json").read_text()) == manifest
    assert not (root / "mono.png").exists()


def test_capture_errors(tmp_path):
    root, _, manifest = _capture(tmp_path)
    manifest["camera"]["width"] = 17
    (root / "capture.json").write_text(json.dumps(manifest))
    with pytest.raises(InputError, match="camera.width"):
        read_capture_image(root)
    del manifest["camera"]
    (root / "capture.json").write_text(json.dumps(manifest))
    with pytest.raises(InputError, match="camera.image"):
        segment_capture(root, _HalfSegmenter())
    assert not (root / "segmentation.json").exists()
    _capture(tmp_path, extra={"mono_depth": "../outside.npy"})
    with pytest.raises(InputError, match="inside the capture"):
        estimate_capture_depth(root, _RowDepth())
    Image.fromarray(np.zeros((12, 16), dtype=np.uint16)).save(root / "image.png")
    with pytest.raises(InputError, match="8-bit"):
        read_capture_image(root)
