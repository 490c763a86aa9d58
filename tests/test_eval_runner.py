import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest
from distributed.scheduler import KilledWorker

from metamoran.eval.metrics import error_summary, modified_hausdorff_m
from metamoran.eval.runner import cache_key, run_scenes
from metamoran.parallel import finished_in_turn, task_failure

HERE = Path(__file__).resolve().parent


def _brute_force_modified_hausdorff(a, b):
    d = np.linalg.norm(a[:, None, :] - b[None, :, :], axis=-1)
    return min(np.median(d.min(axis=1)), np.median(d.min(axis=0)))


def test_modified_hausdorff_matches_literal_definition():
    rng = np.random.default_rng(0)
    a, b = rng.normal(size=(40, 3)), rng.normal(size=(25, 3)) + [0.5, 0, 0]
    assert modified_hausdorff_m(a, b) == pytest.approx(_brute_force_modified_hausdorff(a, b))


def test_modified_hausdorff_of_shifted_plane_is_the_shift():
    grid = np.stack(np.meshgrid(np.linspace(0, 1, 11), np.linspace(0, 1, 11)), -1).reshape(-1, 2)
    plane = np.column_stack([grid[:, 0], np.full(len(grid), 10.0), grid[:, 1]])
    shifted = plane + [0.0, 0.3, 0.0]
    assert modified_hausdorff_m(plane, shifted) == pytest.approx(0.3)
    assert np.isnan(modified_hausdorff_m(plane, np.empty((0, 3))))


def test_error_summary_ignores_missing_and_uses_absolute_errors():
    summary = error_summary([0.1, -0.3, None, float("nan"), 2.0])
    assert summary["n"] == 3
    assert summary["median"] == pytest.approx(0.3)
    assert summary["mean"] == pytest.approx(0.8)
    assert error_summary([])["n"] == 0


def _specs(marker_dir, n, **extra):
    return [{"index": i, "marker_dir": str(marker_dir), **extra} for i in range(n)]


def _calls(marker_dir):
    counts = {}
    for path in Path(marker_dir).iterdir():
        index = int(path.name.split(".")[0])
        counts[index] = counts.get(index, 0) + 1
    return counts


def test_run_scenes_on_local_cluster_records_failures_and_caches(tmp_path):
    sys.path.insert(0, str(HERE))
    from eval_support.tasks import counting_evaluate

    markers = tmp_path / "markers"
    markers.mkdir()
    specs = _specs(markers, 4)
    specs[2]["fail"] = True
    outcomes = run_scenes(specs, counting_evaluate, tmp_path / "cache", workers=2,
                          progress=False, version="v1")
    assert [o.ok for o in outcomes] == [True, True, False, True]
    assert outcomes[1].result == {"value": 2}
    assert "failed on purpose" in outcomes[2].error
    again = run_scenes(specs, counting_evaluate, tmp_path / "cache", workers=2,
                       progress=False, version="v1")
    assert [o.cached for o in again] == [True, True, False, True]
    calls = _calls(markers)
    assert calls == {0: 1, 1: 1, 2: 2, 3: 1}  # only the failed scene ran again
    assert cache_key(specs[0], "v1") != cache_key(specs[0], "v2")


def test_a_scene_that_kills_its_worker_fails_alone_once_and_quietly(tmp_path, capfd):
    sys.path.insert(0, str(HERE))
    from eval_support.tasks import dying_evaluate

    markers = tmp_path / "markers"
    markers.mkdir()
    specs = _specs(markers, 4, sleep_s=0.2)
    specs[1]["die"] = True
    outcomes = run_scenes(specs, dying_evaluate, tmp_path / "cache", workers=2,
                          progress=False, version="v1")
    assert [o.ok for o in outcomes] == [True, False, True, True]
    assert outcomes[1].error == task_failure(KilledWorker("t", None, 0))
    assert "out-of-memory" in outcomes[1].error
    assert _calls(markers) == {0: 1, 1: 1, 2: 1, 3: 1}  # not retried, none run again
    # no log line or traceback of the dead or the restarted worker, or of the close
    assert capfd.readouterr().err == ""


def test_finished_in_turn_rejects_no_task_in_flight():
    with pytest.raises(ValueError, match="in_flight must be at least 1, got 0"):
        next(finished_in_turn(None, print, [("a", ())], in_flight=0))


def test_run_resumes_after_the_driver_is_killed(tmp_path):
    markers = tmp_path / "markers"
    markers.mkdir()
    cache = tmp_path / "cache"
    script = textwrap.dedent(f"""
        import sys
        sys.path.insert(0, {str(HERE)!r})
        from eval_support.tasks import counting_evaluate
        from metamoran.eval.runner import run_scenes
        specs = [{{"index": i, "marker_dir": {str(markers)!r}, "sleep_s": 0.4}}
                 for i in range(8)]
        run_scenes(specs, counting_evaluate, {str(cache)!r}, workers=1, progress=False,
                   version="v1")
    """)
    proc = subprocess.Popen([sys.executable, "-c", script])
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and len(list(cache.glob("*.json"))) < 2:
        time.sleep(0.05)
    proc.kill()  # a crash of the whole run, mid-suite
    proc.wait()
    done_before = len(list(cache.glob("*.json")))
    assert 2 <= done_before < 8

    sys.path.insert(0, str(HERE))
    from eval_support.tasks import counting_evaluate

    specs = _specs(markers, 8, sleep_s=0.4)
    outcomes = run_scenes(specs, counting_evaluate, cache, workers=2, progress=False,
                          version="v1")
    assert all(o.ok for o in outcomes)
    assert sum(o.cached for o in outcomes) >= done_before
    assert [o.result["value"] for o in outcomes] == [2 * i for i in range(8)]


