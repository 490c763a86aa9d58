"""Suite numbers of the pipeline: depth and imaging errors against truth and lidar.

``python -m metamoran.fusion.suite --scenarios depth-los,depth-plos --n 8 --work DIR``
simulates (or reuses) captures with :func:`metamoran.sim.bundle.simulate_capture`, runs
:func:`metamoran.fusion.pipeline.run_pipeline` on the objects of ``truth.json`` and
prints one JSON line per object and the summary (medians, ratios to the baselines).
:func:`evaluate_capture` works on any capture with ``truth.json`` (and ``lidar.npy``
for the imaging error), simulated or not.

References
----------
Paper Sec. 10.1 (evaluation protocol: depth error at the same point for all methods,
imaging error as the modified Hausdorff distance to the lidar, Sec. 10.3).
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

from ..types import Capture
from .heatmap import range_azimuth_heatmap
from .imaging import modified_hausdorff_m
from .pipeline import PipelineOptions, run_pipeline
from .template import elevation_zero_channels, static_channel_data

__all__ = ["evaluate_capture", "summarize", "object_lidar_points", "peak_strength_samples"]


def object_lidar_points(capture: Capture, object_id: int) -> np.ndarray:
    """Lidar points (radar frame) that project into the object's mask."""
    if capture.lidar_m is None or capture.camera is None or capture.segmentation is None:
        return np.zeros((0, 3))
    import cv2

    mask = next((i.mask for i in capture.segmentation.instances if i.id == object_id), None)
    if mask is None:
        return np.zeros((0, 3))
    lidar = np.asarray(capture.lidar_m, dtype=np.float64)
    cam = capture.extrinsics.radar_to_camera(lidar)
    front = cam[:, 2] > 0.1
    pixels, _ = cv2.projectPoints(cam[front], np.zeros(3), np.zeros(3),
                                  np.asarray(capture.camera.K, float),
                                  np.asarray(capture.camera.dist, float))
    uv = np.rint(pixels.reshape(-1, 2)).astype(int)
    h, w = mask.shape
    inside = (uv[:, 0] >= 0) & (uv[:, 0] < w) & (uv[:, 1] >= 0) & (uv[:, 1] < h)
    hit = np.zeros(len(uv), bool)
    hit[inside] = mask[uv[inside, 1], uv[inside, 0]]
    return lidar[front][hit]


def evaluate_capture(capture: Capture, *, options: PipelineOptions | None = None) -> list[dict]:
    """Run the pipeline on the truth objects of ``capture`` and score every method."""
    if not capture.truth:
        return []
    options = options or PipelineOptions()
    options = replace(options, object_ids=tuple(t.id for t in capture.truth))
    result = run_pipeline(capture, options=options)
    rows = []
    # radar-only mode (no object of interest segmented) numbers its own detections:
    # their ids are not instance ids, so they are not matched to the truth objects
    fused = result.objects if result.mode == "fusion" else []
    for obj in fused:
        truth = next((t for t in capture.truth if t.id == obj.id), None)
        if truth is None:
            continue
        lidar = object_lidar_points(capture, obj.id)
        row = {
            "capture": str(capture.root), "id": obj.id, "label": obj.label,
            "truth_m": truth.depth_m, "los": truth.los, "status": obj.status,
            "depth_m": obj.depth_m, "naive_m": obj.naive_fusion_depth_m,
            "mono_m": obj.monocular_depth_m, "notes": obj.notes,
            "time_s": result.timing_s.get("total"), "coherent": options.coherent,
        }
        for key, name in (("depth_m", "error_m"), ("naive_m", "naive_error_m"),
                          ("mono_m", "mono_error_m")):
            row[name] = None if row[key] is None else abs(row[key] - truth.depth_m)
        row["imaging_error_m"] = None
        if obj.status == "ok" and len(lidar) and len(obj.points_m):
            row["imaging_error_m"] = modified_hausdorff_m(obj.points_m, lidar)
            row["naive_imaging_error_m"] = _naive_imaging_error(obj, lidar)
        rows.append(row)
    ranged = {row["id"] for row in rows}
    for truth in capture.truth:
        if truth.id not in ranged:  # no camera instance: every method fails
            rows.append({
                "capture": str(capture.root), "id": truth.id, "label": truth.label,
                "truth_m": truth.depth_m, "los": truth.los, "status": "not_segmented",
                "depth_m": None, "naive_m": None, "mono_m": None, "error_m": None,
                "naive_error_m": None, "mono_error_m": None, "imaging_error_m": None,
                "notes": ["object of interest has no segmentation instance"],
                "time_s": result.timing_s.get("total"),
            })
    return rows


def _naive_imaging_error(obj, lidar: np.ndarray) -> float | None:
    """Imaging error of the shifted-contour points placed at the naive depth instead."""
    dense = obj.diagnostics.get("dense_m")
    if dense is None or not len(dense) or obj.naive_fusion_depth_m is None:
        return None
    ranges = np.linalg.norm(dense, axis=1)
    moved = dense * ((ranges + obj.naive_fusion_depth_m - obj.depth_m) / ranges)[:, None]
    return modified_hausdorff_m(moved, lidar)


