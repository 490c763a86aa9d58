"""Capture bundles: write_capture_bundle -> load_capture, field by field; bad input."""

import json

import numpy as np
import pytest
from PIL import Image

from fixtures.small_bundle import CAMERA, CONFIG, EXTRINSICS, HEIGHT, WIDTH
from metamoran.errors import InputError
from metamoran.io.bundle import write_capture_bundle
from metamoran.io.capture import load_capture
from metamoran.radar.array import AntennaArray, mmwcas_array
from metamoran.types import (
    Instance,
    ObjectTruth,
    RadarCalibration,
    Segmentation,
)


def _frames(n_frames=3):
    """A point-like integer pattern: one non-zero sample per (frame, tx) at known places."""
    frames = np.zeros((n_frames, CONFIG.n_loops, 12, 16, CONFIG.n_samples), dtype=np.complex128)
    for f in range(n_frames):
        for tx in range(12):
            frames[f, f % 2, tx, (tx + f) % 16, tx] = (100 * f + tx) - 7j * (tx + 1)
    return frames


def _parts():
    image = np.zeros((HEIGHT, WIDTH, 3), dtype=np.uint8)
    image[10, 20] = (255, 0, 0)
    image[29, 39] = (1, 2, 3)
    mask = np.zeros((HEIGHT, WIDTH), dtype=bool)
    mask[5:9, 30:33] = True
    segmentation = Segmentation(instances=(
        Instance(id=3, label="car", score=0.98, mask=mask),
        Instance(id=7, label="cart", score=0.5, mask=np.eye(HEIGHT, WIDTH, dtype=bool)),
    ))
    depth = np.full((HEIGHT, WIDTH), np.nan, dtype=np.float32)
    depth[5:9, 30:33] = 41.25
    lidar = np.array([[0.5, 41.0, 0.2], [-1.0, 12.5, -0.3]], dtype=np.float32)
    truth = (ObjectTruth(id=3, label="car", depth_m=41.27, los=True, moving=False,
                         velocity_mps=0.0, azimuth_deg=(-3.1, 1.9), extra={"rcs_dbsm": 15.0}),)
    return dict(camera=CAMERA, image=image, extrinsics=EXTRINSICS, segmentation=segmentation,
                mono_depth_m=depth, lidar_m=lidar, truth=truth)


def _calibration():
    rng = np.random.default_rng(0)
    return RadarCalibration(
        slope_hz_per_s=7.8986e13, sample_rate_hz=8e6, target_range_m=5.0, interp=5,
        reference=(11, 0), range_bin=rng.integers(20, 30, size=(12, 16)),
        peak_value=rng.normal(size=(12, 16)) + 1j * rng.normal(size=(12, 16)) + 3,
    )


def test_bundle_round_trip_field_by_field(tmp_path):
    frames, parts = _frames(), _parts()
    out = write_capture_bundle(tmp_path / "cap", config=CONFIG, frames=frames, frame_index=2,
                               **parts)
    names = sorted(p.name for p in out.iterdir())
    assert names == ["capture.json", "image.png", "lidar.npy", "mono_depth.npy", "radar",
                     "segmentation.json", "truth.json"]
    capture = load_capture(out)
    assert capture.root == out and capture.frame_index == 2
    assert capture.config.tx_order == CONFIG.tx_order
    assert capture.config.n_samples == 16 and capture.config.n_loops == 2
    assert capture.config.slope_hz_per_s == pytest.approx(CONFIG.slope_hz_per_s, rel=1e-15)
    np.testing.assert_array_equal(capture.array.tx_positions_m, mmwcas_array().tx_positions_m)
    assert capture.frames.n_frames == 3
    for f in range(3):
        np.testing.assert_array_equal(capture.frames.frame(f), frames[f])
    cube = capture.radar_cube()
    assert cube[0, 5, 7, 5] == 205 - 42j  # frame 2, loop 0, TX6, RX (5 + 2), sample 5
    np.testing.assert_array_equal(capture.camera.K, CAMERA.K)
    np.testing.assert_array_equal(capture.camera.dist, CAMERA.dist)
    assert (capture.camera.width, capture.camera.height) == (WIDTH, HEIGHT)
    assert capture.image.dtype == np.uint8 and capture.image.shape == (HEIGHT, WIDTH, 3)
    assert capture.image[10, 20].tolist() == [255, 0, 0]
    assert capture.image[29, 39].tolist() == [1, 2, 3]
    assert int(capture.image.sum()) == 255 + 6
    np.testing.assert_array_equal(capture.extrinsics.rotation, EXTRINSICS.rotation)
    np.testing.assert_array_equal(capture.extrinsics.translation_m, [0.0, 0.0, 0.15])
    # camera 10 m forward maps to radar 10 m forward (y), 15 cm up
    np.testing.assert_allclose(capture.extrinsics.camera_to_radar(np.array([0, 0, 10.0])),
                               [0, 10, 0.15])
    got = capture.segmentation.instances
    assert [(i.id, i.label, i.score) for i in got] == [(3, "car", 0.98), (7, "cart", 0.5)]
    for want, have in zip(parts["segmentation"].instances, got, strict=True):
        assert have.mask.dtype == bool
        np.testing.assert_array_equal(have.mask, want.mask)
    assert capture.mono_depth_m.dtype == np.float32
    np.testing.assert_array_equal(capture.mono_depth_m, parts["mono_depth_m"])  # NaN equal
    np.testing.assert_array_equal(capture.lidar_m, parts["lidar_m"])
    assert capture.truth == parts["truth"]
    assert capture.calibration is None


