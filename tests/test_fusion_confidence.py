"""The depth-choice confidence model (fusion/confidence.py)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from metamoran.errors import InputError
from metamoran.fusion.confidence import (
    CONFIDENCE_FEATURES,
    ConfidenceModel,
    choice_features,
    depth_confidence,
    load_confidence_model,
)


def _features(**overrides):
    depths = np.linspace(5.0, 25.0, 401)
    power = np.exp(-0.5 * ((depths - 12.0) / 0.1) ** 2) \
        + 0.4 * np.exp(-0.5 * ((depths - 20.0) / 0.1) ** 2)
    kwargs = dict(z=30.0, rule="strongest peak", truncated=False, depth_m=12.0,
                  monocular_depth_m=10.0, passband_range_m=19.3, depths_m=depths,
                  power=power, label="car", range_resolution_m=0.042)
    kwargs.update(overrides)
    return choice_features(**kwargs)


def test_choice_features_measure_the_choice():
    f = _features()
    assert tuple(f) == CONFIDENCE_FEATURES
    assert f["log_z"] == pytest.approx(math.log(30.0))
    assert f["abs_log_depth_over_mono"] == pytest.approx(math.log(1.2))
    assert f["runner_up"] == pytest.approx(0.4, rel=1e-3)  # the 20 m peak over the 12 m one
    assert f["mono_beyond_passband"] == 0.0 and f["truncated"] == 0.0
    assert sum(v for k, v in f.items() if k.startswith("rule=")) == 0.0  # strongest peak
    lesser = _features(depth_m=20.0, rule="closer peak (object in front)", label="person",
                       monocular_depth_m=21.0, truncated=True)
    assert lesser["runner_up"] == 2.0  # 2.5x, capped: a rule took the lesser peak
    assert lesser["rule=closer peak"] == 1.0 and lesser["label=person"] == 1.0
    assert lesser["mono_beyond_passband"] == 1.0 and lesser["truncated"] == 1.0
    assert _features(rule="no significant peak")["rule=other"] == 1.0
    assert _features(z=0.3)["log_z"] == 0.0
    assert _features(monocular_depth_m=None)["abs_log_depth_over_mono"] == 0.0
    with pytest.raises(ValueError, match="z must be finite"):
        _features(z=float("nan"))


def test_without_a_model_the_confidence_is_the_z_logistic():
    f = _features(z=10.0)
    assert depth_confidence(f, None) == pytest.approx(1 / (1 + math.exp(-2.0)))
    assert depth_confidence(f, None, z_threshold=10.0) == pytest.approx(0.5)


def test_shipped_model_loads_and_ranks_out_of_reach_choices_lower():
    model = load_confidence_model()
    assert model.coef.shape == (len(CONFIDENCE_FEATURES),)
    assert "development captures" in model.source
    strong, weak = _features(z=60.0), _features(z=8.0)
    assert depth_confidence(strong, model) > depth_confidence(weak, model)
    beyond = _features(monocular_depth_m=25.0, depth_m=12.0)
    inside = _features(monocular_depth_m=12.0, depth_m=12.0)
    assert depth_confidence(beyond, model) < depth_confidence(inside, model)
    assert 0.0 < depth_confidence(beyond, model) < 1.0


def test_a_model_file_with_other_features_is_an_input_error(tmp_path):
    doc = {"format": "metamoran.depth_confidence", "version": 1,
           "features": list(CONFIDENCE_FEATURES[:-1]), "coef": [0.0] * 11, "intercept": 0.0}
    path = tmp_path / "model.json"
    path.write_text(json.dumps(doc))
    with pytest.raises(InputError, match="model.json.*features"):
        load_confidence_model(path)
    doc["features"] = list(CONFIDENCE_FEATURES)
    doc["coef"] = [0.0] * 3
    path.write_text(json.dumps(doc))
    with pytest.raises(InputError, match="coef"):
        load_confidence_model(path)
    doc["coef"] = [0.0] * len(CONFIDENCE_FEATURES)
    path.write_text(json.dumps(doc))
    assert load_confidence_model(path).probability(_features()) == pytest.approx(0.5)


def test_the_pipeline_reports_the_models_probability():
    from fixtures.fusion_scenes import SceneSpec, car_box, clutter_boxes, fixture_config, make_scene
    from metamoran.fusion.pipeline import PipelineOptions, run_pipeline

    car = car_box(1, 24.0, -6.0)
    capture = make_scene(SceneSpec("car", (car,) + clutter_boxes(5, avoid=(car,)),
                                   mono_scale=1.25, seed=11),
                         config=fixture_config(n_samples=256))
    model = ConfidenceModel(np.zeros(len(CONFIDENCE_FEATURES)), 0.0)
    model.coef[0] = 1.0  # log z only
    result = run_pipeline(capture, options=PipelineOptions(use_weak_bounds=False,
                                                           confidence_model=model))
    (obj,) = [o for o in result.objects if o.id == 1]
    features = obj.diagnostics["confidence_features"]
    assert obj.confidence == pytest.approx(1 / (1 + math.exp(-features["log_z"])))
    assert features["log_z"] == pytest.approx(math.log(obj.diagnostics["score"]))
