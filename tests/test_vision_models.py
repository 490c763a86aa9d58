"""Vision front-ends on tiny, randomly initialised transformers models.

Each model is built from a tiny config, saved with ``save_pretrained`` together with its
image processor, and loaded back through the same code path as a user's checkpoint.
"""

import json

import numpy as np
import pytest
import torch
from PIL import Image
from transformers import (
    DepthAnythingConfig,
    DepthAnythingForDepthEstimation,
    DetrConfig,
    DetrForObjectDetection,
    DetrForSegmentation,
    DetrImageProcessor,
    Dinov2Config,
    DPTConfig,
    DPTForDepthEstimation,
    DPTImageProcessor,
    Mask2FormerConfig,
    Mask2FormerForUniversalSegmentation,
    Mask2FormerImageProcessor,
    ResNetConfig,
    SwinConfig,
    ZoeDepthConfig,
    ZoeDepthForDepthEstimation,
    ZoeDepthImageProcessor,
)

from metamoran.cli.main import main
from metamoran.errors import InputError
from metamoran.io.segmentation import read_segmentation
from metamoran.vision import _depth, _panoptic
from metamoran.vision._hf import resolve_device
from metamoran.vision.depth_anything import DepthAnythingEstimator
from metamoran.vision.detr_panoptic import DetrPanopticSegmenter
from metamoran.vision.dpt import DptDepthEstimator
from metamoran.vision.mask2former import Mask2FormerSegmenter
from metamoran.vision.registry import (
    DEPTH_ESTIMATORS,
    SEGMENTERS,
    load_depth_estimator,
    load_segmenter,
)
from metamoran.vision.zoedepth import ZoeDepthEstimator

COCO_NAMES = {0: "person", 1: "car", 2: "stop sign", 3: "building-other-merged",
              4: "fence-merged", 5: "sky-other-merged", 6: "tree-merged"}
FOUR_STAGES = ["stage1", "stage2", "stage3", "stage4"]


def _image(height, width, seed=0):
    return np.random.default_rng(seed).integers(0, 256, (height, width, 3), dtype=np.uint8)


def _force_class(linear, class_id):
    """Make a classifier predict ``class_id`` for every query with probability ~1."""
    with torch.no_grad():
        linear.weight.zero_()
        linear.bias.fill_(-10.0)
        linear.bias[class_id] = 10.0


def _same_mask_for_all_queries(mask_embedder):
    """Give every query one mask (a fixed embedding): the first query wins every tie,
    so exactly one instance survives, covering the pixels where that mask is > 0.5."""
    last = [m for m in mask_embedder.modules() if isinstance(m, torch.nn.Linear)][-1]
    with torch.no_grad():
        last.weight.zero_()
        last.bias.copy_(torch.linspace(-1.0, 1.0, last.bias.numel()))


def _save(model, processor, path):
    model.save_pretrained(path)
    processor.save_pretrained(path)
    return path


def _mask2former(path, *, forced_class=None):
    torch.manual_seed(0)
    swin = SwinConfig(image_size=64, patch_size=4, embed_dim=16, depths=[1, 1, 1, 1],
                      num_heads=[1, 1, 1, 1], window_size=4, out_features=FOUR_STAGES)
    config = Mask2FormerConfig(
        backbone_config=swin, num_labels=len(COCO_NAMES), id2label=COCO_NAMES,
        label2id={v: k for k, v in COCO_NAMES.items()}, hidden_dim=32, mask_feature_size=32,
        feature_size=32, encoder_layers=1, decoder_layers=2, num_queries=8,
        encoder_feedforward_dim=32, dim_feedforward=32, num_attention_heads=2)
    model = Mask2FormerForUniversalSegmentation(config).eval()
    if forced_class is not None:
        _force_class(model.class_predictor, forced_class)
        _same_mask_for_all_queries(
            model.model.transformer_module.decoder.mask_predictor.mask_embedder)
    processor = Mask2FormerImageProcessor(size={"shortest_edge": 32, "longest_edge": 64},
                                          size_divisor=32)
    return _save(model, processor, path)


