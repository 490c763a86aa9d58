import numpy as np
import pytest

from metamoran.errors import InputError
from metamoran.sim.camera import CameraRender
from metamoran.vision.registry import DEPTH_ESTIMATORS, SEGMENTERS


def _render():
    """A 60 x 80 frame: a car (id 3) at 20-21 m in front of a building (id 7) at 50 m."""
    instance_map = np.zeros((60, 80), dtype=np.int32)
    instance_map[5:30, :] = 7
    instance_map[20:50, 20:60] = 3
    z_depth_m = np.full((60, 80), np.nan, dtype=np.float32)
    z_depth_m[instance_map == 7] = 50.0
    z_depth_m[20:50, 20:60] = np.linspace(20.0, 21.0, 40, dtype=np.float32)[None, :]
    z_depth_m[50:, :] = 15.0  # ground
    rgb = np.full((60, 80, 3), 128, dtype=np.uint8)
    return CameraRender(rgb=rgb, instance_map=instance_map, z_depth_m=z_depth_m,
                        labels={3: "car", 7: "building", 9: "person"})


def test_sim_segmenter_wraps_the_error_model():
    render = _render()
    segmentation = SEGMENTERS["sim"](render, rng=4).segment(render.rgb)
    by_id = {instance.id: instance for instance in segmentation.instances}
    assert set(by_id) <= {3, 7} and 3 in by_id and by_id[3].label == "car"
    car = by_id[3].mask
    assert car.shape == (60, 80) and car.dtype == bool
    truth = render.instance_map == 3
    iou = (car & truth).sum() / (car | truth).sum()
    assert 0.7 < iou < 1.0  # degraded, not the truth
    again = SEGMENTERS["sim"](render, rng=4).segment(render.rgb)
    np.testing.assert_array_equal(again.instances[0].mask, segmentation.instances[0].mask)


def test_sim_depth_estimator_wraps_the_error_model():
    render = _render()
    depth_m = DEPTH_ESTIMATORS["sim"](render, rng=5).estimate(render.rgb)
    assert depth_m.dtype == np.float32 and depth_m.shape == (60, 80)
    car = render.instance_map == 3
    assert np.isfinite(depth_m[car]).all()
    assert not np.allclose(depth_m[car], render.z_depth_m[car], atol=0.05)
    # Relative depth inside the object survives (paper Sec. 4.1): across the interior
    # the true ramp is 25 / 39 m = 0.64 m, whatever the absolute offset.
    interior = depth_m[30:40, 25:55]
    ramp_m = np.nanmedian(interior[:, -5:]) - np.nanmedian(interior[:, :5])
    assert 0.3 < ramp_m < 1.0


def test_sim_front_ends_check_the_frame_size():
    render = _render()
    with pytest.raises(InputError, match="render"):
        SEGMENTERS["sim"](render, rng=0).segment(np.zeros((10, 10, 3), dtype=np.uint8))
    with pytest.raises(InputError, match="render"):
        DEPTH_ESTIMATORS["sim"](render, rng=0).estimate(np.zeros((10, 10, 3), dtype=np.uint8))
