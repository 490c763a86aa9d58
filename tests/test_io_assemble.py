"""``assemble_capture`` / ``metamoran bundle``: a recorded MMWCAS folder and the rig's
calibration files become a bundle that ``load_capture`` reads as the original; a bad part
is refused by name before anything is written."""

import json
import os
import shutil

import cv2
import numpy as np
import pytest
from PIL import Image

from fixtures.small_bundle import CAMERA, CONFIG, EXTRINSICS, HEIGHT, WIDTH
from metamoran.calib.camera import CameraCalibration, write_camera_json
from metamoran.cli.main import main
from metamoran.errors import InputError
from metamoran.io.assemble import assemble_capture
from metamoran.io.bundle import write_capture_bundle
from metamoran.io.capture import load_capture
from metamoran.io.mmwcas import mmwcas_files
from metamoran.io.segmentation import write_segmentation
from metamoran.types import (
    Instance,
    ObjectTruth,
    RadarCalibration,
    Segmentation,
)

OPTIONAL = ("radar_calibration.json", "segmentation.json", "mono_depth.npy", "lidar.npy",
            "truth.json")


def _original(path):
    """A bundle with every part, written by the I/O layer (what a rig's files hold)."""
    rng = np.random.default_rng(4)
    shape = (3, CONFIG.n_loops, 12, 16, CONFIG.n_samples)
    frames = (rng.integers(-900, 900, shape) + 1j * rng.integers(-900, 900, shape))
    image = rng.integers(0, 256, (HEIGHT, WIDTH, 3), dtype=np.uint8)
    mask = np.zeros((HEIGHT, WIDTH), dtype=bool)
    mask[5:9, 30:33] = True
    depth = np.full((HEIGHT, WIDTH), np.nan, dtype=np.float32)
    depth[5:9, 30:33] = 41.25
    calibration = RadarCalibration(
        slope_hz_per_s=CONFIG.slope_hz_per_s, sample_rate_hz=CONFIG.sample_rate_hz,
        target_range_m=5.0, interp=5, reference=(11, 0),
        range_bin=rng.integers(20, 30, size=(12, 16)),
        peak_value=rng.normal(size=(12, 16)) + 1j * rng.normal(size=(12, 16)) + 3)
    return write_capture_bundle(
        path, config=CONFIG, frames=frames, frame_index=2, camera=CAMERA, image=image,
        extrinsics=EXTRINSICS,
        segmentation=Segmentation(instances=(Instance(id=3, label="car", score=0.9,
                                                      mask=mask),)),
        mono_depth_m=depth, lidar_m=np.array([[0.5, 41.0, 0.2]], dtype=np.float32),
        truth=(ObjectTruth(id=3, label="car", depth_m=41.27, los=True, moving=False,
                           velocity_mps=0.0, azimuth_deg=(-3.1, 1.9)),),
        calibration=calibration)


@pytest.fixture(scope="module")
def rig(tmp_path_factory):
    """The original bundle and its parts laid out as a rig leaves them: the recorder's
    folder (with a log that is not part of the capture), camera.json, extrinsics.json."""
    root = tmp_path_factory.mktemp("rig")
    original = _original(root / "original")
    recording = root / "recording"
    shutil.copytree(original / "radar", recording)
    (recording / "mmwave_studio.log").write_text("not part of the capture\n")
    write_camera_json(root / "camera.json", CameraCalibration(
        K=CAMERA.K, dist=CAMERA.dist, width=WIDTH, height=HEIGHT, rms_px=0.3))
    (root / "extrinsics.json").write_text(json.dumps(
        {"R": EXTRINSICS.rotation.tolist(), "t_m": EXTRINSICS.translation_m.tolist()}))
    return root, original, recording


def _all_parts(root, original):
    return dict(camera=CAMERA, image=original / "image.png", extrinsics=EXTRINSICS,
                radar_calibration=original / "radar_calibration.json",
                segmentation=original / "segmentation.json",
                mono_depth=original / "mono_depth.npy", lidar=original / "lidar.npy",
                truth=original / "truth.json")