def _detr_config():
    resnet = ResNetConfig(embedding_size=8, hidden_sizes=[8, 8, 8, 8], depths=[1, 1, 1, 1],
                          layer_type="basic", out_features=FOUR_STAGES)
    return DetrConfig(
        use_timm_backbone=False, backbone_config=resnet, num_queries=8, d_model=32,
        encoder_layers=1, decoder_layers=1, encoder_attention_heads=8,
        decoder_attention_heads=8, encoder_ffn_dim=16, decoder_ffn_dim=16,
        num_labels=len(COCO_NAMES), id2label=COCO_NAMES,
        label2id={v: k for k, v in COCO_NAMES.items()})


def _detr_processor():
    return DetrImageProcessor(size={"shortest_edge": 32, "longest_edge": 48})


def _depth_anything(path, *, metric=True, head_bias=None):
    torch.manual_seed(0)
    dinov2 = Dinov2Config(image_size=28, patch_size=14, hidden_size=16, num_hidden_layers=4,
                          num_attention_heads=2, intermediate_size=32,
                          reshape_hidden_states=False, out_features=FOUR_STAGES)
    config = DepthAnythingConfig(
        backbone_config=dinov2, depth_estimation_type="metric" if metric else "relative",
        max_depth=80, reassemble_hidden_size=16, fusion_hidden_size=16,
        neck_hidden_sizes=[8, 8, 8, 8], head_hidden_size=8)
    model = DepthAnythingForDepthEstimation(config).eval()
    if head_bias is not None:
        with torch.no_grad():
            model.head.conv3.weight.zero_()
            model.head.conv3.bias.fill_(head_bias)
    processor = DPTImageProcessor(size={"height": 28, "width": 42}, keep_aspect_ratio=True,
                                  ensure_multiple_of=14, resample=2)
    return _save(model, processor, path)


@pytest.fixture(scope="module")
def models(tmp_path_factory):
    root = tmp_path_factory.mktemp("tiny_models")
    paths = {
        "mask2former": _mask2former(root / "m2f"),
        "mask2former-building": _mask2former(root / "m2f_building", forced_class=3),
        "mask2former-sky": _mask2former(root / "m2f_sky", forced_class=5),
        "depth-anything": _depth_anything(root / "da", head_bias=0.0),
    }
    torch.manual_seed(0)
    paths["detr-panoptic"] = _save(DetrForSegmentation(_detr_config()).eval(),
                                   _detr_processor(), root / "detr")
    paths["detr-detection"] = _save(DetrForObjectDetection(_detr_config()).eval(),
                                    _detr_processor(), root / "detr_det")
    return paths


def _check_segmentation(segmentation, shape_hw):
    ids = [instance.id for instance in segmentation.instances]
    assert len(set(ids)) == len(ids) and all(i >= 1 for i in ids)
    coverage = np.zeros(shape_hw, dtype=int)
    for instance in segmentation.instances:
        assert instance.mask.dtype == bool and instance.mask.shape == shape_hw
        assert instance.mask.any() and 0.0 <= instance.score <= 1.0
        coverage += instance.mask
    assert coverage.max(initial=0) <= 1  # panoptic: instances never overlap


def test_mask2former_loads_by_config_and_maps_labels(models):
    segmenter = load_segmenter(models["mask2former-building"], device="cpu")
    assert isinstance(segmenter, Mask2FormerSegmenter) and segmenter.device == "cpu"
    assert segmenter.id2label == COCO_NAMES
    assert segmenter.id2vocabulary[3] == "building" and segmenter.id2vocabulary[4] == "fence"
    segmentation = segmenter.segment(_image(45, 70))
    assert len(segmentation.instances) == 1, "one query wins all ties"
    assert {i.label for i in segmentation.instances} == {"building"}
    assert all(i.score > 0.99 for i in segmentation.instances)
    _check_segmentation(segmentation, (45, 70))


