"""Bad input found by the input audit (/tmp/audit/REPORT.md): one test per fix.

Each test builds a small valid capture or file, breaks one thing, and checks the one-line
:class:`~metamoran.errors.InputError` (file, what, expected vs found) or the corrected
behaviour.
"""

import json

import numpy as np
import pytest

from metamoran.errors import InputError
from metamoran.io.mmwcas import write_mmwcas
from metamoran.radar.config import PRESETS, read_mmwave_json

# 12 TX in a scrambled order, so that a wrong TX mapping shows.
SMALL = PRESETS["ti-default"].with_(
    n_samples=8, n_loops=3, tx_order=(11, 3, 7, 0, 9, 1, 5, 10, 2, 8, 4, 6), n_frames=2
)


@pytest.fixture
def mmwave_json(tmp_path):
    """The ``*.mmwave.json`` of a written MMWCAS folder (4 devices, ids 0-3 in order)."""
    folder = write_mmwcas(tmp_path / "radar", np.zeros((2, 3, 12, 16, 8), np.complex64), SMALL)
    return folder / "radar.mmwave.json"


def _edit(path, edit):
    doc = json.loads(path.read_text())
    edit(doc)
    path.write_text(json.dumps(doc))


def _device(doc, index):
    return doc["mmWaveDevices"][index]["rfConfig"]


# --- F3: fields of *.mmwave.json parsed without checks -------------------------------------


def _chirp0_of_device3(doc):
    return _device(doc, 3)["rlChirps"][0]["rlChirpCfg_t"]


@pytest.mark.parametrize(("edit", "message"), [
    (lambda d: _chirp0_of_device3(d).update(txEnable="0xZZ"),
     r"radar\.mmwave\.json: mmWaveDevices\[3\]\.rfConfig\.rlChirps\[0\]\.rlChirpCfg_t\."
     r"txEnable \(expected hex mask such as '0x7', found string '0xZZ'\)"),
    (lambda d: _chirp0_of_device3(d).update(chirpStartIdx="first"),
     r"radar\.mmwave\.json: mmWaveDevices\[3\]\.rfConfig\.rlChirps\[0\]\.rlChirpCfg_t\."
     r"chirpStartIdx \(expected integer, found string 'first'\)"),
    (lambda d: d["mmWaveDevices"].append("oops"),
     r"radar\.mmwave\.json: mmWaveDevices\[4\] \(expected object, found string 'oops'\)"),
], ids=["txEnable bad hex", "chirpStartIdx string", "device not an object"])
def test_mmwave_field_of_wrong_type_names_file_and_field(mmwave_json, edit, message):
    _edit(mmwave_json, edit)
    with pytest.raises(InputError, match=message):
        read_mmwave_json(mmwave_json)


# --- F8: devices mapped by mmWaveDeviceId; devices that disagree; RX disabled ---------------


def test_mmwave_devices_listed_in_another_order_map_tx_by_device_id(mmwave_json):
    _edit(mmwave_json, lambda d: d.update(mmWaveDevices=d["mmWaveDevices"][::-1]))
    assert read_mmwave_json(mmwave_json).tx_order == SMALL.tx_order


def test_mmwave_device_ids_must_be_0_to_3_once(mmwave_json):
    _edit(mmwave_json, lambda d: d["mmWaveDevices"][2].update(mmWaveDeviceId=1))
    with pytest.raises(InputError, match=r"mmWaveDevices\[2\]\.mmWaveDeviceId \(expected each "
                                         r"of 0\.\.3 once, found 1 again \(as mmWaveDevices\[1\]"):
        read_mmwave_json(mmwave_json)


@pytest.mark.parametrize(("block", "key", "value"), [
    ("rlProfiles", "numAdcSamples", 256),
    ("rlProfiles", "freqSlopeConst_MHz_usec", 70.0),
    ("rlFrameCfg_t", "numLoops", 128),
], ids=["samples", "slope", "loops"])
def test_mmwave_device_profile_or_frame_differing_from_device_0(mmwave_json, block, key, value):
    def edit(doc):
        rf = _device(doc, 2)
        target = rf["rlProfiles"][0]["rlProfileCfg_t"] if block == "rlProfiles" else rf[block]
        target[key] = value

    _edit(mmwave_json, edit)
    with pytest.raises(InputError, match=rf"mmWaveDevices\[2\]\.rfConfig\..*\.{key} \(expected "
                                         rf".* \(as mmWaveDevices\[0\]\..*found {value:g}\)"):
        read_mmwave_json(mmwave_json)


