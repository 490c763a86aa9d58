"""Run many independent scene evaluations on Dask distributed, resumably.

Each scene is one Dask task. A finished scene's record is written by the worker itself
to ``CACHE_DIR/<key>.json`` (atomically), where ``key`` hashes the scene's inputs and
the version of the code and data its result depends on (:func:`code_version`), so a
run that is interrupted, or whose driver or workers crash, resumes without redoing
finished scenes. A scene that raises is recorded as failed
(and retried on the next run); it never stops the others.
"""

from __future__ import annotations

import hashlib
import json
import os
import traceback
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

from ..io.atomic import atomic_write_json
from ..io.run_record import files_digest
from ..parallel import dask_client, finished_in_turn, single_threaded_blas, task_failure

__all__ = ["SceneOutcome", "code_version", "scene_dependencies", "cache_key", "run_scenes",
           "SCENE_ENTRY_MODULES", "DATA_FOLDERS"]


@dataclass(frozen=True)
class SceneOutcome:
    """What one scene produced: its spec, ``ok`` flag, result or error, cache hit."""

    spec: dict
    ok: bool
    result: dict | None
    error: str | None
    cached: bool


SCENE_ENTRY_MODULES = ("metamoran.eval.scene", "metamoran.eval.runner")
"""Where a scene result's code starts: the scene evaluation and the record it is
stored in. :func:`code_version` follows their imports."""

DATA_FOLDERS = ("data", "schemas")
"""Package folders of files read at run time (fitted tables, JSON schemas); every file
in them is part of :func:`code_version`."""


def code_version(
    entry_modules: Sequence[str] = SCENE_ENTRY_MODULES, *, root: Path | None = None
) -> str:
    """SHA-256 over the sources and data files a scene's result depends on.

    Parameters
    ----------
    entry_modules : sequence of str
        Dotted module names whose import closure is hashed (default: the scene
        evaluation, :data:`SCENE_ENTRY_MODULES`).
    root : Path, optional
        The package folder (default: this installed ``metamoran``).

    Returns
    -------
    str
        16 hex digits over the relative path and bytes of every file of
        :func:`scene_dependencies`, sorted.

    Notes
    -----
    The closure is found statically (:func:`scene_dependencies`): every ``import`` and
    ``from ... import`` of a ``metamoran`` module anywhere in a module (lazy imports
    inside functions included), every string literal naming one (modules loaded with
    ``importlib.import_module``), and the parent packages' ``__init__.py``. For a
    simulated scene this is the simulator, radar, fusion, io, eval (scene, metrics)
    and the shared ``types``/``constants``/``errors``, plus :data:`DATA_FOLDERS`;
    an edit to the CLI, the report or figures, the calibration tools or a real vision
    model that the scene code does not import leaves cached scenes valid.
    """
    root = Path(__file__).resolve().parents[1] if root is None else Path(root)
    return files_digest(scene_dependencies(entry_modules, root=root), root=root)


def scene_dependencies(
    entry_modules: Sequence[str] = SCENE_ENTRY_MODULES, *, root: Path | None = None
) -> list[Path]:
    """The package files :func:`code_version` hashes, sorted (see its Notes)."""
    root = Path(__file__).resolve().parents[1] if root is None else Path(root)
    seen: set[Path] = set()
    todo = [_module_file(root, name) for name in entry_modules]
    if any(path is None for path in todo):
        raise ValueError(f"not a metamoran module in {list(entry_modules)}")
    while todo:
        path = todo.pop()
        if path in seen:
            continue
        seen.add(path)
        for name in _imported_modules(path, root):
            found = _module_file(root, name)
            if found is not None and found not in seen:
                todo.append(found)
    for folder in DATA_FOLDERS:
        seen.update(p for p in (root / folder).rglob("*") if p.is_file()
                    and "__pycache__" not in p.parts)
    return sorted(seen)


def _module_file(root: Path, dotted: str) -> Path | None:
    """The file of module ``metamoran.<...>`` (a package's ``__init__.py``), or None."""
    parts = dotted.split(".")
    if parts[0] != root.name:
        return None
    base = root.joinpath(*parts[1:])
    if (base / "__init__.py").is_file():
        return base / "__init__.py"
    module = base.with_suffix(".py")
    return module if module.is_file() else None


def _imported_modules(path: Path, root: Path) -> set[str]:
    """Dotted names of the metamoran modules ``path`` imports or names, and the
    packages above it and them."""
    import ast

    relative = path.relative_to(root.parent).with_suffix("")
    package = list(relative.parts[:-1])  # what "." means here (for __init__: itself)
    names: set[str] = set()
    for node in ast.walk(ast.parse(path.read_bytes(), filename=str(path))):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[:len(package) - node.level + 1]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module or ""
            names.add(module)
            names.update(f"{module}.{alias.name}" for alias in node.names)  # submodules
        elif isinstance(node, ast.Constant) and isinstance(node.value, str):
            if node.value.startswith(root.name + ".") and node.value.count(" ") == 0:
                names.add(node.value)
    names.update(".".join(relative.parts[:k]) for k in range(1, len(relative.parts)))
    closed = set()
    for name in names:
        parts = name.split(".")
        closed.update(".".join(parts[:k]) for k in range(1, len(parts) + 1))
    return {n for n in closed if n.split(".")[0] == root.name}