def test_background_segments_dropped_unless_asked(models):
    image = _image(40, 64)  # the tiny Swin needs > 1 x 1 features at stride 32
    assert SEGMENTERS["mask2former"](models["mask2former-sky"]).segment(image).instances == ()
    kept = SEGMENTERS["mask2former"](models["mask2former-sky"], keep_background=True)
    segmentation = kept.segment(image)
    assert segmentation.instances and {i.label for i in segmentation.instances} == {"sky"}


def test_random_mask2former_gives_valid_panoptic_output(models):
    segmenter = load_segmenter(models["mask2former"], kind="mask2former",
                               score_threshold=0.0, overlap_threshold=0.0)
    segmentation = segmenter.segment(_image(33, 51))
    assert segmentation.instances
    assert {i.label for i in segmentation.instances} <= {
        "person", "car", "stop sign", "building", "fence", "tree"}
    _check_segmentation(segmentation, (33, 51))


def _literal_panoptic(class_logits, mask_probs, score_t, mask_t, overlap_t):
    """Detectron2's panoptic inference written pixel by pixel (the reference)."""
    probs = np.exp(class_logits - class_logits.max(1, keepdims=True))
    probs /= probs.sum(1, keepdims=True)
    kept = [q for q in range(len(probs))
            if probs[q].argmax() != probs.shape[1] - 1 and probs[q].max() > score_t]
    height, width = mask_probs.shape[1:]
    owner = np.full((height, width), -1)
    for v in range(height):
        for u in range(width):
            weighted = [probs[q].max() * mask_probs[q, v, u] for q in kept]
            owner[v, u] = kept[int(np.argmax(weighted))]
    segment_map, labels = np.zeros((height, width), dtype=int), {}
    for q in kept:
        won, own = owner == q, mask_probs[q] >= mask_t
        if won.sum() and own.sum() and (won & own).sum() and won.sum() / own.sum() >= overlap_t:
            segment_map[won & own] = len(labels) + 1
            labels[len(labels) + 1] = int(probs[q].argmax())
    return segment_map, labels


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_merge_equals_literal_panoptic_inference_on_random_queries(seed):
    generator = torch.Generator().manual_seed(seed)
    class_logits = 2.0 * torch.randn(12, 6, generator=generator)
    mask_logits = 3.0 * torch.randn(12, 10, 14, generator=generator)
    segment_map, segments = _panoptic._merge_queries(
        class_logits, mask_logits, padded_hw=(10, 14), valid_hw=(10, 14),
        score_threshold=0.3, mask_threshold=0.5, overlap_threshold=0.4)
    expected_map, expected_classes = _literal_panoptic(
        class_logits.numpy(), mask_logits.sigmoid().numpy(), 0.3, 0.5, 0.4)
    assert len(segments) >= 2
    assert {s[0]: s[1] for s in segments} == expected_classes
    np.testing.assert_array_equal(segment_map, expected_map)


def test_detr_merge_equals_literal_panoptic_inference(models):
    options = {"score_threshold": 0.1, "mask_threshold": 0.5, "overlap_threshold": 0.3}
    segmenter = load_segmenter(models["detr-panoptic"], **options)
    assert isinstance(segmenter, DetrPanopticSegmenter)
    image = _image(32, 48, seed=3)  # the processor's own size: no resize, no padding
    ours = segmenter.segment(image)
    inputs = segmenter.processor(images=image, return_tensors="pt")
    assert tuple(inputs["pixel_values"].shape[-2:]) == (32, 48)
    with torch.no_grad():
        outputs = segmenter.model(pixel_values=inputs["pixel_values"])
    mask_probs = torch.nn.functional.interpolate(
        outputs.pred_masks.sigmoid(), size=(32, 48), mode="bilinear", align_corners=False)[0]
    segment_map, class_ids = _literal_panoptic(
        outputs.logits[0].numpy(), mask_probs.numpy(), 0.1, 0.5, 0.3)
    expected = {i: segmenter.id2vocabulary[c] for i, c in class_ids.items()}
    expected = {i: label for i, label in expected.items() if label != "sky"}
    assert ours.instances and {i.id: i.label for i in ours.instances} == expected
    for instance in ours.instances:
        np.testing.assert_array_equal(instance.mask, segment_map == instance.id)