def test_mmwave_rx_channel_disabled(mmwave_json):
    _edit(mmwave_json, lambda d: _device(d, 1)["rlChanCfg_t"].update(rxChannelEn="0x3"))
    with pytest.raises(InputError, match=r"mmWaveDevices\[1\]\.rfConfig\.rlChanCfg_t\."
                                         r"rxChannelEn \(expected 0xF \(RX5-8 enabled.*found "
                                         r"string '0x3'\)"):
        read_mmwave_json(mmwave_json)


# --- F2: adc.npy positions without element_spacing_m ---------------------------------------


def _adc_bundle(tmp_path, array, *, edit_config=None):
    from metamoran.io.bundle import write_capture_bundle

    frames = np.zeros((2, SMALL.n_loops, array.n_tx, array.n_rx, SMALL.n_samples), np.complex64)
    config = SMALL.with_(tx_order=tuple(range(array.n_tx - 1, -1, -1)))
    out = write_capture_bundle(tmp_path / "cap", config=config, frames=frames, array=array,
                               adc_npy=True)
    manifest = out / "capture.json"
    doc = json.loads(manifest.read_text())
    del doc["radar"]["config"]["element_spacing_m"]
    if edit_config is not None:
        edit_config(doc["radar"]["config"])
    manifest.write_text(json.dumps(doc))
    return out


def test_adc_npy_cascade_positions_without_spacing_give_the_layout_grid(tmp_path):
    from metamoran.io.capture import load_capture
    from metamoran.radar.array import MMWCAS_ELEMENT_SPACING_M, mmwcas_array

    # centre frequency 77.5 GHz, not the layout's 76.8 GHz: with lambda/2 there as the step
    # (the old default) element 85 of the ULA lies more than half a step off its grid point
    assert 85 * abs(0.5 * SMALL.wavelength_m / MMWCAS_ELEMENT_SPACING_M - 1) > 0.5
    capture = load_capture(_adc_bundle(tmp_path, mmwcas_array()))
    assert capture.array.element_spacing_m == pytest.approx(MMWCAS_ELEMENT_SPACING_M, rel=1e-12)
    assert len(capture.array.azimuth_ula()[0]) == 86


@pytest.mark.parametrize(("edit", "message"), [
    (lambda c: c["tx_positions_m"][1].__setitem__(0, c["tx_positions_m"][1][0] + 0.0007),
     r"capture\.json: radar\.config\.tx_positions_m \+ rx_positions_m \(expected virtual "
     r"positions \(TX \+ RX\) on a regular grid, found no common step"),
    (lambda c: c.update(element_spacing_m=0.0019389),
     r"capture\.json: radar\.config\.element_spacing_m \(expected the grid step of the virtual "
     r"positions \(TX \+ RX\), 0\.001951774 m, found 0\.0019389 m \(a virtual element 0\.\d\d "
     r"steps off its grid\)\)"),
], ids=["positions off any grid", "spacing not the positions' grid"])
def test_adc_npy_positions_off_grid_name_capture_json(tmp_path, edit, message):
    from metamoran.io.capture import load_capture
    from metamoran.radar.array import mmwcas_array

    with pytest.raises(InputError, match=message):
        load_capture(_adc_bundle(tmp_path, mmwcas_array(), edit_config=edit))


# --- F7 (reader part), F11c: mono_depth.npy values and non-.npy files ------------------------


@pytest.fixture
def bundle_with_depth(tmp_path):
    from metamoran.io.bundle import write_capture_bundle
    from metamoran.types import CameraModel

    camera = CameraModel(K=np.array([[50.0, 0, 19.5], [0, 50.0, 14.5], [0, 0, 1]]),
                         dist=np.zeros(5), width=40, height=30)
    depth = np.full((30, 40), 20.0, np.float32)
    depth[0, :5] = np.nan  # unknown: legal
    return write_capture_bundle(tmp_path / "cap", config=SMALL, frames=np.zeros(
        (2, 3, 12, 16, 8), np.complex64), camera=camera, mono_depth_m=depth)