def test_minimal_bundle_has_optional_parts_none(tmp_path):
    out = write_capture_bundle(tmp_path / "cap", config=CONFIG, frames=_frames(2))
    assert sorted(p.name for p in out.iterdir()) == ["capture.json", "radar"]
    capture = load_capture(out / "capture.json")
    for name in ("camera", "image", "extrinsics", "segmentation", "mono_depth_m", "lidar_m",
                 "truth", "calibration"):
        assert getattr(capture, name) is None
    assert capture.frame_index == 1


def test_camera_failure_bundle_keeps_camera_without_image(tmp_path):
    out = write_capture_bundle(tmp_path / "cap", config=CONFIG, frames=_frames(2),
                               camera=CAMERA)
    doc = json.loads((out / "capture.json").read_text())
    assert "image" not in doc["camera"]
    capture = load_capture(out)
    assert capture.camera is not None and capture.image is None


def test_adc_npy_bundle_stores_chirp_slot_order_and_loads_tx_id_order(tmp_path):
    config = CONFIG.with_(tx_order=(2, 0, 1))
    array = AntennaArray(tx_positions_m=[[0, 0, 0], [0.004, 0, 0], [0.008, 0, 0]],
                         rx_positions_m=[[0.001 * k, 0, 0] for k in range(4)],
                         element_spacing_m=0.001)
    rng = np.random.default_rng(1)
    frames = (rng.normal(size=(2, 2, 3, 4, 16)) + 1j * rng.normal(size=(2, 2, 3, 4, 16)))
    frames = frames.astype(np.complex64)
    out = write_capture_bundle(tmp_path / "cap", config=config, frames=frames, array=array,
                               adc_npy=True, frame_index=0)
    stored = np.load(out / "adc.npy")
    assert stored.dtype == np.complex64 and stored.shape == (2, 2, 3, 4, 16)
    np.testing.assert_array_equal(stored[:, :, 0], frames[:, :, 2])  # slot 0 is TX 2
    capture = load_capture(out)
    assert capture.config == config
    np.testing.assert_array_equal(capture.array.tx_positions_m, array.tx_positions_m)
    assert capture.array.element_spacing_m == 0.001
    np.testing.assert_array_equal(capture.frames.frame(1), frames[1])
    np.testing.assert_array_equal(capture.radar_cube(), frames[0])


def test_calibration_is_written_and_read_by_the_calibration_module(tmp_path):
    pytest.importorskip("metamoran.io.radar_calibration")
    calibration = _calibration()
    out = write_capture_bundle(tmp_path / "cap", config=CONFIG, frames=_frames(2),
                               calibration=calibration)
    capture = load_capture(out)
    np.testing.assert_array_equal(capture.calibration.range_bin, calibration.range_bin)
    np.testing.assert_array_equal(capture.calibration.peak_value, calibration.peak_value)
    assert capture.calibration.reference == (11, 0)


def test_writing_over_a_bundle_replaces_it_whole(tmp_path):
    write_capture_bundle(tmp_path / "cap", config=CONFIG, frames=_frames(2), **_parts())
    write_capture_bundle(tmp_path / "cap", config=CONFIG, frames=_frames(3))
    assert sorted(p.name for p in (tmp_path / "cap").iterdir()) == ["capture.json", "radar"]
    assert load_capture(tmp_path / "cap").frames.n_frames == 3
    assert [p.name for p in tmp_path.iterdir()] == ["cap"]
    (tmp_path / "cap" / "result.json").write_text("{}")  # not a bundle's: not replaced
    with pytest.raises(InputError, match=r"cap: existing folder of the bundle .*found also "
                                         r"result\.json"):
        write_capture_bundle(tmp_path / "cap", config=CONFIG, frames=_frames(2))
    assert load_capture(tmp_path / "cap").frames.n_frames == 3
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cap"]


