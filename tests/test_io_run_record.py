"""``run.json``: the key changes with any capture file, option or code, and only then."""

from __future__ import annotations

import json
import os
from pathlib import Path

from metamoran.io.run_record import recorded_key, run_record, write_run_record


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


def test_recorded_key_needs_a_complete_readable_record(tmp_path):
    capture = _capture(tmp_path / "cap")
    out = tmp_path / "out"
    out.mkdir()
    record = run_record(capture, options={}, code_version="c0de", out_dir=out)
    write_run_record(out / "run.json", record)
    assert recorded_key(out) is None  # no result.json beside it
    (out / "result.json").write_text("{}")
    assert recorded_key(out) == record["key"]
    written = json.loads((out / "run.json").read_text())
    assert written["written_utc"].endswith("Z") and written["n_files"] == 2
    assert written["capture"] == str(capture.resolve())
    (out / "run.json").write_text("{truncated")
    assert recorded_key(out) is None
    (out / "run.json").write_text(json.dumps({**record, "version": 99}))
    assert recorded_key(out) is None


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