@pytest.mark.parametrize(("value", "found"), [
    (-20.0, "3 negative pixels"), (np.inf, "3 infinite pixels"), (0.0, "3 zero pixels"),
])
def test_mono_depth_negative_zero_or_infinite_is_refused(bundle_with_depth, value, found):
    from metamoran.io.capture import load_capture

    assert np.isnan(load_capture(bundle_with_depth).mono_depth_m[0, 0])
    depth = np.load(bundle_with_depth / "mono_depth.npy")
    depth[10, 10:13] = value
    np.save(bundle_with_depth / "mono_depth.npy", depth)
    with pytest.raises(InputError, match=rf"mono_depth\.npy: monocular depth values \(expected "
                                         rf"finite metres > 0, or NaN where unknown, found "
                                         rf"{found}\)"):
        load_capture(bundle_with_depth)


def test_mono_depth_that_is_not_a_npy_file_says_so(bundle_with_depth):
    from metamoran.io.capture import load_capture

    (bundle_with_depth / "mono_depth.npy").write_bytes(b"garbage" * 10)
    with pytest.raises(InputError, match=r"mono_depth\.npy: monocular depth \(expected a \.npy "
                                         r"array, found not a \.npy file \(no NUMPY header\)\)$"):
        load_capture(bundle_with_depth)


# --- F5, F15: calibration sources; F11f: ragged peak_value ----------------------------------


def test_calibrate_from_a_file_that_is_not_mat(tmp_path):
    from metamoran.radar.calibration import calibration_from_ti_mat

    fake = tmp_path / "fake.mat"
    fake.write_bytes(b"garbage\n")
    with pytest.raises(InputError, match=r"fake\.mat: MAT file \(expected MATLAB v5/v7 \.mat, "
                                         r"found Mat file appears to be truncated\)"):
        calibration_from_ti_mat(fake)


def test_calibration_source_with_zero_peaks_is_refused(tmp_path):
    import scipy.io

    from metamoran.radar.calibration import calibration_from_ti_mat, estimate_calibration

    path = tmp_path / "zero.mat"
    scipy.io.savemat(path, {"calibResult": {"Rx_fft": np.zeros((5 * 256, 16, 12))},
                            "params": {"Slope_MHzperus": 78.986, "Sampling_Rate_sps": 8e6}})
    message = (r"corner reflector peaks .*\(expected a finite, non-zero peak in every TX/RX "
               r"channel, found 192 of 192 channels zero or not finite \(first TX1/RX1\)\)")
    with pytest.raises(InputError, match=r"zero\.mat: " + message):
        calibration_from_ti_mat(path)
    config = PRESETS["ti-default"].with_(n_loops=2)
    with pytest.raises(InputError, match=r"cap: " + message):
        estimate_calibration(np.zeros((2, 12, 16, 256), np.complex64), config, source="cap")


def _calibrated_bundle(tmp_path, edit):
    from metamoran.io.bundle import write_capture_bundle
    from metamoran.types import RadarCalibration

    rng = np.random.default_rng(0)
    calibration = RadarCalibration(
        slope_hz_per_s=7.8986e13, sample_rate_hz=8e6, target_range_m=5.0, interp=5,
        reference=(11, 0), range_bin=rng.integers(20, 30, size=(12, 16)),
        peak_value=rng.normal(size=(12, 16)) + 1j * rng.normal(size=(12, 16)) + 3)
    out = write_capture_bundle(tmp_path / "cap", config=SMALL, calibration=calibration,
                               frames=np.zeros((2, 3, 12, 16, 8), np.complex64))
    path = out / "radar_calibration.json"
    doc = json.loads(path.read_text())
    edit(doc)
    path.write_text(json.dumps(doc))
    return out


def test_calibration_for_another_board_is_refused_when_loaded(tmp_path):
    from metamoran.io.capture import load_capture

    out = _calibrated_bundle(tmp_path, lambda d: d.update(board="awr1843"))
    with pytest.raises(InputError, match=r"radar_calibration\.json: board \(expected 'mmwcas' "
                                         r"\(radar\.board of capture\.json\), found 'awr1843'\)"):
        load_capture(out)


def test_ragged_peak_value_names_the_entry(tmp_path):
    from metamoran.io.capture import load_capture

    out = _calibrated_bundle(tmp_path, lambda d: d["peak_value"][0].__setitem__(3, 1.0))
    with pytest.raises(InputError, match=r"radar_calibration\.json: peak_value shape \(expected "
                                         r"\(12, 16, 2\), found number 1\.0 at "
                                         r"peak_value\[0\]\[3\]\)"):
        load_capture(out)


# --- F11a,b: a frame size that disagrees with the chip files blames the mmwave.json ---------


