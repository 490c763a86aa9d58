"""The field checks shared by the hand-validated JSON readers."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from metamoran.calib.extrinsics import read_extrinsics_json
from metamoran.errors import InputError
from metamoran.io.json_fields import (
    ROTATION_TOLERANCE,
    check_rotation,
    float_array,
    is_finite_number,
    read_json,
    read_json_object,
)


def test_read_json_missing_invalid_and_not_an_object(tmp_path):
    path = tmp_path / "doc.json"
    with pytest.raises(InputError, match=r"doc\.json: thing \(expected a file, found missing\)"):
        read_json(path, "thing")
    with pytest.raises(InputError, match=r": thing \(expected a file, found a directory\)"):
        read_json(tmp_path, "thing")
    path.write_text("{not json")
    with pytest.raises(InputError, match=r"doc\.json: JSON \(expected valid JSON"):
        read_json(path, "thing")
    path.write_bytes(b'{"a": "\xff"}')
    with pytest.raises(InputError, match=r"doc\.json: JSON \(expected valid JSON"):
        read_json(path, "thing")
    path.write_text("[1, 2]")
    assert read_json(path, "thing") == [1, 2]
    with pytest.raises(InputError, match=r"doc\.json: document \(expected object, found list\)"):
        read_json_object(path, "thing")
    path.write_text('{"a": 1}')
    assert read_json_object(path, "thing") == {"a": 1}


def test_is_finite_number():
    assert is_finite_number(0) and is_finite_number(-2.5)
    for value in (True, None, "1", math.nan, math.inf, [1]):
        assert not is_finite_number(value)


def test_float_array_checks_presence_numbers_shape_and_finiteness():
    doc = {"K": [[1, 2], [3, 4]], "text": ["a"], "ragged": [[1], [2, 3]], "nan": [math.nan]}
    np.testing.assert_array_equal(float_array(doc, None, "K", (2, 2)), [[1, 2], [3, 4]])
    assert float_array(doc, None, "K", None).dtype == np.float64
    with pytest.raises(InputError, match=r"missing \(expected present, found missing\)"):
        float_array(doc, None, "missing", None)
    for key in ("text", "ragged"):
        with pytest.raises(InputError, match=rf"{key} \(expected numbers"):
            float_array(doc, None, key, None)
    with pytest.raises(InputError, match=r"K \(expected finite array of shape \(3, 3\)"):
        float_array(doc, None, "K", (3, 3))
    with pytest.raises(InputError, match=r"nan \(expected finite array"):
        float_array(doc, None, "nan", None)


def test_check_rotation_rejects_reflections_scalings_and_nan():
    rotation = Rotation.from_euler("xyz", [10, -20, 30], degrees=True).as_matrix()
    assert check_rotation(None, "R", rotation) is rotation
    reflection = rotation @ np.diag([1.0, 1.0, -1.0])
    scaled = rotation * (1 + 3 * ROTATION_TOLERANCE)
    with_nan = rotation.copy()
    with_nan[0, 0] = math.nan
    for bad in (reflection, scaled, with_nan):
        with pytest.raises(InputError, match=r"R \(expected a rotation \(orthonormal, det \+1\)"):
            check_rotation(None, "R", bad)


def test_read_extrinsics_json_bad_files(tmp_path):
    path = tmp_path / "extrinsics.json"
    rotation = Rotation.from_euler("z", 5, degrees=True).as_matrix()
    good = {"R": rotation.tolist(), "t_m": [0.1, 0.0, -0.05]}
    path.write_text(json.dumps(good))
    extrinsics = read_extrinsics_json(path)
    np.testing.assert_array_equal(extrinsics.rotation, rotation)
    np.testing.assert_array_equal(extrinsics.translation_m, good["t_m"])
    cases = [
        ({"t_m": good["t_m"]}, r"R \(expected present"),
        ({**good, "t_m": [0.1, 0.0]}, r"t_m \(expected finite array of shape \(3,\)"),
        ({**good, "t_m": [0.1, 0.0, math.nan]}, r"t_m \(expected finite array"),
        ({**good, "R": (-rotation).tolist()}, r"R \(expected a rotation"),
    ]
    for doc, message in cases:
        path.write_text(json.dumps(doc))
        with pytest.raises(InputError, match=rf"extrinsics\.json: {message}"):
            read_extrinsics_json(path)
    with pytest.raises(InputError, match=r"absent\.json: extrinsics \(expected a file"):
        read_extrinsics_json(tmp_path / "absent.json")
