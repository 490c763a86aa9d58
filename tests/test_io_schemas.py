"""The JSON Schemas in metamoran/schemas validate what the project writes and the contract's
own examples, and reject documents that break the contract."""

import json

import jsonschema
import numpy as np
import pytest

from metamoran.errors import InputError
from metamoran.io.bundle import write_capture_bundle
from metamoran.io.capture import load_schema, validate_json
from metamoran.radar.config import PRESETS
from metamoran.types import CameraModel, Extrinsics, Instance, ObjectTruth, Segmentation

SCHEMAS = ("capture", "segmentation", "truth", "radar_calibration", "result", "scene")
CONFIG = PRESETS["ti-default"].with_(n_samples=8, n_loops=1)

CONTRACT_RESULT = {
    "format": "metamoran.result", "version": 1, "mode": "fusion",
    "objects": [
        {"id": 3, "label": "car", "status": "ok",
         "depth_m": 41.31, "azimuth_deg": [-3.0, 2.0], "confidence": 0.93,
         "depth_image": {"points_m": [[0.1, 41.3, 0.0], [0.2, 41.5, 0.1]]},
         "baselines": {"naive_fusion_depth_m": 29.8, "monocular_depth_m": 52.4}},
        {"id": 4, "label": "person", "status": "occluded", "depth_m": None},
    ],
    "moving": [{"range_m": 301.2, "azimuth_deg": 4.1, "velocity_mps": -8.3, "snr_db": 9.5}],
    "timing_s": {"total": 0.12},
}

CONTRACT_CAPTURE = {
    "format": "metamoran.capture", "version": 1,
    "radar": {"board": "mmwcas", "data": "radar/", "frame": 1,
              "calibration": "radar_calibration.json"},
    "camera": {"image": "image.png", "width": 1224, "height": 1024,
               "K": [[1200.0, 0, 612], [0, 1200.0, 512], [0, 0, 1]],
               "dist": [0.0, 0.0, 0.0, 0.0, 0.0]},
    "extrinsics": {"R": [[1, 0, 0], [0, 0, 1], [0, -1, 0]], "t_m": [0.0, 0.0, 0.15]},
    "segmentation": "segmentation.json", "mono_depth": "mono_depth.npy",
    "lidar": "lidar.npy", "truth": "truth.json",
}


def _validate(doc, name):
    jsonschema.validate(doc, load_schema(name), cls=jsonschema.Draft202012Validator)


@pytest.mark.parametrize("name", SCHEMAS)
def test_schemas_are_valid_draft_2020_12(name):
    jsonschema.Draft202012Validator.check_schema(load_schema(name))


def test_contract_examples_validate():
    _validate(CONTRACT_CAPTURE, "capture")
    _validate(CONTRACT_RESULT, "result")
    _validate({"objects": [{"id": 3, "label": "car", "depth_m": 41.27, "los": True,
                            "moving": False, "velocity_mps": 0.0,
                            "azimuth_deg": [-3.1, 1.9]}]}, "truth")


@pytest.mark.parametrize("adc_npy", [False, True])
def test_written_bundle_json_validates(tmp_path, adc_npy):
    camera = CameraModel(K=np.array([[10.0, 0, 3.5], [0, 10.0, 2.5], [0, 0, 1]]),
                         dist=np.zeros(5), width=8, height=6)
    out = write_capture_bundle(
        tmp_path / "cap", config=CONFIG, frames=np.zeros((2, 1, 12, 16, 8), np.complex64),
        camera=camera, image=np.zeros((6, 8, 3), np.uint8),
        extrinsics=Extrinsics(rotation=np.eye(3), translation_m=np.zeros(3)),
        segmentation=Segmentation(instances=(
            Instance(id=1, label="car", score=0.5, mask=np.ones((6, 8), bool)),)),
        truth=(ObjectTruth(id=1, label="car", depth_m=10.0, los=True, moving=True,
                           velocity_mps=-2.0, azimuth_deg=(-1.0, 1.0)),),
        adc_npy=adc_npy,
    )
    capture_doc = json.loads((out / "capture.json").read_text())
    _validate(capture_doc, "capture")
    assert ("config" in capture_doc["radar"]) == adc_npy
    _validate(json.loads((out / "segmentation.json").read_text()), "segmentation")
    _validate(json.loads((out / "truth.json").read_text()), "truth")