@pytest.mark.parametrize(("block", "key", "value", "found"), [
    ("rlProfiles", "numAdcSamples", 6, r"3456 bytes = numAdcSamples 6 x 12 chirps x numLoops 3"),
    ("rlFrameCfg_t", "numLoops", 1, r"1536 bytes = numAdcSamples 8 x 12 chirps x numLoops 1"),
], ids=["numAdcSamples", "numLoops"])
def test_frame_size_mismatch_names_the_mmwave_json_values(mmwave_json, block, key, value, found):
    from metamoran.io.mmwcas import open_mmwcas

    def edit(doc):
        for index in range(4):
            rf = _device(doc, index)
            (rf["rlProfiles"][0]["rlProfileCfg_t"] if block == "rlProfiles" else rf[block])[
                key] = value

    _edit(mmwave_json, edit)
    with pytest.raises(InputError, match=r"radar\.mmwave\.json: frame size of one chip \("
                                         r"expected 4608 bytes \(the records of "
                                         r"master_0000_idx\.bin: 2 frames filling "
                                         r"master_0000_data\.bin\), found " + found):
        open_mmwcas(mmwave_json.parent)


# --- F11e: a string in camera.json shown as a string ----------------------------------------


def test_camera_json_width_string_is_shown_quoted(tmp_path):
    from metamoran.calib.camera import CameraCalibration, read_camera_json, write_camera_json

    K = np.array([[1000.0, 0, 611.5], [0, 1000.0, 511.5], [0, 0, 1]])
    path = write_camera_json(tmp_path / "camera.json", CameraCalibration(
        K=K, dist=np.zeros(5), width=1224, height=1024, rms_px=0.1))
    _edit(path, lambda d: d.update(width="1224"))
    with pytest.raises(InputError, match=r"camera\.json: width \(expected positive integer, "
                                         r"found string '1224'\)"):
        read_camera_json(path)


# --- C1: truth.json is for evaluation only ---------------------------------------------------


def test_malformed_truth_does_not_stop_a_load_without_truth(tmp_path):
    from metamoran.io.bundle import write_capture_bundle
    from metamoran.io.capture import load_capture
    from metamoran.types import ObjectTruth

    truth = (ObjectTruth(id=3, label="car", depth_m=41.27, los=True, moving=False,
                         velocity_mps=0.0, azimuth_deg=(-3.1, 1.9)),)
    out = write_capture_bundle(tmp_path / "cap", config=SMALL, truth=truth,
                               frames=np.zeros((2, 3, 12, 16, 8), np.complex64))
    _edit(out / "truth.json", lambda d: d["objects"][0].update(depth_m="far"))
    assert load_capture(out, truth=False).truth is None
    with pytest.raises(InputError, match=r"truth\.json: objects\[0\]\.depth_m \(expected number, "
                                         r"found string 'far'\)"):
        load_capture(out)  # evaluation keeps the strict reading


# --- C4: radar.board is not part of the adc.npy form ------------------------------------------


def test_adc_npy_capture_without_board_loads_but_a_folder_needs_it(tmp_path):
    from metamoran.io.bundle import write_capture_bundle
    from metamoran.io.capture import load_capture
    from metamoran.radar.array import mmwcas_array

    adc = _adc_bundle(tmp_path / "a", mmwcas_array())
    folder = write_capture_bundle(tmp_path / "f" / "cap", config=SMALL,
                                  frames=np.zeros((2, 3, 12, 16, 8), np.complex64))
    for out in (adc, folder):
        _edit(out / "capture.json", lambda d: d["radar"].pop("board"))
    assert load_capture(adc).frames.n_frames == 2
    with pytest.raises(InputError, match=r"capture\.json: radar\.board \(expected present, "
                                         r"found missing\)"):
        load_capture(folder)


# --- C2: an image named in capture.json but absent is a camera failure ---------------------


def test_named_but_absent_image_is_a_camera_failure(bundle_with_depth):
    from PIL import Image

    from metamoran.io.capture import load_capture

    image_path = bundle_with_depth / "image.png"
    Image.fromarray(np.zeros((30, 40, 3), np.uint8)).save(image_path)
    _edit(bundle_with_depth / "capture.json", lambda d: d["camera"].update(image="image.png"))
    assert load_capture(bundle_with_depth).image.shape == (30, 40, 3)
    image_path.unlink()
    capture = load_capture(bundle_with_depth)
    assert capture.camera is not None and capture.image is None
