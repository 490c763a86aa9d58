import numpy as np
import pytest
from PIL import Image

from metamoran.errors import InputError
from metamoran.io.segmentation import write_segmentation
from metamoran.types import Instance, Segmentation
from metamoran.vision.files import (
    KITTI_DEPTH_SCALE_PER_M,
    DepthFile,
    SegmentationFile,
    read_depth_file,
)
from metamoran.vision.registry import DEPTH_ESTIMATORS, SEGMENTERS

IMAGE = np.zeros((6, 8, 3), dtype=np.uint8)


def test_npy_depth_read_as_float32_metres_with_nan(tmp_path):
    depth = np.full((6, 8), 12.5, dtype=np.float64)
    depth[0, 0], depth[1, 1], depth[2, 2] = np.nan, 0.0, -3.0
    np.save(tmp_path / "mono_depth.npy", depth)
    estimator = DEPTH_ESTIMATORS["file"](tmp_path / "mono_depth.npy")
    out = estimator.estimate(IMAGE)
    assert out.dtype == np.float32 and out.shape == (6, 8)
    assert np.isnan(out[[0, 1, 2], [0, 1, 2]]).all()
    assert np.nansum(out) == pytest.approx(12.5 * (48 - 3))


def test_kitti_png_depth_scale_and_zero_is_unknown(tmp_path):
    depth_m = np.linspace(1.0, 80.0, 48).reshape(6, 8)
    values = np.round(depth_m * KITTI_DEPTH_SCALE_PER_M).astype(np.uint16)
    values[3, 4] = 0
    Image.fromarray(values).save(tmp_path / "depth.png")
    out = read_depth_file(tmp_path / "depth.png")
    assert out.dtype == np.float32 and out.shape == (6, 8)
    assert np.isnan(out[3, 4]) and np.isnan(out).sum() == 1
    finite = np.isfinite(out)
    np.testing.assert_allclose(out[finite], depth_m[finite], atol=0.5 / 256)


def test_depth_file_errors(tmp_path):
    Image.fromarray(np.zeros((6, 8, 3), dtype=np.uint8)).save(tmp_path / "rgb.png")
    with pytest.raises(InputError, match="16-bit"):
        read_depth_file(tmp_path / "rgb.png")
    np.save(tmp_path / "cube.npy", np.zeros((2, 6, 8), dtype=np.float32))
    with pytest.raises(InputError, match="shape"):
        read_depth_file(tmp_path / "cube.npy")
    with pytest.raises(InputError, match="no such file"):
        read_depth_file(tmp_path / "absent.npy")
    np.save(tmp_path / "small.npy", np.ones((3, 4), dtype=np.float32))
    with pytest.raises(InputError, match="depth map size"):
        DepthFile(tmp_path / "small.npy").estimate(IMAGE)


def test_segmentation_file_round_trip_and_size_check(tmp_path):
    mask = np.zeros((6, 8), dtype=bool)
    mask[1:4, 2:7] = True
    written = Segmentation((Instance(id=3, label="car", score=0.9, mask=mask),
                            Instance(id=5, label="cart", score=0.6, mask=~mask)))
    write_segmentation(tmp_path / "segmentation.json", written)
    segmenter = SEGMENTERS["file"](tmp_path / "segmentation.json")
    assert isinstance(segmenter, SegmentationFile)
    got = segmenter.segment(IMAGE)
    assert [(i.id, i.label) for i in got.instances] == [(3, "car"), (5, "cart")]
    np.testing.assert_array_equal(got.instances[0].mask, mask)
    with pytest.raises(InputError, match="mask size"):
        segmenter.segment(np.zeros((5, 8, 3), dtype=np.uint8))
    with pytest.raises(InputError, match="uint8"):
        segmenter.segment(np.zeros((6, 8), dtype=np.uint8))


def test_vision_and_cli_import_without_torch(tmp_path):
    """The core package (and file-based front-ends) work without the vision extra."""
    import subprocess
    import sys

    code = (
        "import sys\n"
        "sys.modules['torch'] = None\n"
        "sys.modules['transformers'] = None\n"
        "import metamoran.cli.main, metamoran.vision as v\n"
        "assert set(v.SEGMENTERS) == {'file', 'mask2former', 'detr-panoptic', 'sim'}\n"
        "try:\n"
        f"    v.SEGMENTERS['mask2former']({str(tmp_path)!r})\n"
        "except ImportError as exc:\n"
        "    assert 'metamoran[vision]' in str(exc), exc\n"
        "else:\n"
        "    raise AssertionError('no ImportError')\n"
    )
    (tmp_path / "config.json").write_text('{"model_type": "mask2former"}')
    (tmp_path / "preprocessor_config.json").write_text("{}")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
