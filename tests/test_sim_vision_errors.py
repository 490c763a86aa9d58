"""Segmentation and monocular-depth error models of the simulator.

Tolerances (fixed before looking at results):

* Median absolute error over a 3-58 m uniform-depth suite: 6.5 m +- 1.0 m. The paper's
  median comes from 146 samples; under this error distribution the standard error of a
  146-sample median is about 0.7 m, so +-1.0 m is ~1.4 of the paper's own sampling
  spread (our suite of 600 objects adds ~0.35 m of its own). Measured afterwards by Monte
  Carlo: the 146-sample median has a standard error of 0.83 m, so +-1.0 m is 1.2 of it.
* Error at 60 m: 19.5 m +- 2.0 m (the paper quotes "~19.5 m", about 10 %).
* Cap: no output above 80 m, objects at 100-300 m read at most 80 m.
* Relative depth inside an object: after removing each object's own offset, RMS error on
  interior pixels of a 4 m deep object at 20 m below 0.3 m (median over objects), i.e.
  at least 10x smaller than the absolute error.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from metamoran.errors import InputError
from metamoran.sim import vision_errors as ve

_CELL_PX = 40
_SIZE_PX = 30


def _object_grid(depths_m, *, background_m=np.nan, ramp_m=0.0, columns=30):
    """Square objects of ``_SIZE_PX`` on a grid, object k at depth depths_m[k].

    With ``ramp_m`` the depth rises linearly by that much across each square (left to
    right), centred on its nominal depth.
    """
    rows = int(np.ceil(len(depths_m) / columns))
    shape = (rows * _CELL_PX, columns * _CELL_PX)
    z = np.full(shape, background_m, dtype=np.float64)
    ids = np.zeros(shape, dtype=np.int32)
    ramp = np.linspace(-ramp_m / 2, ramp_m / 2, _SIZE_PX)[None, :]
    centres = []
    for k, depth in enumerate(depths_m):
        r, c = divmod(k, columns)
        r0, c0 = r * _CELL_PX + 5, c * _CELL_PX + 5
        z[r0 : r0 + _SIZE_PX, c0 : c0 + _SIZE_PX] = depth + ramp
        ids[r0 : r0 + _SIZE_PX, c0 : c0 + _SIZE_PX] = k + 1
        centres.append((r0 + _SIZE_PX // 2, c0 + _SIZE_PX // 2))
    return z, ids, np.array(centres)


def test_stored_model_is_the_fit():
    model = ve.load_mono_depth_error_model()
    refit, report = ve.fit_mono_depth_error_model()
    assert model.saturation_m == pytest.approx(refit.saturation_m, rel=1e-6)
    assert model.sigma_log == pytest.approx(refit.sigma_log, rel=1e-6)
    assert report["achieved"]["median_error_m"] == pytest.approx(6.5, abs=0.01)
    assert report["achieved"]["error_at_60_m"] == pytest.approx(19.5, abs=0.01)


def test_model_file_round_trip_and_bad_files(tmp_path):
    model = ve.load_mono_depth_error_model()
    path = ve.write_mono_depth_error_model(tmp_path / "model.json", model, {"note": "test"})
    assert ve.load_mono_depth_error_model(path) == model
    assert json.loads(path.read_text())["note"] == "test"
    with pytest.raises(InputError, match=r"missing\.json: monocular depth error model "
                                         r"\(expected a file, found missing\)"):
        ve.load_mono_depth_error_model(tmp_path / "missing.json")
    path.write_text("[1, 2]")
    with pytest.raises(InputError, match=r"model\.json: document \(expected object"):
        ve.load_mono_depth_error_model(path)


def test_median_error_over_paper_suite():
    rng = np.random.default_rng(11)
    depths = rng.uniform(3.0, 58.0, 600)
    z, ids, centres = _object_grid(depths)
    predicted = ve.mono_depth_with_errors(z, ids, rng=rng)
    assert predicted.dtype == np.float32 and predicted.shape == z.shape
    errors = np.abs(predicted[centres[:, 0], centres[:, 1]] - depths)
    assert np.median(errors) == pytest.approx(6.5, abs=1.0)
    # Error grows with range: the far third is worse than the near third.
    near, far = errors[depths < 21], errors[depths > 40]
    assert np.median(far) > 3 * np.median(near)


def test_error_at_60_m_and_cap():
    rng = np.random.default_rng(12)
    z, ids, centres = _object_grid(np.full(300, 60.0))
    predicted = ve.mono_depth_with_errors(z, ids, rng=rng)
    errors = np.abs(predicted[centres[:, 0], centres[:, 1]] - 60.0)
    assert np.median(errors) == pytest.approx(19.5, abs=2.0)
    far_depths = np.linspace(100.0, 300.0, 60)
    z, ids, centres = _object_grid(far_depths, background_m=500.0)
    predicted = ve.mono_depth_with_errors(z, ids, rng=rng)
    assert predicted.max() <= 80.0
    assert np.all(predicted[centres[:, 0], centres[:, 1]] <= 80.0)
    # Sky (NaN) reads as the cap away from objects (next to them it is smeared).
    z, ids, _ = _object_grid([10.0, 20.0])
    predicted = ve.mono_depth_with_errors(z, ids, rng=rng)
    assert np.all(np.isnan(z[:, 3 * _CELL_PX :]))
    np.testing.assert_array_equal(predicted[:, 3 * _CELL_PX :], 80.0)


def test_relative_depth_inside_objects_is_nearly_right():
    rng = np.random.default_rng(13)
    z, ids, _ = _object_grid(np.full(40, 20.0), background_m=35.0, ramp_m=4.0)
    predicted = ve.mono_depth_with_errors(z, ids, rng=rng).astype(np.float64)
    relative_rms, absolute = [], []
    for k in range(1, 41):
        rows, cols = np.nonzero(ids == k)
        interior = (
            (rows > rows.min() + 6) & (rows < rows.max() - 6)
            & (cols > cols.min() + 6) & (cols < cols.max() - 6)
        )
        true = z[rows[interior], cols[interior]]
        pred = predicted[rows[interior], cols[interior]]
        residual = (pred - np.median(pred)) - (true - np.median(true))
        relative_rms.append(np.sqrt(np.mean(residual**2)))
        absolute.append(abs(np.median(pred) - np.median(true)))
    assert np.median(relative_rms) < 0.3
    assert np.median(relative_rms) < np.median(absolute) / 10


def test_edges_are_smeared_into_outliers():
    rng = np.random.default_rng(14)
    z, ids, _ = _object_grid(np.full(30, 10.0), background_m=60.0)
    predicted = ve.mono_depth_with_errors(z, ids, rng=rng).astype(np.float64)
    border_fractions = []
    for k in range(1, 31):
        mask = ids == k
        rows, cols = np.nonzero(mask)
        interior_value = np.median(predicted[mask])
        border = mask & ~np.pad(
            mask[1:-1, 1:-1] & mask[:-2, 1:-1] & mask[2:, 1:-1] & mask[1:-1, :-2]
            & mask[1:-1, 2:], 1
        )
        gap = abs(np.median(predicted[(ids == 0) & (z == 60.0)]) - interior_value)
        deviating = np.abs(predicted[border] - interior_value) > 0.2 * gap
        border_fractions.append(deviating.mean())
    # Most border pixels are pulled well towards the background.
    assert np.median(border_fractions) > 0.5


def test_bad_inputs():
    rng = np.random.default_rng(0)
    with pytest.raises(InputError):
        ve.mono_depth_with_errors(np.zeros((4, 4)), np.zeros((4, 5), dtype=int), rng=rng)
    with pytest.raises(InputError):
        ve.segmentation_with_errors(np.zeros((4, 4)), {}, rng=rng)


def _disc_map(radius_px, shape=(200, 200)):
    yy, xx = np.mgrid[: shape[0], : shape[1]]
    return ((yy - 100) ** 2 + (xx - 100) ** 2 <= radius_px**2).astype(np.int32) * 5


def test_segmentation_large_object_found_with_noisy_mask():
    rng = np.random.default_rng(21)
    instance_map = _disc_map(50)
    truth = instance_map == 5
    ious, found = [], 0
    for _ in range(20):
        seg = ve.segmentation_with_errors(instance_map, {5: "car"}, rng=rng)
        if seg.instances:
            found += 1
            inst = seg.instances[0]
            assert inst.id == 5 and inst.label == "car" and inst.mask.dtype == bool
            ious.append((inst.mask & truth).sum() / (inst.mask | truth).sum())
    assert found >= 17
    assert 0.85 < np.median(ious) < 0.999  # close to the truth, never exact


def test_segmentation_misses_small_objects_and_scores_fall_with_area():
    rng = np.random.default_rng(22)
    small = _disc_map(3)  # ~29 px
    large = _disc_map(20)  # ~1250 px
    small_found, small_scores, large_scores = 0, [], []
    for _ in range(100):
        seg = ve.segmentation_with_errors(small, {5: "person"}, rng=rng)
        small_found += len(seg.instances)
        small_scores += [i.score for i in seg.instances]
        large_scores += [
            i.score for i in ve.segmentation_with_errors(large, {5: "person"}, rng=rng).instances
        ]
    assert small_found < 25
    assert len(large_scores) > 90
    assert np.mean(small_scores) < np.mean(large_scores) - 0.3


def test_segmentation_label_map_and_invisible_objects():
    rng = np.random.default_rng(23)
    instance_map = _disc_map(40)
    seg = ve.segmentation_with_errors(
        instance_map, {5: "tree", 6: "car"}, rng=rng, label_map={"tree": None}
    )
    assert seg.instances == ()  # tree dropped by the map, car 6 not visible
    seg = ve.segmentation_with_errors(
        instance_map, {5: "cart"}, rng=rng, label_map={"cart": "wall"}
    )
    assert [i.label for i in seg.instances] in (["wall"], [])
