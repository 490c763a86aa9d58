"""Figures of the evaluation, mirroring the paper's (matplotlib, Agg backend).

Bars of the median error with +-1 standard deviation per object, LOS/PLOS and range
bucket (paper Figs. 12-14 and 17-19), CDFs of depth and imaging error (Figs. 20, 21), the
long-range static depth error and the moving objects' SNR and range error against
range (Figs. 15, 16), reflectivity against range and orientation (Figs. 9, 10), and the radar-only
confusion matrix (Fig. 22).
"""

from __future__ import annotations

import io
from os import PathLike
from pathlib import Path

import numpy as np

from .report.definitions import METHOD_TITLES, METHODS

__all__ = ["write_figures"]

_COLOURS = {"metamoran": "tab:blue", "naive_fusion": "tab:orange", "monocular": "tab:green"}
_LABEL_COLOURS = {"car": "tab:blue", "person": "tab:red", "stop sign": "tab:purple"}


def write_figures(doc: dict, out_dir: str | PathLike) -> list[Path]:
    """Draw every figure that ``doc`` (``results.json``) has data for; PNGs, atomic.

    Returns
    -------
    list of Path
        The figures written, in report order.
    """
    import matplotlib

    matplotlib.use("Agg")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for name, draw in _FIGURES:
        fig = draw(doc)
        if fig is not None:
            written.append(_save(fig, out / f"{name}.png"))
    return written


def _save(fig, path: Path) -> Path:
    import matplotlib.pyplot as plt

    from ..io.atomic import atomic_write_bytes

    buffer = io.BytesIO()
    fig.tight_layout()
    fig.savefig(buffer, format="png", dpi=110)
    plt.close(fig)
    return Path(atomic_write_bytes(path, buffer.getvalue()))


def _bars(doc: dict, key: str, group: str, title: str):
    import matplotlib.pyplot as plt

    groups = doc["breakdowns"][key][group]
    if not groups:
        return None
    names = list(groups)
    fig, ax = plt.subplots(figsize=(6, 3.6))
    width = 0.8 / len(METHODS)
    for k, method in enumerate(METHODS):
        med = [groups[g][method]["median"] for g in names]
        std = [groups[g][method]["std"] for g in names]
        x = np.arange(len(names)) + (k - 1) * width
        ax.bar(x, [np.nan if m is None else m for m in med], width,
               yerr=[0 if s is None else s for s in std], capsize=3,
               color=_COLOURS[method], label=METHOD_TITLES[method])
    ax.set_xticks(np.arange(len(names)))
    ax.set_xticklabels([f"{g}\n(n={groups[g]['metamoran']['n']})" for g in names])
    ax.set_ylabel(f"median {title} (m), +-1 std")
    ax.set_ylim(bottom=0)
    ax.legend(fontsize=8)
    ax.set_title(f"{title} by {group[3:]}")
    return fig


def _cdf(doc: dict, key: str, title: str):
    import matplotlib.pyplot as plt

    samples = [s for s in doc["samples"] if s["scenario"] != "long-range-static"]
    if not samples:
        return None
    fig, ax = plt.subplots(figsize=(5, 3.6))
    for method in METHODS:
        values = np.sort([abs(s[key][method]) for s in samples
                          if s[key].get(method) is not None])
        if values.size:
            ax.step(values, np.arange(1, values.size + 1) / values.size, where="post",
                    color=_COLOURS[method], label=f"{METHOD_TITLES[method]} (n={values.size})")
    ax.set_xscale("symlog", linthresh=0.1)
    ax.set_xlabel(f"{title} (m)")
    ax.set_ylabel("CDF")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return fig


def _long_range_static(doc: dict):
    import matplotlib.pyplot as plt

    points = doc["long_range_static"]["points"]
    if not points:
        return None
    fig, ax = plt.subplots(figsize=(5, 3.6))
    for detected, marker in ((True, "o"), (False, "x")):
        sel = [p for p in points if p["detected"] == detected]
        ax.scatter([p["truth_depth_m"] for p in sel],
                   [abs(p["depth_error_m"]) if p["depth_error_m"] is not None else np.nan
                    for p in sel], marker=marker,
                   label="detected" if detected else "missed / off")
    ax.set_xlabel("true depth (m)")
    ax.set_ylabel("Metamoran |depth error| (m)")
    ax.set_title("static cars beyond 60 m")
    ax.legend(fontsize=8)
    return fig


