"""Figures of a pipeline run, the ones a person checks first (PNG, matplotlib Agg).

* ``heatmap.png``: range-azimuth heatmap before and after clutter cancellation, with
  each object's span and chosen depth (and the naive baseline's pick).
* ``matched_filter.png``: P(d) of every ranged object with d* and the truth if known.
* ``depth_image.png``: top view (x, y) of each fused depth image against the shifted
  monocular points, the raw monocular points and the lidar.
* ``labels.png``: the camera image with each object's mask outline and depth label.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..types import Capture
from .result import PipelineResult

__all__ = ["write_figures", "FIGURE_NAMES"]

FIGURE_NAMES = ("heatmap.png", "matched_filter.png", "depth_image.png", "labels.png")
"""Every figure :func:`write_figures` may write (each only when it has content)."""


def write_figures(out_dir: str | Path, capture: Capture, result: PipelineResult) -> list[Path]:
    """Write the run's figures into ``out_dir``; returns their paths."""
    import matplotlib

    matplotlib.use("Agg")
    out_dir = Path(out_dir)
    heatmap_png, matched_filter_png, depth_image_png, labels_png = FIGURE_NAMES
    written = []
    if "heatmap_before" in result.diagnostics:
        written.append(_heatmaps(out_dir / heatmap_png, result))
    ranged = [o for o in result.objects if "matched_filter" in o.diagnostics]
    if ranged:
        written.append(_matched_filters(out_dir / matched_filter_png, capture, ranged))
    imaged = [o for o in result.objects if o.status == "ok"]
    if imaged:
        written.append(_depth_images(out_dir / depth_image_png, capture, imaged))
    if capture.image is not None and capture.segmentation is not None:
        written.append(_labels(out_dir / labels_png, capture, result))
    return written


def _heatmaps(path: Path, result: PipelineResult) -> Path:
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(12, 5), sharey=True)
    for ax, key, title in zip(axes, ("heatmap_before", "heatmap_after"),
                              ("before clutter cancellation", "after"), strict=True):
        heatmap = result.diagnostics[key]
        db = 20 * np.log10(heatmap.magnitude + 1e-12)
        azimuth_deg = np.degrees(heatmap.azimuth_rad)
        mesh = ax.pcolormesh(azimuth_deg, heatmap.range_m, db, shading="auto",
                             vmin=np.percentile(db, 50), vmax=db.max(), cmap="viridis")
        for obj in result.objects:
            if obj.azimuth_deg is None:
                continue
            lo, hi = obj.azimuth_deg
            ax.axvspan(lo, hi, color="w", alpha=0.15)
            if obj.depth_m is not None:
                ax.plot([lo, hi], [obj.depth_m] * 2, "r-", lw=2)
                ax.text(hi, obj.depth_m, f" {obj.label} {obj.depth_m:.2f} m", color="r",
                        fontsize=8)
            if obj.naive_fusion_depth_m is not None:
                ax.plot([lo, hi], [obj.naive_fusion_depth_m] * 2, "w--", lw=1)
        ax.set_title(f"range-azimuth, {title}")
        ax.set_xlabel("azimuth (deg)")
        fig.colorbar(mesh, ax=ax, label="dB")
    axes[0].set_ylabel("range (m)")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def _truth_depth(capture: Capture, object_id: int) -> float | None:
    for truth in capture.truth or ():
        if truth.id == object_id:
            return truth.depth_m
    return None


def _matched_filters(path: Path, capture: Capture, objects) -> Path:
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(objects), 1, figsize=(9, 2.6 * len(objects)), squeeze=False)
    for ax, obj in zip(axes[:, 0], objects, strict=True):
        mf = obj.diagnostics["matched_filter"]
        ax.plot(mf.depths_m, mf.power / max(mf.power.max(), 1e-30), lw=1)
        if obj.depth_m is not None:
            ax.axvline(obj.depth_m, color="r", label=f"d* {obj.depth_m:.2f} m")
        truth = _truth_depth(capture, obj.id)
        if truth is not None:
            ax.axvline(truth, color="k", ls="--", label=f"truth {truth:.2f} m")
        if obj.monocular_depth_m is not None:
            ax.axvline(obj.monocular_depth_m, color="g", ls=":", label="monocular")
        kind = "coherent" if mf.coherent else "non-coherent"
        ax.set_title(f"{obj.label} {obj.id}: P(d), {kind} ({obj.status})", fontsize=9)
        ax.set_xlabel("reference depth d (m)")
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def _depth_images(path: Path, capture: Capture, objects) -> Path:
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(objects), figsize=(5 * len(objects), 5), squeeze=False)
    for ax, obj in zip(axes[0], objects, strict=True):
        dense = obj.diagnostics.get("dense_m", np.zeros((0, 3)))
        sparse = obj.diagnostics.get("sparse_m", np.zeros((0, 3)))
        if capture.lidar_m is not None and len(dense):
            lidar = capture.lidar_m
            az = np.arctan2(lidar[:, 0], lidar[:, 1])
            lo, hi = np.radians(obj.azimuth_deg)
            near = (az >= lo) & (az <= hi) & (np.abs(np.linalg.norm(lidar, axis=1)
                                                      - obj.depth_m) < 6)
            ax.scatter(lidar[near, 0], lidar[near, 1], s=3, c="k", label="lidar")
        if len(dense):
            ax.scatter(dense[:, 0], dense[:, 1], s=2, c="tab:blue", alpha=0.4,
                       label="Metamoran (shifted contour)")
        if len(sparse):
            ax.scatter(sparse[:, 0], sparse[:, 1], s=25, c="r", marker="x",
                       label="radar peaks")
        if obj.monocular_depth_m is not None and len(dense):
            shift = obj.monocular_depth_m - obj.depth_m
            ranges = np.linalg.norm(dense, axis=1)
            mono = dense * ((ranges + shift) / ranges)[:, None]
            ax.scatter(mono[:, 0], mono[:, 1], s=2, c="tab:green", alpha=0.3,
                       label="monocular")
        ax.set_title(f"{obj.label} {obj.id}: depth image (top view)", fontsize=9)
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        if ax.get_legend_handles_labels()[0]:  # nothing to label: no empty legend
            ax.legend(fontsize=7)
        else:
            ax.text(0.5, 0.5, "no depth-image points", ha="center", va="center",
                    transform=ax.transAxes, fontsize=8)
        ax.set_aspect("equal", adjustable="datalim")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def _labels(path: Path, capture: Capture, result: PipelineResult) -> Path:
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(10, 10 * capture.image.shape[0] / capture.image.shape[1]))
    ax.imshow(capture.image)
    masks = {inst.id: inst.mask for inst in capture.segmentation.instances}
    for obj in result.objects:
        mask = masks.get(obj.id)
        if mask is None or not mask.any():
            continue
        ax.contour(mask.astype(float), levels=[0.5], colors="yellow", linewidths=1)
        rows, cols = np.nonzero(mask)
        text = (f"{obj.label}: {obj.depth_m:.2f} m" if obj.depth_m is not None
                else f"{obj.label}: {obj.status}")
        ax.text(cols.mean(), rows.min() - 5, text, color="yellow", fontsize=9, ha="center",
                bbox={"facecolor": "black", "alpha": 0.5, "pad": 1})
    ax.set_axis_off()
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path
