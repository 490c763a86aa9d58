"""Scene-evaluation stand-ins for the Dask runner tests (importable by workers)."""

from __future__ import annotations

import os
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
