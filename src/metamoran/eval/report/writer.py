""":func:`write_report`: ``results.json``, ``figures/*.png`` and ``report.md``, each written
atomically.
"""

from __future__ import annotations

from os import PathLike
from pathlib import Path

from .markdown import render_markdown


def write_report(doc: dict, out_dir: str | PathLike, *, figures: bool = True) -> dict:
    """Write ``results.json``, ``figures/*.png`` and ``report.md`` atomically.

    Returns
    -------
    dict
        ``{"results": path, "report": path, "figures": [paths]}``.
    """
    from ...io.atomic import atomic_write_json, atomic_write_text

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    if figures:
        from ..figures import write_figures

        paths = write_figures(doc, out / "figures")
    results = atomic_write_json(out / "results.json", doc)
    report = atomic_write_text(out / "report.md", render_markdown(doc, paths))
    return {"results": Path(results), "report": Path(report), "figures": paths}