def test_detection_checkpoint_refused_for_panoptic(models):
    with pytest.raises(InputError, match="missing"):
        load_segmenter(models["detr-detection"], kind="detr-panoptic")


def test_wrong_kind_and_missing_dir_are_input_errors(models, tmp_path):
    with pytest.raises(InputError, match="model_type"):
        load_segmenter(models["detr-panoptic"], kind="mask2former")
    with pytest.raises(InputError, match="model_type"):
        load_depth_estimator(models["mask2former"])
    with pytest.raises(InputError, match="no such directory"):
        load_segmenter("facebook/mask2former-swin-large-coco-panoptic")  # never a hub id
    with pytest.raises(ValueError, match="kind"):
        load_segmenter(models["mask2former"], kind="yolo")


def test_merge_crops_padding_before_resizing():
    """Masks on a padded input (valid 8 x 8 of 8 x 12) land where the image is."""
    mask_logits = torch.full((2, 8, 12), -10.0)
    mask_logits[0, :, :4] = 10.0
    mask_logits[1, :, 4:] = 10.0
    class_logits = torch.tensor([[8.0, -8.0, -8.0], [-8.0, 8.0, -8.0]])
    segment_map, segments = _panoptic._merge_queries(
        class_logits, mask_logits, padded_hw=(8, 12), valid_hw=(8, 8), score_threshold=0.5,
        mask_threshold=0.5, overlap_threshold=0.3)
    assert [(s[0], s[1]) for s in segments] == [(1, 0), (2, 1)]
    full = _panoptic._resize_nearest(segment_map, (16, 16))
    assert (full[:, :8] == 1).all() and (full[:, 8:] == 2).all()


def test_depth_anything_metric_output_in_metres(models):
    estimator = load_depth_estimator(models["depth-anything"], device="cpu")
    assert isinstance(estimator, DepthAnythingEstimator)
    depth_m = estimator.estimate(_image(37, 61))
    assert depth_m.dtype == np.float32 and depth_m.shape == (37, 61)
    # Head forced to sigmoid(0) * max_depth: 0.5 * 80 m everywhere.
    np.testing.assert_allclose(depth_m, 40.0, rtol=1e-5)


def test_relative_depth_anything_refused(tmp_path):
    path = _depth_anything(tmp_path / "relative", metric=False)
    with pytest.raises(InputError, match="depth_estimation_type"):
        DEPTH_ESTIMATORS["depth-anything"](path)


def test_dpt_requires_assume_metric_and_crops_centre_padding(tmp_path):
    torch.manual_seed(0)
    config = DPTConfig(hidden_size=16, num_hidden_layers=4, num_attention_heads=2,
                       intermediate_size=32, image_size=32, patch_size=8,
                       neck_hidden_sizes=[8, 8, 8, 8], fusion_hidden_size=16,
                       backbone_out_indices=[0, 1, 2, 3])
    processor = DPTImageProcessor(size={"height": 32, "width": 32}, keep_aspect_ratio=False,
                                  do_pad=True, size_divisor=24)
    path = _save(DPTForDepthEstimation(config).eval(), processor, tmp_path / "dpt")
    with pytest.raises(ValueError, match="assume_metric"):
        load_depth_estimator(path)
    estimator = load_depth_estimator(path, assume_metric=True)
    assert isinstance(estimator, DptDepthEstimator)
    image = _image(30, 50)
    inputs = estimator.processor(images=image, return_tensors="pt")
    assert tuple(inputs["pixel_values"].shape[-2:]) == (48, 48)  # 32 padded 8 each side
    assert estimator._valid_box((30, 50), inputs, image) == (8 / 48, 8 / 48, 32 / 48, 32 / 48)
    depth_m = estimator.estimate(image)
    assert depth_m.dtype == np.float32 and depth_m.shape == (30, 50)
    assert np.isfinite(depth_m).any() and (depth_m[np.isfinite(depth_m)] > 0).all()