def _moving(doc: dict):
    import matplotlib.pyplot as plt

    by_label = doc["moving"]["by_label"]
    if not by_label:
        return None
    fig, (ax_snr, ax_err) = plt.subplots(1, 2, figsize=(9, 3.6))
    for label, entry in by_label.items():
        hits = [p for p in entry["points"] if p["detected"]]
        misses = [p for p in entry["points"] if not p["detected"]]
        colour = _LABEL_COLOURS.get(label)
        ax_snr.scatter([p["truth_depth_m"] for p in hits], [p["snr_db"] for p in hits],
                       color=colour, label=label, s=14)
        ax_snr.scatter([p["truth_depth_m"] for p in misses], [0.0] * len(misses), color=colour,
                       marker="x", s=14)
        ax_err.scatter([p["truth_depth_m"] for p in hits],
                       [abs(p["range_error_m"]) for p in hits], color=colour, label=label, s=14)
    ax_snr.set_xlabel("true range (m)")
    ax_snr.set_ylabel("SNR (dB); x = not detected")
    ax_err.set_xlabel("true range (m)")
    ax_err.set_ylabel("|range error| (m)")
    ax_snr.legend(fontsize=8)
    ax_snr.set_title("moving objects (Doppler)")
    return fig


def _reflectivity(doc: dict):
    import matplotlib.pyplot as plt

    by_label = doc["reflectivity"]["by_label"]
    if not by_label:
        return None
    fig, ax = plt.subplots(figsize=(5, 3.6))
    for label, entry in by_label.items():
        table = entry["by_distance_m"]
        d = [float(k) for k in table]
        ax.errorbar(d, [table[k]["median_peak"] for k in table],
                    yerr=[table[k]["std_peak"] for k in table], marker="o", capsize=3,
                    color=_LABEL_COLOURS.get(label), label=label)
    ax.set_yscale("log")
    ax.set_xlabel("distance (m)")
    ax.set_ylabel("beamformed peak (IF amplitude)")
    ax.set_title("reflectivity vs range (LOS)")
    ax.legend(fontsize=8)
    return fig


def _orientation(doc: dict):
    import matplotlib.pyplot as plt

    by_label = doc["orientation"]["by_label"]
    if not by_label:
        return None
    fig, ax = plt.subplots(figsize=(5, 3.6))
    for label, entry in by_label.items():
        ax.plot(entry["yaw_deg"], entry["peak"], marker="o", color=_LABEL_COLOURS.get(label),
                label=label)
    ax.set_yscale("log")
    ax.set_xlabel("yaw (deg)")
    ax.set_ylabel("beamformed peak (IF amplitude)")
    ax.set_title("orientation at 4 m")
    ax.legend(fontsize=8)
    return fig


def _radar_only(doc: dict):
    import matplotlib.pyplot as plt

    ro = doc["radar_only"]
    if not ro["n"]:
        return None
    matrix = np.asarray(ro["confusion"]["matrix"])
    fig, ax = plt.subplots(figsize=(4.5, 3.2))
    ax.imshow(matrix, cmap="Blues")
    for (i, j), v in np.ndenumerate(matrix):
        ax.text(j, i, str(v), ha="center", va="center")
    ax.set_xticks(range(matrix.shape[1]))
    ax.set_xticklabels(ro["confusion"]["predicted"])
    ax.set_yticks(range(matrix.shape[0]))
    ax.set_yticklabels(ro["confusion"]["true"])
    ax.set_xlabel("predicted")
    ax.set_ylabel("true")
    ax.set_title("radar-only classification")
    return fig


_FIGURES = (
    ("depth_by_object", lambda d: _bars(d, "depth_error_m", "by_label", "depth error")),
    ("depth_by_los", lambda d: _bars(d, "depth_error_m", "by_los", "depth error")),
    ("depth_by_range", lambda d: _bars(d, "depth_error_m", "by_range", "depth error")),
    ("depth_cdf", lambda d: _cdf(d, "depth_error_m", "depth error")),
    ("imaging_by_object", lambda d: _bars(d, "imaging_error_m", "by_label", "imaging error")),
    ("imaging_by_los", lambda d: _bars(d, "imaging_error_m", "by_los", "imaging error")),
    ("imaging_by_range", lambda d: _bars(d, "imaging_error_m", "by_range", "imaging error")),
    ("imaging_cdf", lambda d: _cdf(d, "imaging_error_m", "imaging error")),
    ("long_range_static", _long_range_static),
    ("moving_long_range", _moving),
    ("reflectivity_vs_range", _reflectivity),
    ("orientation", _orientation),
    ("radar_only_confusion", _radar_only),
)