def cache_key(spec: dict, version: str) -> str:
    """Hash of the scene's inputs (its JSON spec, keys sorted) and the code version."""
    payload = json.dumps(spec, sort_keys=True, separators=(",", ":")) + "|" + version
    return hashlib.sha256(payload.encode()).hexdigest()[:24]


def _evaluate_and_store(
    evaluate: Callable[[dict], dict], spec: dict, cache_path: str
) -> dict:
    """Worker side: evaluate one scene (BLAS single-threaded), persist success, return
    a record."""
    try:
        with single_threaded_blas():
            result = evaluate(spec)
    except Exception as exc:  # a failed scene is data for the report, not fatal
        detail = "".join(traceback.format_exception_only(type(exc), exc)).strip()
        return {"spec": spec, "ok": False, "result": None, "error": detail}
    record = {"spec": spec, "ok": True, "result": result, "error": None}
    atomic_write_json(cache_path, record)
    return record


def run_scenes(
    specs: Sequence[dict],
    evaluate: Callable[[dict], dict],
    cache_dir: str | os.PathLike,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: bool = True,
    version: str | None = None,
    warm_up_spec: dict | None = None,
) -> list[SceneOutcome]:
    """Evaluate every scene spec on Dask, reusing cached results.

    Parameters
    ----------
    specs : sequence of dict
        JSON-serialisable scene descriptions (the cache key hashes them).
    evaluate : callable
        ``evaluate(spec) -> dict`` (JSON-serialisable); must be importable or
        picklable by the workers.
    cache_dir : path-like
        Folder of per-scene result records.
    workers : int, optional
        Worker processes of the ``LocalCluster`` started when ``scheduler`` is not
        given (one thread and one BLAS thread each,
        :data:`metamoran.parallel.WORKER_THREAD_ENV`);
        defaults to the machine's CPU count.
    scheduler : str, optional
        Address of an existing Dask scheduler (``tcp://host:port``).
    progress : bool
        Show a progress bar of scenes done on stderr.
    version : str, optional
        Code version in the cache key (default :func:`code_version`: the sources and
        data the scene code imports, so unrelated edits keep the cache).
    warm_up_spec : dict, optional
        A scene every worker evaluates once, neither stored nor returned, before the
        scenes of ``specs``: their per-scene timings then leave out each worker's
        imports and first-call costs (what a benchmark projecting the whole suite from
        a few scenes wants; the suite pays them once per worker).

    Returns
    -------
    list of SceneOutcome
        In the order of ``specs``.
    """
    from tqdm import tqdm

    cache = Path(cache_dir)
    cache.mkdir(parents=True, exist_ok=True)
    version = version or code_version()
    outcomes: list[SceneOutcome | None] = [None] * len(specs)
    pending = []
    for i, spec in enumerate(specs):
        path = cache / f"{cache_key(spec, version)}.json"
        record = _read_record(path)
        if record is not None:
            outcomes[i] = SceneOutcome(spec, True, record["result"], None, cached=True)
        else:
            pending.append((i, spec, path))

    bar = tqdm(total=len(specs), initial=len(specs) - len(pending), desc="scenes",
               unit="scene", disable=not progress)
    if pending:
        n_workers = workers or os.cpu_count() or 1
        with dask_client(workers=n_workers, scheduler=scheduler) as client:
            if warm_up_spec is not None:
                client.run(evaluate, warm_up_spec)
            calls = ((i, (evaluate, spec, str(path))) for i, spec, path in pending)
            for i, record, error in finished_in_turn(
                    client, _evaluate_and_store, calls,
                    in_flight=None if scheduler else n_workers):
                if error is not None:  # its worker died (KilledWorker), etc.
                    record = {"ok": False, "result": None, "error": task_failure(error)}
                outcomes[i] = SceneOutcome(specs[i], record["ok"], record["result"],
                                           record["error"], cached=False)
                bar.update(1)
    bar.close()
    return [o for o in outcomes if o is not None]


def _read_record(path: Path) -> dict | None:
    """A cached successful record, or None when absent or unreadable (then recompute)."""
    try:
        record = json.loads(path.read_text())
    except (FileNotFoundError, json.JSONDecodeError, UnicodeDecodeError):
        return None
    return record if isinstance(record, dict) and record.get("ok") else None
