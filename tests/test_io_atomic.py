import json
from pathlib import Path

import numpy as np
import pytest

from metamoran.errors import InputError
from metamoran.io.atomic import (
    atomic_directory,
    atomic_save_npy,
    atomic_write_bytes,
    atomic_write_json,
    atomic_write_text,
)


def _leftovers(folder):
    return sorted(p.name for p in folder.iterdir() if p.name.startswith("."))


def test_atomic_file_writers_write_exact_content_and_leave_no_temp(tmp_path):
    atomic_write_bytes(tmp_path / "a.bin", b"\x00\x01\xff")
    atomic_write_text(tmp_path / "sub" / "b.txt", "héllo\n")
    atomic_write_json(tmp_path / "c.json", {"x": [1, 2.5]})
    atomic_save_npy(tmp_path / "d.data", np.arange(6, dtype=np.float32).reshape(2, 3))
    assert (tmp_path / "a.bin").read_bytes() == b"\x00\x01\xff"
    assert (tmp_path / "sub" / "b.txt").read_text(encoding="utf-8") == "héllo\n"
    text = (tmp_path / "c.json").read_text()
    assert json.loads(text) == {"x": [1, 2.5]} and text.startswith('{\n  "x"')
    loaded = np.load(tmp_path / "d.data")  # exactly the given name, no ".npy" added
    assert loaded.dtype == np.float32 and loaded.tolist() == [[0, 1, 2], [3, 4, 5]]
    assert _leftovers(tmp_path) == [] and _leftovers(tmp_path / "sub") == []


def test_atomic_file_failure_keeps_previous_content(tmp_path):
    target = tmp_path / "c.json"
    atomic_write_json(target, {"old": True})
    with pytest.raises(ValueError):
        atomic_write_json(target, {"bad": float("nan")})
    with pytest.raises(TypeError):
        atomic_write_json(target, {"bad": object()})
    assert json.loads(target.read_text()) == {"old": True}
    assert _leftovers(tmp_path) == []


def test_atomic_directory_replaces_only_when_complete(tmp_path):
    final = tmp_path / "bundle"
    with atomic_directory(final) as tmp:
        assert tmp.parent == tmp_path and tmp != final and not final.exists()
        (tmp / "one.txt").write_text("1")
    assert (final / "one.txt").read_text() == "1"
    with atomic_directory(final) as tmp:
        (tmp / "two.txt").write_text("2")
        assert (final / "one.txt").exists()  # old output intact while the new is built
    assert sorted(p.name for p in final.iterdir()) == ["two.txt"]
    assert _leftovers(tmp_path) == []


def test_atomic_directory_exception_leaves_existing_untouched(tmp_path):
    final = tmp_path / "bundle"
    final.mkdir()
    (final / "keep.txt").write_text("keep")
    with pytest.raises(RuntimeError, match="boom"):
        with atomic_directory(final) as tmp:
            (tmp / "partial.txt").write_text("x")
            raise RuntimeError("boom")
    assert sorted(p.name for p in final.iterdir()) == ["keep.txt"]
    assert _leftovers(tmp_path) == []
    with pytest.raises(RuntimeError):
        with atomic_directory(tmp_path / "new") as tmp:
            raise RuntimeError("boom")
    assert not (tmp_path / "new").exists() and _leftovers(tmp_path) == []


def test_atomic_directory_refuses_a_file_target(tmp_path):
    (tmp_path / "f").write_text("x")
    with pytest.raises(InputError, match="output directory"):
        with atomic_directory(tmp_path / "f"):
            pass


def test_atomic_files_into_keeps_other_files_and_drops_stale_owned_ones(tmp_path):
    from metamoran.io.atomic import atomic_files_into

    out = tmp_path / "out"
    out.mkdir()
    (out / "capture.json").write_text("input")  # not this writer's: kept
    (out / "result.json").write_text("old")
    (out / "figure.png").write_text("old figure")  # owned, not written again: removed
    with atomic_files_into(out, owned_names=("result.json", "figure.png"),
                           last_names=("result.json",)) as tmp:
        (tmp / "result.json").write_text("new")
        (tmp / "sub").mkdir()
        (tmp / "sub" / "extra.txt").write_text("x")
    assert (out / "capture.json").read_text() == "input"
    assert (out / "result.json").read_text() == "new"
    assert (out / "sub" / "extra.txt").read_text() == "x"
    assert not (out / "figure.png").exists()
    assert [p.name for p in tmp_path.iterdir()] == ["out"]  # no temporary folder left


def test_atomic_files_into_renames_last_names_last_in_their_order(tmp_path, monkeypatch):
    import metamoran.io.atomic as atomic

    renamed = []
    real = atomic.os.replace
    monkeypatch.setattr(atomic.os, "replace",
                        lambda src, dst: (renamed.append(Path(dst).name), real(src, dst)))
    with atomic.atomic_files_into(tmp_path / "out", last_names=("result.json", "a.json")) \
            as tmp:
        for name in ("a.json", "result.json", "z.png", "b.png"):
            (tmp / name).write_text(name)
    assert renamed == ["b.png", "z.png", "result.json", "a.json"]


def test_atomic_files_into_exception_leaves_the_folder_as_it_was(tmp_path):
    from metamoran.io.atomic import atomic_files_into

    out = tmp_path / "out"
    out.mkdir()
    (out / "result.json").write_text("old")
    with pytest.raises(RuntimeError), atomic_files_into(out, owned_names=("result.json",)) \
            as tmp:
        (tmp / "result.json").write_text("half")
        raise RuntimeError("interrupted")
    assert (out / "result.json").read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["out"]


def test_output_directory_under_a_file_is_an_input_error(tmp_path):
    from metamoran.io.atomic import check_output_directory

    (tmp_path / "afile").write_text("x")
    with pytest.raises(InputError, match="afile is a file"):
        check_output_directory(tmp_path / "afile" / "sub" / "out")
    with pytest.raises(InputError, match="found a file"):
        check_output_directory(tmp_path / "afile")
    with pytest.raises(InputError, match="afile is a file"), \
            atomic_directory(tmp_path / "afile" / "sub"):
        pass
    assert check_output_directory(".") == Path.cwd()


def test_a_refused_temporary_folder_names_the_output(tmp_path, monkeypatch):
    import tempfile

    from metamoran.io.atomic import atomic_files_into

    def refused(**kwargs):
        raise PermissionError(13, "Permission denied", str(tmp_path / ".out.x.tmp"))

    monkeypatch.setattr(tempfile, "mkdtemp", refused)
    with pytest.raises(InputError, match=r"/out: output directory \(expected a folder that "
                       r"can be created, found Permission denied\)"), \
            atomic_files_into(tmp_path / "out"):
        pass