def test_radar_config_beside_a_folder_overrides_its_mmwave_json(tmp_path):
    out = write_capture_bundle(tmp_path / "cap", config=CONFIG, frames=_frames(2))
    _edit_manifest(out, lambda d: d["radar"].update(config=CONFIG.to_dict()))
    (out / "radar" / "radar.mmwave.json").unlink()
    capture = load_capture(out)
    assert capture.config == CONFIG  # exact: no unit conversion on this path
    np.testing.assert_array_equal(capture.frames.frame(1), _frames(2)[1])


def test_mmwcas_folder_using_fewer_tx_than_the_board_is_refused(tmp_path):
    from metamoran.io.mmwcas import write_mmwcas

    config = CONFIG.with_(tx_order=(2, 1, 0))
    out = write_capture_bundle(tmp_path / "cap", config=CONFIG, frames=_frames(2))
    write_mmwcas(out / "radar", np.zeros((2, 2, 3, 16, 16), np.complex64), config)
    assert (out / "radar" / "master_0000_data.bin").stat().st_size == 2 * 2 * 3 * 16 * 4 * 4
    with pytest.raises(InputError, match=r"tx_order \(expected each of TX 0\.\.11 once"):
        load_capture(out)


# --- bad input: one test per case ---------------------------------------------------------


@pytest.fixture
def bundle(tmp_path):
    return write_capture_bundle(tmp_path / "cap", config=CONFIG, frames=_frames(2), **_parts())


def _edit_manifest(bundle, edit):
    path = bundle / "capture.json"
    doc = json.loads(path.read_text())
    edit(doc)
    path.write_text(json.dumps(doc))


def test_json_missing_field(bundle):
    _edit_manifest(bundle, lambda d: d["camera"].pop("K"))
    with pytest.raises(InputError, match=r"capture\.json: camera\.K \(expected present, "
                                         r"found missing\)"):
        load_capture(bundle)


def test_json_missing_top_level_field(bundle):
    _edit_manifest(bundle, lambda d: d.pop("radar"))
    with pytest.raises(InputError, match=r"capture\.json: radar \(expected present"):
        load_capture(bundle)


def test_json_wrong_type(bundle):
    _edit_manifest(bundle, lambda d: d["camera"].update(width="40"))
    with pytest.raises(InputError, match=r"capture\.json: camera\.width \(expected integer, "
                                         r"found string '40'\)"):
        load_capture(bundle)


def test_json_wrong_format_version(bundle):
    _edit_manifest(bundle, lambda d: d.update(version=2))
    with pytest.raises(InputError, match=r"capture\.json: version \(expected 1, found 2\)"):
        load_capture(bundle)


def test_truth_json_wrong_type(bundle):
    path = bundle / "truth.json"
    doc = json.loads(path.read_text())
    doc["objects"][0]["los"] = "yes"
    path.write_text(json.dumps(doc))
    with pytest.raises(InputError, match=r"truth\.json: objects\[0\]\.los \(expected boolean"):
        load_capture(bundle)


def test_frame_index_out_of_range(bundle):
    _edit_manifest(bundle, lambda d: d["radar"].update(frame=2))
    with pytest.raises(InputError, match=r"capture\.json: radar\.frame \(expected 0\.\.1, "
                                         r"found 2\)"):
        load_capture(bundle)


def test_image_size_differs_from_camera(bundle):
    Image.fromarray(np.zeros((HEIGHT, WIDTH + 1, 3), dtype=np.uint8)).save(bundle / "image.png")
    with pytest.raises(InputError, match=rf"image\.png: image size \(width x height\) \(expected "
                                         rf"{WIDTH}x{HEIGHT} \(camera\), found {WIDTH + 1}x"):
        load_capture(bundle)


def test_image_not_rgb(bundle):
    Image.fromarray(np.zeros((HEIGHT, WIDTH), dtype=np.uint8)).save(bundle / "image.png")
    with pytest.raises(InputError, match=r"image\.png: image mode \(expected 8-bit RGB, "
                                         r"found L\)"):
        load_capture(bundle)