def test_assembled_bundle_loads_as_the_original(rig, tmp_path):
    root, original, recording = rig
    out = assemble_capture(tmp_path / "cap", radar_dir=recording, frame_index=2,
                           **_all_parts(root, original))
    new, old = load_capture(out), load_capture(original)
    assert new.config == old.config and new.frame_index == 2
    assert new.frames.n_frames == old.frames.n_frames == 3
    for k in range(3):
        np.testing.assert_array_equal(new.frames.frame(k), old.frames.frame(k))
    np.testing.assert_array_equal(new.camera.K, old.camera.K)
    np.testing.assert_array_equal(new.camera.dist, old.camera.dist)
    np.testing.assert_array_equal(new.image, old.image)
    np.testing.assert_array_equal(new.extrinsics.rotation, old.extrinsics.rotation)
    np.testing.assert_array_equal(new.extrinsics.translation_m, old.extrinsics.translation_m)
    np.testing.assert_array_equal(new.segmentation.instances[0].mask,
                                  old.segmentation.instances[0].mask)
    np.testing.assert_array_equal(new.mono_depth_m, old.mono_depth_m)
    np.testing.assert_array_equal(new.lidar_m, old.lidar_m)
    assert new.truth == old.truth
    np.testing.assert_array_equal(new.calibration.peak_value, old.calibration.peak_value)
    # the recorder's capture files, byte for byte, and nothing else of its folder
    assert sorted(p.name for p in (out / "radar").iterdir()) == sorted(
        p.name for p in mmwcas_files(recording))
    assert not (out / "radar" / "mmwave_studio.log").exists()
    for source in mmwcas_files(recording):
        assert (out / "radar" / source.name).read_bytes() == source.read_bytes()
    assert (json.loads((out / "capture.json").read_text())
            == json.loads((original / "capture.json").read_text()))
    for name in ("image.png",) + OPTIONAL:
        assert (out / name).read_bytes() == (original / name).read_bytes()


def test_radar_only_bundle_and_the_cli_line(rig, tmp_path, capsys):
    root, _, recording = rig
    out = tmp_path / "radar-only"
    assert main(["bundle", str(recording), "--out", str(out)]) == 0
    capture = load_capture(out)
    assert capture.frame_index == 1 and capture.camera is None and capture.image is None
    assert sorted(p.name for p in out.iterdir()) == ["capture.json", "radar"]
    assert capsys.readouterr().out.strip() == f"{out}: 3 frames, frame 1 processed; radar only"


def test_cli_reads_the_calibration_files(rig, tmp_path, capsys):
    root, original, recording = rig
    out = tmp_path / "cap"
    assert main(["bundle", str(recording), "--out", str(out), "--frame", "0",
                 "--camera", str(root / "camera.json"), "--image", str(original / "image.png"),
                 "--extrinsics", str(root / "extrinsics.json")]) == 0
    capture = load_capture(out)
    np.testing.assert_array_equal(capture.camera.K, CAMERA.K)
    np.testing.assert_array_equal(capture.extrinsics.translation_m, [0.0, 0.0, 0.15])
    assert capture.frame_index == 0 and capture.image is not None
    assert capsys.readouterr().out.strip().endswith("processed; image, camera, extrinsics")


@pytest.mark.parametrize("mode, fmt", [("L", "PNG"), ("RGB", "TIFF"), ("P", "PNG")])
def test_other_camera_frames_become_an_rgb_png(rig, tmp_path, mode, fmt):
    _, _, recording = rig
    pixels = np.random.default_rng(1).integers(0, 256, (HEIGHT, WIDTH, 3), dtype=np.uint8)
    picture = Image.fromarray(pixels, mode="RGB")
    picture = picture.convert(mode) if mode != "RGB" else picture
    source = tmp_path / f"frame.{fmt.lower()}"
    picture.save(source, format=fmt)
    out = assemble_capture(tmp_path / "cap", radar_dir=recording, camera=CAMERA, image=source)
    with Image.open(out / "image.png") as written:
        assert written.format == "PNG" and written.mode == "RGB"
    np.testing.assert_array_equal(load_capture(out).image,
                                  np.asarray(picture.convert("RGB")))


@pytest.mark.parametrize("mode", ["RGBA", "LA"])
def test_a_frame_with_alpha_is_bundled_without_it(rig, tmp_path, capsys, mode):
    root, _, recording = rig
    rng = np.random.default_rng(2)
    colour = rng.integers(0, 256, (HEIGHT, WIDTH, 3 if mode == "RGBA" else 1), dtype=np.uint8)
    alpha = rng.integers(0, 256, (HEIGHT, WIDTH, 1), dtype=np.uint8)  # not composited
    source = tmp_path / "frame.png"
    Image.fromarray(np.concatenate([colour, alpha], axis=-1), mode=mode).save(source)
    out = tmp_path / "cap"
    assert main(["bundle", str(recording), "--out", str(out), "--camera",
                 str(root / "camera.json"), "--image", str(source)]) == 0
    with Image.open(out / "image.png") as written:
        assert written.format == "PNG" and written.mode == "RGB"
    np.testing.assert_array_equal(load_capture(out).image,
                                  np.broadcast_to(colour, (HEIGHT, WIDTH, 3)))