def test_zoedepth_removes_reflect_padding(tmp_path):
    from transformers import BeitConfig

    torch.manual_seed(0)
    beit = BeitConfig(image_size=32, patch_size=8, hidden_size=16, num_hidden_layers=4,
                      num_attention_heads=2, intermediate_size=32, out_indices=[1, 2, 3, 4],
                      reshape_hidden_states=False, add_fpn=False,
                      use_relative_position_bias=True)
    config = ZoeDepthConfig(
        backbone_config=beit, neck_hidden_sizes=[8, 8, 8, 8], fusion_hidden_size=16,
        reassemble_hidden_size=16, num_relative_features=8, bottleneck_features=16,
        bin_embedding_dim=16, num_attractors=[4, 2, 2, 1], patch_size=8,
        bin_configurations=[{"n_bins": 8, "min_depth": 0.001, "max_depth": 80.0,
                             "name": "kitti"}])
    processor = ZoeDepthImageProcessor(size={"height": 32, "width": 48}, ensure_multiple_of=8)
    path = _save(ZoeDepthForDepthEstimation(config).eval(), processor, tmp_path / "zoe")
    estimator = load_depth_estimator(path)
    assert isinstance(estimator, ZoeDepthEstimator)
    image = _image(30, 50)
    # int(sqrt(30 / 2) * 3) = 11 rows and int(sqrt(50 / 2) * 3) = 15 columns each side.
    assert estimator._valid_box((30, 50), None, image) == (11 / 52, 15 / 80, 30 / 52, 50 / 80)
    depth_m = estimator.estimate(image)
    assert depth_m.dtype == np.float32 and depth_m.shape == (30, 50)
    finite = depth_m[np.isfinite(depth_m)]
    assert finite.size and (finite > 0).all() and (finite <= 80.0).all()


def test_crop_and_resize_takes_the_box():
    predicted = torch.arange(12, dtype=torch.float32).repeat(4, 1)  # value = column
    out = _depth._crop_and_resize(predicted, (0.0, 2 / 12, 1.0, 8 / 12), (4, 8))
    np.testing.assert_allclose(out, np.tile(np.arange(2, 10, dtype=np.float32), (4, 1)))


def test_device_option():
    assert resolve_device("cpu") == "cpu"
    assert resolve_device("auto") == ("cuda" if torch.cuda.is_available() else "cpu")
    with pytest.raises(ValueError, match="device"):
        resolve_device("tpu")
    if not torch.cuda.is_available():
        with pytest.raises(ValueError, match="CUDA"):
            resolve_device("cuda")


def _capture(root, height=36, width=52):
    root.mkdir()
    Image.fromarray(_image(height, width, seed=7)).save(root / "image.png")
    manifest = {"format": "metamoran.capture", "version": 1,
                "radar": {"board": "mmwcas", "data": "radar/", "frame": 1},
                "camera": {"image": "image.png", "width": width, "height": height}}
    (root / "capture.json").write_text(json.dumps(manifest))
    return root, manifest


def test_cli_segment_and_depth_write_into_capture(models, tmp_path, capsys):
    capture, manifest = _capture(tmp_path / "capture")
    assert main(["segment", str(capture), "--model", str(models["mask2former-building"]),
                 "--device", "cpu"]) == 0
    assert "building" in capsys.readouterr().out
    segmentation = read_segmentation(capture / "segmentation.json", image_shape=(36, 52))
    assert segmentation.instances and {i.label for i in segmentation.instances} == {"building"}
    assert main(["depth", str(capture), "--model", str(models["depth-anything"]),
                 "--kind", "depth-anything"]) == 0
    depth_m = np.load(capture / "mono_depth.npy")
    assert depth_m.dtype == np.float32 and depth_m.shape == (36, 52)
    np.testing.assert_allclose(depth_m, 40.0, rtol=1e-5)
    assert json.loads((capture / "capture.json").read_text()) == {
        **manifest, "segmentation": "segmentation.json", "mono_depth": "mono_depth.npy"}


