"""Run many independent scene evaluations on Dask distributed, resumably.

Each scene is one Dask task. A finished scene's record is written by the worker itself
to ``CACHE_DIR/<key>.json`` (atomically), where ``key`` hashes the scene's inputs and
the code version, so a run that is interrupted, or whose driver or workers crash,
resumes without redoing finished scenes. A scene that raises is recorded as failed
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

__all__ = ["SceneOutcome", "code_version", "cache_key", "run_scenes"]


@dataclass(frozen=True)
class SceneOutcome:
    """What one scene produced: its spec, ``ok`` flag, result or error, cache hit."""

    spec: dict
    ok: bool
    result: dict | None
    error: str | None
    cached: bool


def code_version() -> str:
    """SHA-256 over the package's Python sources and data files (sorted paths).

    Any change to the code or the shipped data invalidates cached scene results.
    """
    root = Path(__file__).resolve().parents[1]
    digest = hashlib.sha256()
    for path in sorted(root.rglob("*")):
        if path.suffix in {".py", ".json"} and "__pycache__" not in path.parts:
            digest.update(str(path.relative_to(root)).encode())
            digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def cache_key(spec: dict, version: str) -> str:
    """Hash of the scene's inputs (its JSON spec, keys sorted) and the code version."""
    payload = json.dumps(spec, sort_keys=True, separators=(",", ":")) + "|" + version
    return hashlib.sha256(payload.encode()).hexdigest()[:24]


def _evaluate_and_store(
    evaluate: Callable[[dict], dict], spec: dict, cache_path: str
) -> dict:
    """Worker side: evaluate one scene, persist success, return a record."""
    try:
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
        given; defaults to the machine's CPU count.
    scheduler : str, optional
        Address of an existing Dask scheduler (``tcp://host:port``).
    progress : bool
        Show a progress bar of scenes done on stderr.
    version : str, optional
        Code version in the cache key (default :func:`code_version`).

    Returns
    -------
    list of SceneOutcome
        In the order of ``specs``.
    """
    from dask.distributed import Client, LocalCluster, as_completed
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
        if scheduler:
            client, cluster = Client(scheduler), None
        else:
            n = workers or os.cpu_count() or 1
            cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                   dashboard_address=":0")
            client = Client(cluster)
        try:
            futures = {
                client.submit(_evaluate_and_store, evaluate, spec, str(path), pure=False): i
                for i, spec, path in pending
            }
            for future in as_completed(futures):
                i = futures[future]
                try:
                    record = future.result()
                except Exception as exc:  # worker died, etc.
                    record = {"ok": False, "result": None, "error": f"{type(exc).__name__}: {exc}"}
                outcomes[i] = SceneOutcome(specs[i], record["ok"], record["result"],
                                           record["error"], cached=False)
                bar.update(1)
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
    bar.close()
    return [o for o in outcomes if o is not None]


def _read_record(path: Path) -> dict | None:
    """A cached successful record, or None when absent or unreadable (then recompute)."""
    try:
        record = json.loads(path.read_text())
    except (FileNotFoundError, json.JSONDecodeError, UnicodeDecodeError):
        return None
    return record if isinstance(record, dict) and record.get("ok") else None