def test_mono_depth_shape_mismatch(bundle):
    np.save(bundle / "mono_depth.npy", np.zeros((HEIGHT, WIDTH - 1), dtype=np.float32))
    with pytest.raises(InputError, match=rf"mono_depth\.npy: monocular depth shape \(expected "
                                         rf"\({HEIGHT}, {WIDTH}\) \(camera\), found "
                                         rf"\({HEIGHT}, {WIDTH - 1}\)\)"):
        load_capture(bundle)


def test_lidar_wrong_shape(bundle):
    np.save(bundle / "lidar.npy", np.zeros((4, 2), dtype=np.float32))
    with pytest.raises(InputError, match=r"lidar\.npy: lidar shape \(expected \(N, 3\)"):
        load_capture(bundle)


def test_named_file_missing(bundle):
    (bundle / "segmentation.json").unlink()
    with pytest.raises(InputError, match=r"segmentation\.json: segmentation \(expected present"
                                         r" \(named in capture\.json\), found missing\)"):
        load_capture(bundle)


def test_segmentation_mask_size_differs_from_camera(bundle):
    path = bundle / "segmentation.json"
    doc = json.loads(path.read_text())
    doc["instances"][1]["mask"] = {"size": [HEIGHT + 1, WIDTH],
                                   "counts": [(HEIGHT + 1) * WIDTH]}
    path.write_text(json.dumps(doc))
    with pytest.raises(InputError, match=r"instances\[1\]\.mask\.size \(expected \[30, 40\]"):
        load_capture(bundle)


def test_extrinsics_not_a_rotation(bundle):
    _edit_manifest(bundle, lambda d: d["extrinsics"].update(R=[[1, 0, 0], [0, 1, 0],
                                                               [0, 0, 2]]))
    with pytest.raises(InputError, match=r"extrinsics\.R \(expected a rotation"):
        load_capture(bundle)


def test_radar_chip_file_missing_through_load_capture(bundle):
    (bundle / "radar" / "slave3_0000_idx.bin").unlink()
    with pytest.raises(InputError, match=r"slave3_0000_idx\.bin: chip index file"):
        load_capture(bundle)


def test_adc_npy_wrong_shape(tmp_path):
    out = write_capture_bundle(tmp_path / "cap", config=CONFIG,
                               frames=np.zeros((2, 2, 12, 16, 16), dtype=np.complex64),
                               adc_npy=True)
    np.save(out / "adc.npy", np.zeros((2, 2, 12, 16, 8), dtype=np.complex64))
    with pytest.raises(InputError, match=r"adc\.npy: shape \(frames, loops, tx, rx, samples\) "
                                         r"\(expected \(frames, 2, 12, 16, 16\)"):
        load_capture(out)


def test_adc_npy_frame_with_nan_or_inf_samples_is_refused_when_read(tmp_path):
    frames = np.ones((3, 2, 12, 16, 16), dtype=np.complex64)
    out = write_capture_bundle(tmp_path / "cap", config=CONFIG, frames=frames,
                               adc_npy=True, frame_index=0)
    frames[1, 0, 3, 2, 5] = np.nan
    frames[1, 1, 0, 0, 0] = complex(0.0, np.inf)
    with pytest.raises(ValueError, match="frames must be finite"):
        write_capture_bundle(tmp_path / "other", config=CONFIG, frames=frames, adc_npy=True)
    np.save(out / "adc.npy", frames)  # frames 0 and 2 are all ones: any TX order
    capture = load_capture(out)  # memory-mapped: frames are checked as they are read
    np.testing.assert_array_equal(capture.frames.frame(2), frames[2])
    with pytest.raises(InputError, match=r"adc\.npy: samples of frame 1 \(expected finite "
                                         r"complex values, found 2 NaN or infinite\)"):
        capture.frames.frame(1)


def test_missing_manifest(tmp_path):
    with pytest.raises(InputError, match=r"capture\.json: capture manifest") as caught:
        load_capture(tmp_path)
    assert str(caught.value).endswith("(expected capture.json, found missing)")


def test_a_folder_of_captures_given_as_one_is_told_how_to_give_them(tmp_path):
    for name in ("day2", "day1"):
        (tmp_path / name).mkdir()
        (tmp_path / name / "capture.json").write_text("{}")
    with pytest.raises(InputError) as caught:
        load_capture(tmp_path)
    assert str(caught.value).endswith(
        f"found missing (the folder holds 2 capture bundles, day1, ...: give them, e.g. "
        f"{tmp_path}/*/))")
    (tmp_path / "day2" / "capture.json").unlink()
    with pytest.raises(InputError) as caught:
        load_capture(tmp_path)
    assert str(caught.value).endswith(
        f"(the folder holds one capture bundle: give that, {tmp_path / 'day1'}))")
