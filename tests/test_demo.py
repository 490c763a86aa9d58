"""The demo's table: the target's truth from truth.json, the others' from the simulator."""

from metamoran.demo import _table


def test_table_gives_every_ranged_object_its_truth_and_role():
    result = {"objects": [
        {"id": 1, "label": "car", "status": "ok", "depth_m": 53.8,
         "baselines": {"naive_fusion_depth_m": 3.0, "monocular_depth_m": 53.3}},
        {"id": 7, "label": "car", "status": "ok", "depth_m": 21.34, "baselines": {}},
        {"id": 9, "label": "person", "status": "not_found", "depth_m": None, "baselines": {}},
    ]}
    lines = _table(result, {"objects": [{"id": 1, "depth_m": 53.83}]}, {7: 21.3}).splitlines()
    assert lines[0].split() == ["id", "label", "role", "status", "truth", "metamoran",
                                "naive", "monocular"]
    assert lines[1].split() == ["1", "car", "target", "ok", "53.83", "53.80", "3.00", "53.30"]
    assert lines[2].split() == ["7", "car", "other", "ok", "21.30", "21.34", "-", "-"]
    assert lines[3].split() == ["9", "person", "other", "not_found", "-", "-", "-", "-"]