def test_cli_bad_model_is_one_line_error(models, tmp_path, capsys):
    capture, _ = _capture(tmp_path / "capture")
    empty = tmp_path / "empty_model"
    empty.mkdir()
    assert main(["segment", str(capture), "--model", str(empty)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("metamoran: error:") and "config.json" in err and "\n" not in err
    assert main(["depth", str(capture), "--model", str(models["depth-anything"]),
                 "--assume-metric"]) != 0
    assert not (capture / "mono_depth.npy").exists()


def _capture_without_vision(path):
    """A radar + camera capture bundle with no segmentation and no monocular depth."""
    import dataclasses

    from fixtures.fusion_scenes import (
        SceneSpec,
        fixture_config,
        make_scene,
        person_box,
        write_scene,
    )

    spec = SceneSpec("models", (person_box(1, 12.0, -3.0),), mono_scale=1.2, seed=9)
    capture = make_scene(spec, config=fixture_config(n_samples=256))
    return write_scene(dataclasses.replace(capture, segmentation=None, mono_depth_m=None),
                       path)


def test_run_batch_loads_each_model_once_and_stores_its_output_in_the_captures(
        models, tmp_path, monkeypatch, capsys):
    import shutil

    import metamoran.vision.registry as registry

    loads = []

    def counted(name, real):
        return lambda model_dir, **kw: (loads.append(name), real(model_dir, **kw))[1]

    monkeypatch.setattr(registry, "load_segmenter",
                        counted("segmenter", registry.load_segmenter))
    monkeypatch.setattr(registry, "load_depth_estimator",
                        counted("depth", registry.load_depth_estimator))
    first = _capture_without_vision(tmp_path / "east")
    shutil.copytree(first, tmp_path / "west")
    broken = tmp_path / "broken"
    broken.mkdir()
    (broken / "capture.json").write_text("{}")
    out = tmp_path / "out"
    args = ["--segmenter", str(models["mask2former-building"]), "--depth-model",
            str(models["depth-anything"]), "--no-figures", "--workers", "1"]
    assert main(["run", str(first), str(broken), str(tmp_path / "west"), "--out", str(out),
                 *args]) == 2
    assert loads == ["segmenter", "depth"]
    err = [line for line in capsys.readouterr().err.splitlines()  # not transformers' bars
           if line.startswith((f"{tmp_path}", "metamoran run:"))]
    assert err[0].startswith(f"{broken}: error: ") and "capture.json" in err[0]
    assert err[1:] == [f"metamoran run: 3 captures: 2 run, 1 failed ({broken})"]
    for name in ("east", "west"):
        manifest = json.loads((tmp_path / name / "capture.json").read_text())
        assert manifest["segmentation"] == "segmentation.json"
        assert manifest["mono_depth"] == "mono_depth.npy"
        np.testing.assert_allclose(np.load(tmp_path / name / "mono_depth.npy"), 40.0,
                                   rtol=1e-5)
        doc = json.loads((out / name / "result.json").read_text())
        assert doc["mode"] == "radar_only"  # the model finds only a building
    assert main(["run", str(first), "--out", str(tmp_path / "again"), *args]) == 0
    assert loads == ["segmenter", "depth"]  # the capture holds both outputs now
    single = _capture_without_vision(tmp_path / "single")  # one capture, no batch
    assert main(["run", str(single), "--out", str(tmp_path / "one"), *args]) == 0
    assert loads == ["segmenter", "depth"] * 2
    assert (single / "segmentation.json").is_file() and (single / "mono_depth.npy").is_file()