def test_workers_run_scenes_with_one_blas_thread_and_glibc_malloc_defaults(
        tmp_path, monkeypatch):
    sys.path.insert(0, str(HERE))
    from eval_support.tasks import thread_settings

    monkeypatch.delenv("MALLOC_TRIM_THRESHOLD_", raising=False)
    before = signal.getsignal(signal.SIGINT)  # SIG_IGN already when run in the background
    outcomes = run_scenes([{"index": 0}, {"index": 1}], thread_settings, tmp_path / "cache",
                          workers=2, progress=False, version="threads")
    for outcome in outcomes:
        assert outcome.ok, outcome.error
        assert set(outcome.result["env"].values()) == {"1"}
        assert all(n == 1 for n in outcome.result["pool_threads"])
        # Dask's nanny would set 65536, which costs a page fault per fresh temporary page
        assert outcome.result["malloc_trim_threshold"] is None
        # Ctrl-C reaches the parent only (a traceback per worker otherwise)
        assert outcome.result["sigint"] is True
    assert signal.getsignal(signal.SIGINT) == before  # restored


def _fake_package(root: Path) -> Path:
    package = root / "metamoran"
    files = {
        "__init__.py": "",
        "types.py": "X = 1\n",
        "eval/__init__.py": "",
        "eval/scene.py": ("from ..sim import signal\n"
                          "def evaluate(spec):\n"
                          "    from ..fusion.pipeline import run\n"
                          "    return run(spec)\n"),
        "eval/report.py": "from .scene import evaluate\n",
        "sim/__init__.py": "",
        "sim/signal.py": "import numpy as np\nfrom metamoran.types import X\n",
        "fusion/__init__.py": "",
        "fusion/pipeline.py": ("import importlib\n"
                               "def run(spec):\n"
                               "    return importlib.import_module('metamoran.fusion.extra')\n"),
        "fusion/extra.py": "Y = 2\n",
        "cli/__init__.py": "",
        "cli/main.py": "from ..eval.report import evaluate\n",
        "data/table.json": "{}\n",
        "schemas/capture.json": "{}\n",
    }
    for name, text in files.items():
        path = package / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    return package


def test_code_version_hashes_only_what_the_scene_code_imports(tmp_path):
    from metamoran.eval.runner import code_version, scene_dependencies

    package = _fake_package(tmp_path)
    entry = ("metamoran.eval.scene",)
    found = {str(p.relative_to(package)) for p in scene_dependencies(entry, root=package)}
    assert found == {"__init__.py", "types.py", "eval/__init__.py", "eval/scene.py",
                     "sim/__init__.py", "sim/signal.py", "fusion/__init__.py",
                     "fusion/pipeline.py", "fusion/extra.py", "data/table.json",
                     "schemas/capture.json"}
    before = code_version(entry, root=package)
    (package / "cli" / "main.py").write_text("# an unrelated edit\n")
    (package / "eval" / "report.py").write_text("# the report is not a scene input\n")
    assert code_version(entry, root=package) == before
    for name in ("fusion/extra.py", "data/table.json", "sim/signal.py"):
        path = package / name
        original = path.read_text()
        path.write_text(original + "\n# changed\n")
        assert code_version(entry, root=package) != before, name
        path.write_text(original)
    assert code_version(entry, root=package) == before


def test_the_real_scene_dependencies_cover_the_evaluation_path_only():
    from metamoran.eval.runner import scene_dependencies

    relative = {p.as_posix().rsplit("/metamoran/", 1)[1] for p in scene_dependencies()}
    for needed in ("sim/radar_signal/__init__.py", "sim/radar_signal/moving.py",
                   "sim/radar_signal/tones.py", "sim/bundle.py", "sim/camera.py",
                   "sim/scenarios.py", "fusion/pipeline/__init__.py",
                   "fusion/pipeline/ranging.py", "fusion/moving/__init__.py",
                   "fusion/radar_only/__init__.py", "fusion/radar_only/detect.py",
                   "fusion/radar_only/hook.py", "io/mmwcas/__init__.py", "io/mmwcas/reader.py",
                   "radar/processing.py",
                   "eval/scene.py", "eval/metrics.py", "eval/runner.py", "types.py",
                   "data/weak_reflection_bounds.json", "data/mono_depth_error_model.json",
                   "fusion/moving/detect.py", "sim/objects/__init__.py", "sim/objects/person.py",
                   "sim/scatterers/__init__.py", "sim/scatterers/ground.py",
                   "fusion/clutter/__init__.py", "fusion/clutter/cancel.py",
                   "radar/config/__init__.py", "radar/config/studio_json.py"):
        assert needed in relative, needed
    for unrelated in ("cli/eval.py", "cli/main.py", "eval/report/__init__.py",
                      "eval/report/summary.py", "eval/figures.py", "demo.py",
                      "fusion/moving/figures.py"):
        assert unrelated not in relative, unrelated
