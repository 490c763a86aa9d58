"""``run.json``: the key changes with any capture file, option or code, and only then."""

from __future__ import annotations

import json
import os
from pathlib import Path

from metamoran.io.run_record import (
    outputs_digests,
    recorded_key,
    run_record,
    write_run_record,
)


def _capture(root: Path) -> Path:
    root.mkdir()
    (root / "capture.json").write_text("{}")
    (root / "radar").mkdir()
    (root / "radar" / "master_0000_data.bin").write_bytes(b"\0" * 64)
    return root


def _key(capture, out, **options):
    return run_record(capture, options=options or {"frame_index": None},
                      code_version="c0de", out_dir=out, owned_names=("result.json",))["key"]


def test_key_follows_every_capture_file_by_size_and_mtime(tmp_path):
    capture = _capture(tmp_path / "cap")
    out = tmp_path / "out"
    first = _key(capture, out)
    assert _key(capture, out) == first
    data = capture / "radar" / "master_0000_data.bin"
    stat = data.stat()
    os.utime(data, ns=(stat.st_atime_ns, stat.st_mtime_ns + 1_000_000))
    touched = _key(capture, out)
    assert touched != first
    (capture / "segmentation.json").write_text("{}")  # a file added
    assert _key(capture, out) not in {first, touched}


def test_key_follows_options_code_and_the_files_an_option_names(tmp_path):
    capture = _capture(tmp_path / "cap")
    out = tmp_path / "out"
    bounds = tmp_path / "bounds.json"
    bounds.write_text("[1]")
    base = _key(capture, out, weak_bounds_path=bounds)
    assert _key(capture, out, weak_bounds_path=bounds, figures=False) != base
    other_code = run_record(capture, options={"weak_bounds_path": bounds},
                            code_version="beef", out_dir=out)["key"]
    assert other_code != base
    bounds.write_text("[1, 2]")
    assert _key(capture, out, weak_bounds_path=bounds) != base


def test_a_run_into_the_capture_folder_leaves_its_own_files_out(tmp_path):
    capture = _capture(tmp_path / "cap")
    before = _key(capture, capture)
    (capture / "result.json").write_text("{}")  # what the run writes there
    (capture / "run.json").write_text("{}")
    assert _key(capture, capture) == before
    (capture / "notes.txt").write_text("the user's")
    assert _key(capture, capture) != before


def _write_complete_run(capture, out):
    """A result, a figure and the record written with them; the record."""
    out.mkdir()
    (out / "result.json").write_text('{"objects": []}')
    (out / "heatmap.png").write_bytes(b"png")
    record = run_record(capture, options={}, code_version="c0de", out_dir=out)
    record["outputs"] = outputs_digests(out, ("result.json", "heatmap.png", "labels.png"))
    write_run_record(out / "run.json", record)
    return record


def test_recorded_key_needs_a_complete_readable_record(tmp_path):
    capture = _capture(tmp_path / "cap")
    out = tmp_path / "out"
    record = _write_complete_run(capture, out)
    assert sorted(record["outputs"]) == ["heatmap.png", "result.json"]  # those written
    assert recorded_key(out) == record["key"]
    written = json.loads((out / "run.json").read_text())
    assert written["written_utc"].endswith("Z") and written["n_files"] == 2
    assert written["capture"] == str(capture.resolve())
    for broken in ("{truncated", json.dumps({**record, "version": 1}),
                   json.dumps({k: v for k, v in record.items() if k != "outputs"})):
        (out / "run.json").write_text(broken)
        assert recorded_key(out) is None
    write_run_record(out / "run.json", {**record, "outputs": {"heatmap.png": "x"}})
    assert recorded_key(out) is None  # a record must vouch for a result


def test_recorded_key_needs_the_very_outputs_it_was_written_with(tmp_path):
    capture = _capture(tmp_path / "cap")
    for name, spoil in (("cut", lambda out: (out / "result.json").write_text('{"obj')),
                        ("same size", lambda out: (out / "result.json").write_text(
                            '{"objects": [1]}'[:15])),
                        ("figure gone", lambda out: (out / "heatmap.png").unlink())):
        out = tmp_path / name
        record = _write_complete_run(capture, out)
        assert recorded_key(out) == record["key"]
        spoil(out)
        assert recorded_key(out) is None, name


def test_a_batchs_output_folders_are_not_part_of_a_capture(tmp_path):
    capture = _capture(tmp_path / "cap")
    results = capture / "results"  # run cap other --out cap/results
    before = run_record(capture, options={}, code_version="c0de", out_dir=results / "cap",
                        skipped_dirs=[results / "cap", results / "other"])["key"]
    (results / "other").mkdir(parents=True)
    (results / "other" / "result.json").write_text("{}")  # the other capture's result
    after = run_record(capture, options={}, code_version="c0de", out_dir=results / "cap",
                       skipped_dirs=[results / "cap", results / "other"])["key"]
    assert after == before
    # --out the captures' parent: the capture's own folder is its output folder
    itself = run_record(capture, options={}, code_version="c0de", out_dir=capture,
                        skipped_dirs=[capture])
    assert itself["n_files"] == 3  # capture.json, the radar file, the other's result


def test_package_version_follows_every_file_of_the_package(tmp_path):
    from metamoran.io.run_record import package_version

    package = tmp_path / "metamoran"
    (package / "data").mkdir(parents=True)
    (package / "__init__.py").write_text("")
    (package / "data" / "table.json").write_text("[1]")
    first = package_version(package)
    assert package_version() != first and len(first) == 16
    (package / "__pycache__").mkdir()
    (package / "__pycache__" / "x.pyc").write_bytes(b"compiled")
    assert package_version(package) == first
    (package / "data" / "table.json").write_text("[2]")
    assert package_version(package) != first