def test_bundle_help_says_which_camera_frames_it_takes(capsys):
    assert main(["bundle", "--help"]) == 0
    text = " ".join(capsys.readouterr().out.split())
    assert "an 8-bit RGB PNG is copied" in text
    assert "8-bit RGB, RGBA, greyscale (with or without alpha) or palette image" in text
    assert "alpha dropped; 16-bit and float images are refused" in text


def test_link_hard_links_the_radar_files(rig, tmp_path):
    _, _, recording = rig
    out = assemble_capture(tmp_path / "cap", radar_dir=recording, link=True)
    for source in mmwcas_files(recording):
        assert os.path.samefile(out / "radar" / source.name, source)


def test_link_across_file_systems_is_one_error_and_writes_nothing(rig, tmp_path,
                                                                   monkeypatch):
    import errno

    import metamoran.io.assemble as assemble

    def cross_device(source, destination):
        raise OSError(errno.EXDEV, os.strerror(errno.EXDEV), str(source), str(destination))

    monkeypatch.setattr(assemble.os, "link", cross_device)
    _, _, recording = rig
    with pytest.raises(InputError) as caught:
        assemble_capture(tmp_path / "cap", radar_dir=recording, link=True)
    message = str(caught.value)
    assert "hard link into the bundle" in message and "no --link, to copy" in message
    assert os.strerror(errno.EXDEV) in message and str(recording) in message
    assert not (tmp_path / "cap").exists()
    assert [p.name for p in tmp_path.iterdir()] == []  # no temporary folder left


def _bad_segmentation(tmp_path, original):
    path = tmp_path / "seg.json"
    mask = np.ones((HEIGHT + 1, WIDTH), dtype=bool)
    write_segmentation(path, Segmentation(instances=(Instance(id=1, label="car", score=1.0,
                                                              mask=mask),)))
    return ({"camera": CAMERA, "segmentation": path}, "seg.json",
            f"instances[0].mask.size (expected [{HEIGHT}, {WIDTH}] (camera height, width)")


def _float64_depth(tmp_path, original):
    path = tmp_path / "estimate.npy"
    np.save(path, np.ones((HEIGHT, WIDTH)))
    return {"mono_depth": path}, "estimate.npy", "expected float32, found float64"


def _other_board(tmp_path, original):
    doc = json.loads((original / "radar_calibration.json").read_text())
    doc["board"] = "awr1843boost"
    path = tmp_path / "cal.json"
    path.write_text(json.dumps(doc))
    return {"radar_calibration": path}, "cal.json", "expected 'mmwcas'"


def _wrong_size_image(tmp_path, original):
    path = tmp_path / "big.png"
    Image.new("RGB", (WIDTH + 2, HEIGHT)).save(path)
    return {"camera": CAMERA, "image": path}, "big.png", f"{WIDTH}x{HEIGHT} (camera)"


def _sixteen_bit_image(tmp_path, original):
    path = tmp_path / "deep.png"
    Image.fromarray(np.zeros((HEIGHT, WIDTH), np.uint16)).save(path)
    return {"camera": CAMERA, "image": path}, "deep.png", "camera frame mode"


def _sixteen_bit_rgb_image(tmp_path, original):  # Pillow reads it as mode RGB
    path = tmp_path / "deep_rgb.png"
    cv2.imwrite(str(path), np.zeros((HEIGHT, WIDTH, 3), np.uint16))
    return {"camera": CAMERA, "image": path}, "deep_rgb.png", "found RGB, 16-bit samples"


def _float_image(tmp_path, original):
    path = tmp_path / "float.tif"
    Image.fromarray(np.zeros((HEIGHT, WIDTH), np.float32)).save(path)
    return {"camera": CAMERA, "image": path}, "float.tif", "found F, 32-bit samples"


def _image_without_camera(tmp_path, original):
    return {"image": original / "image.png"}, "image.png", "a camera model"


def _frame_not_recorded(tmp_path, original):
    return {"frame_index": 3}, "recording", "expected 0..2"


def _missing_file(tmp_path, original):
    return {"lidar": tmp_path / "none.npy"}, "none.npy", "expected a file, found missing"


@pytest.mark.parametrize("case", [
    _bad_segmentation, _float64_depth, _other_board, _wrong_size_image, _sixteen_bit_image,
    _sixteen_bit_rgb_image, _float_image, _image_without_camera, _frame_not_recorded,
    _missing_file,
])
def test_a_bad_part_is_refused_by_name_and_nothing_is_written(rig, tmp_path, case):
    _, original, recording = rig
    options, named, says = case(tmp_path, original)
    out = tmp_path / "cap"
    with pytest.raises(InputError) as error:
        assemble_capture(out, radar_dir=recording, **options)
    assert named in str(error.value) and says in str(error.value)
    assert not out.exists()
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []


def test_an_existing_capture_is_never_replaced(rig, tmp_path, capsys):
    _, original, recording = rig
    out = tmp_path / "cap"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    assert main(["bundle", str(recording), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("metamoran: error: ") and "\n" not in err
    assert "expected absent or empty, found 1 entries" in err
    assert [p.name for p in out.iterdir()] == ["notes.txt"]
    with pytest.raises(InputError, match="outside the recording"):
        assemble_capture(recording / "cap", radar_dir=recording)


def test_a_missing_chip_file_is_named(rig, tmp_path, capsys):
    _, _, recording = rig
    broken = tmp_path / "broken"
    shutil.copytree(recording, broken)
    (broken / "slave2_0000_idx.bin").unlink()
    assert main(["bundle", str(broken), "--out", str(tmp_path / "cap")]) == 2
    err = capsys.readouterr().err.strip()
    assert "slave2_0000_idx.bin: chip index file (expected present, found missing)" in err
    assert not (tmp_path / "cap").exists()


def test_a_recording_given_as_a_capture_says_how_to_bundle_it(rig, capsys):
    _, _, recording = rig
    assert main(["radar", str(recording)]) == 2
    err = capsys.readouterr().err.strip()
    assert err == (f"metamoran: error: {recording / 'capture.json'}: capture manifest "
                   "(expected capture.json, found missing (the folder is an mmWave Studio "
                   "recording: 'metamoran bundle' makes a capture of it))")


def test_a_configuration_kept_outside_the_recording(rig, tmp_path):
    _, original, recording = rig
    chips = tmp_path / "chips"
    chips.mkdir()
    for source in mmwcas_files(recording, with_config=False):
        shutil.copyfile(source, chips / source.name)
    (config,) = [p for p in mmwcas_files(recording) if p.name.endswith(".mmwave.json")]
    kept = tmp_path / "session.json"
    shutil.copyfile(config, kept)
    with pytest.raises(InputError, match=r"exactly one \*\.mmwave\.json"):
        assemble_capture(tmp_path / "cap", radar_dir=chips)
    out = assemble_capture(tmp_path / "cap", radar_dir=chips, mmwave_json=kept)
    assert (out / "radar" / "session.mmwave.json").read_bytes() == config.read_bytes()
    new, old = load_capture(out), load_capture(original)
    assert new.config == old.config
    np.testing.assert_array_equal(new.frames.frame(2), old.frames.frame(2))


def test_a_calibration_whose_channels_missed_the_reflector_is_bundled_with_a_warning(
        rig, tmp_path, capsys):
    from metamoran.io.radar_calibration import write_radar_calibration

    _, _, recording = rig
    bins = np.full((12, 16), 300)
    bins[0, 5] = 350  # 50 bins of 1.19 cm: 0.59 m from the reference's peak
    path = write_radar_calibration(tmp_path / "cal.json", RadarCalibration(
        slope_hz_per_s=CONFIG.slope_hz_per_s, sample_rate_hz=CONFIG.sample_rate_hz,
        target_range_m=5.0, interp=5, reference=(11, 0), range_bin=bins,
        peak_value=np.ones((12, 16), complex), n_samples=256))
    out = tmp_path / "cap"
    assert main(["bundle", str(recording), "--out", str(out),
                 "--radar-calibration", str(path)]) == 0
    assert load_capture(out).calibration is not None
    assert capsys.readouterr().err == (
        f"metamoran bundle: warning: {path}: 1 of 192 channels peak more than 0.10 m from "
        "the reference (TX1/RX6): they did not see the reflector as their strongest "
        "return; record again (docs/calibration.md)\n")
    # run says it too: as it goes for one capture, in the capture's outcome in a batch
    warning = ("1 of 192 channels peak more than 0.10 m from the reference (TX1/RX6): they "
               "did not see the reflector as their strongest return; record again "
               "(docs/calibration.md)")
    assert main(["run", str(out), "--out", str(tmp_path / "r"), "--no-figures"]) == 0
    assert f"metamoran run: warning: {out}: {warning}\n" in capsys.readouterr().err
    import shutil

    shutil.copytree(out, tmp_path / "again")
    assert main(["run", str(out), str(tmp_path / "again"), "--out", str(tmp_path / "b"),
                 "--no-figures", "--workers", "1"]) == 0
    err = capsys.readouterr().err.splitlines()
    for capture in (out, tmp_path / "again"):
        assert f"metamoran run: warning: {capture}: {warning}" in err
