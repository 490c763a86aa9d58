"""Aggregate scene records into ``results.json``, figures and ``report.md``.

:func:`summarize` turns the runner's outcomes into the results document (headline depth
and imaging errors, breakdowns per object / LOS-PLOS / range bucket, long-range static
and moving detection ranges, radar-only errors and confusion matrix, reflectivity and
orientation ratios, timing, failures). :func:`compare_with_paper` sets every headline
number beside the paper's (REFERENCE.md §2) and, where we fall short, derives why from
the data. :func:`write_report` writes all of it atomically.

Modules
-------
- ``definitions``: the paper's numbers (:data:`PAPER`), methods, range buckets, thresholds.
- ``summary``: :func:`summarize`, one helper per entry of ``results.json``.
- ``projection``: :func:`project_full_suite`.
- ``comparison``: :func:`compare_with_paper` and the reasons for shortfalls.
- ``markdown``: :func:`render_markdown`.
- ``writer``: :func:`write_report`.

References
----------
Paper Sec. 9.1-9.2 (microbenchmarks), Sec. 10.1-10.4 (results), Figs. 9-10 and 12-22.
"""

from __future__ import annotations

from .comparison import compare_with_paper
from .definitions import METHODS, PAPER, RANGE_BUCKETS_M
from .markdown import render_markdown
from .projection import project_full_suite
from .summary import summarize
from .writer import write_report

__all__ = [
    "PAPER",
    "METHODS",
    "RANGE_BUCKETS_M",
    "summarize",
    "compare_with_paper",
    "render_markdown",
    "write_report",
    "project_full_suite",
]