def test_written_radar_calibration_validates(tmp_path):
    module = pytest.importorskip("metamoran.io.radar_calibration")
    from metamoran.types import RadarCalibration

    calibration = RadarCalibration(
        slope_hz_per_s=7.8986e13, sample_rate_hz=8e6, target_range_m=5.0, interp=5,
        reference=(11, 0), range_bin=np.full((12, 16), 25),
        peak_value=np.full((12, 16), 1.0 + 2.0j))
    path = module.write_radar_calibration(tmp_path / "radar_calibration.json", calibration)
    doc = json.loads(path.read_text())
    _validate(doc, "radar_calibration")
    doc["range_bin"] = doc["range_bin"][:11]
    with pytest.raises(jsonschema.ValidationError):
        _validate(doc, "radar_calibration")


def test_result_schema_ties_depth_to_status():
    bad_ok = json.loads(json.dumps(CONTRACT_RESULT))
    bad_ok["objects"][0]["depth_m"] = None
    with pytest.raises(jsonschema.ValidationError):
        _validate(bad_ok, "result")
    bad_missing = json.loads(json.dumps(CONTRACT_RESULT))
    bad_missing["objects"][1]["depth_m"] = 12.0
    with pytest.raises(jsonschema.ValidationError):
        _validate(bad_missing, "result")
    bad_mode = dict(CONTRACT_RESULT, mode="camera_only")
    with pytest.raises(InputError, match=r"r\.json: mode \(expected \[\"fusion\", "
                                         r"\"radar_only\"\], found 'camera_only'\)"):
        validate_json(bad_mode, "result", path="r.json")


def test_adc_npy_manifest_requires_config_with_positions():
    doc = json.loads(json.dumps(CONTRACT_CAPTURE))
    doc["radar"] = {"board": "generic", "data": "adc.npy"}
    with pytest.raises(InputError, match=r"c\.json: radar\.config \(expected present"):
        validate_json(doc, "capture", path="c.json")
    doc["radar"]["config"] = dict(CONFIG.to_dict())
    with pytest.raises(InputError, match=r"radar\.config\.tx_positions_m \(expected present"):
        validate_json(doc, "capture", path="c.json")


def test_capture_schema_rejects_bad_matrices():
    doc = json.loads(json.dumps(CONTRACT_CAPTURE))
    doc["camera"]["dist"] = [0.0, 0.0, 0.0, 0.0]
    with pytest.raises(InputError, match=r"camera\.dist \(expected >= 5 items, found 4 items"):
        validate_json(doc, "capture", path="c.json")
    doc = json.loads(json.dumps(CONTRACT_CAPTURE))
    doc["extrinsics"]["R"][1] = [0, 0]
    with pytest.raises(InputError, match=r"extrinsics\.R\[1\] \(expected >= 3 items"):
        validate_json(doc, "capture", path="c.json")


def test_result_schema_knows_the_pinned_optional_keys():
    doc = json.loads(json.dumps(CONTRACT_RESULT))
    doc["objects"][1]["notes"] = ["mask cut by cart 7 in front"]
    doc["moving"][0].update(elevation_deg=0.4, pan_deg=4.3, tilt_deg=0.2,
                            frames_integrated=4, mover=0)
    _validate(doc, "result")
    for broken in ({"pan_deg": 4.3}, {"tilt_deg": 0.2}, {"elevation_deg": "up"}):
        entry = {"range_m": 301.2, "azimuth_deg": 4.1, "velocity_mps": -8.3, **broken}
        with pytest.raises(jsonschema.ValidationError):
            _validate(dict(doc, moving=[entry]), "result")
    doc["objects"][1]["notes"] = [3]
    with pytest.raises(jsonschema.ValidationError):
        _validate(doc, "result")