def summarize(rows: list[dict]) -> dict:
    """Medians and means of every method's errors; objects not ranged count as failures
    (their error is the truth depth itself, as if depth 0 were reported)."""

    def errors(key: str) -> np.ndarray:
        return np.array([r[key] if r[key] is not None else r["truth_m"] for r in rows])

    out = {"n_objects": len(rows), "n_ok": sum(r["status"] == "ok" for r in rows)}
    for key in ("error_m", "naive_error_m", "mono_error_m"):
        values = errors(key)
        out[f"median_{key}"] = float(np.median(values)) if len(values) else None
        out[f"mean_{key}"] = float(np.mean(values)) if len(values) else None
    imaging = [r["imaging_error_m"] for r in rows if r.get("imaging_error_m") is not None]
    out["median_imaging_error_m"] = float(np.median(imaging)) if imaging else None
    if out["median_error_m"]:
        out["naive_over_metamoran"] = out["median_naive_error_m"] / out["median_error_m"]
        out["mono_over_metamoran"] = out["median_mono_error_m"] / out["median_error_m"]
    return out


def peak_strength_samples(capture: Capture) -> list[tuple[str, float, float]]:
    """(label, true depth, heatmap peak near it in the object's span) per truth object:
    the labelled samples :func:`metamoran.fusion.weak.fit_bounds` fits."""
    from .geometry import angular_span

    channels = elevation_zero_channels(capture.array)
    samples = static_channel_data(capture.radar_cube(), channels)
    heatmap = range_azimuth_heatmap(samples, capture.config, channels,
                                    element_spacing_m=capture.array.element_spacing_m)
    out = []
    masks = {i.id: i.mask for i in capture.segmentation.instances}
    for truth in capture.truth or ():
        if truth.id not in masks or not truth.los:
            continue
        span = angular_span(masks[truth.id], capture.mono_depth_m, capture.camera,
                            capture.extrinsics)
        cols = span.contains(heatmap.azimuth_rad)
        rows = np.abs(heatmap.range_m - truth.depth_m) <= 2 * capture.config.range_resolution_m
        if cols.any() and rows.any():
            out.append((truth.label, truth.depth_m,
                        float(heatmap.magnitude[np.ix_(rows, cols)].max())))
    return out


def fit_bounds_from_captures(paths: list[Path], *, source: str):
    """Fit :class:`~metamoran.fusion.weak.WeakBounds` from labelled LOS captures."""
    from ..io.capture import load_capture
    from .weak import fit_bounds

    samples = []
    for path in paths:
        samples.extend(peak_strength_samples(load_capture(path)))
    return fit_bounds(samples, quantile=0.99, margin_db=6.0, source=source)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fit-bounds", type=Path, default=None,
                        help="instead: fit weak-reflection bounds from the 'reflectivity' "
                        "scenario (--n captures per seed, seeds --seed and --seed + 1) "
                        "and write them to this file")
    parser.add_argument("--scenarios", default="depth-los,depth-plos")
    parser.add_argument("--n", type=int, default=6, help="captures per scenario")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--work", type=Path, required=True, help="capture cache directory")
    parser.add_argument("--coherent", action="store_true")
    parser.add_argument("--no-weak-bounds", action="store_true")
    parser.add_argument("--no-clutter", action="store_true")
    args = parser.parse_args(argv)
    from ..io.capture import load_capture
    from ..sim.bundle import simulate_capture

    if args.fit_bounds is not None:
        from .weak import write_bounds

        paths = []
        for seed in (args.seed, args.seed + 1):
            for index in range(args.n):
                path = args.work / f"reflectivity_s{seed}_{index:03d}"
                if not (path / "capture.json").exists():
                    simulate_capture("reflectivity", path, seed=seed, index=index, lidar=False)
                paths.append(path)
        source = (f"metamoran.sim 'reflectivity' scenario (paper Sec. 9.1: car, person, "
                  f"sign at 10-50 m, ground only), seeds {args.seed} and {args.seed + 1}, "
                  f"{args.n} captures each; peak of the windowed heatmap within 2 range "
                  f"bins of the true depth inside the object's span; "
                  f"python -m metamoran.fusion.suite --fit-bounds FILE --n {args.n}")
        write_bounds(args.fit_bounds, fit_bounds_from_captures(paths, source=source))
        print(args.fit_bounds)
        return 0
    options = PipelineOptions(coherent=args.coherent, use_weak_bounds=not args.no_weak_bounds,
                              cancel_clutter=not args.no_clutter)
    rows = []
    for scenario in args.scenarios.split(","):
        for index in range(args.n):
            path = args.work / f"{scenario}_s{args.seed}_{index:03d}"
            if not (path / "capture.json").exists():
                simulate_capture(scenario, path, seed=args.seed, index=index)
            for row in evaluate_capture(load_capture(path), options=options):
                row["scenario"] = scenario
                rows.append(row)
                print(json.dumps(row), flush=True)
    print(json.dumps({"summary": summarize(rows)}), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
