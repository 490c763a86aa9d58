"""Scene-evaluation stand-ins for the Dask runner tests (importable by workers)."""

from __future__ import annotations

import os
import signal
import time
from pathlib import Path


def counting_evaluate(spec: dict) -> dict:
    """Record one call per spec in ``spec["marker_dir"]``, sleep, return a result."""
    marker = Path(spec["marker_dir"]) / f"{spec['index']}.{os.getpid()}.{time.time_ns()}"
    marker.write_text("called")
    time.sleep(spec.get("sleep_s", 0.0))
    if spec.get("fail"):
        raise RuntimeError(f"scene {spec['index']} failed on purpose")
    return {"value": spec["index"] * 2}


def thread_settings(spec: dict) -> dict:
    """The BLAS/OpenMP thread settings a worker runs a scene with."""
    try:
        from threadpoolctl import threadpool_info

        pools = [pool["num_threads"] for pool in threadpool_info()]
    except ImportError:
        pools = []
    return {"env": {k: os.environ.get(k) for k in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS",
                                                   "MKL_NUM_THREADS")},
            "malloc_trim_threshold": os.environ.get("MALLOC_TRIM_THRESHOLD_"),
            "pool_threads": pools, "index": spec["index"],
            "sigint": signal.getsignal(signal.SIGINT) == signal.SIG_IGN}


def dying_evaluate(spec: dict) -> dict:
    """:func:`counting_evaluate`, except that a spec with ``"die"`` ends its worker
    process the way the out-of-memory killer does: at once, with no Python cleanup."""
    if spec.get("die"):
        marker = Path(spec["marker_dir"]) / f"{spec['index']}.{os.getpid()}.{time.time_ns()}"
        marker.write_text("called")
        os._exit(137)
    return counting_evaluate(spec)
