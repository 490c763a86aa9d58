"""Figures of the moving-object chain: range-Doppler map with detections, SNR vs range.

``python -m metamoran.fusion.moving.figures --out DIR`` runs the range sweep of
:func:`metamoran.fusion.moving.sweep_detection_range` on the simulator's
``long-range-moving`` scenario, writes ``DIR/range_sweep.json`` and draws
``DIR/dop_longrange.png`` (the paper's Fig. "dop_longrange": SNR and depth error
against range for a moving car, stop sign and person) and, for the farthest car
frame, ``DIR/range_doppler.png``.

References
----------
Paper Sec. 10.2 ("Extremely Long Ranges") and Fig. "dop_longrange".
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ...radar.array import AntennaArray  # noqa: E402
from ...radar.config import RadarConfig  # noqa: E402
from .detect import detection_map  # noqa: E402
from .record import MovingDetection  # noqa: E402
from .sweep import RangeSweep, sweep_detection_range  # noqa: E402

__all__ = ["plot_range_doppler", "plot_snr_vs_range", "main"]

_COLOURS = {"car": "tab:blue", "stop sign": "tab:red", "person": "tab:green"}


def plot_range_doppler(
    cube: np.ndarray,
    config: RadarConfig,
    array: AntennaArray,
    detections: Sequence[MovingDetection],
    path: str | Path,
    *,
    title: str = "",
) -> Path:
    """Coherent range-Doppler detection map after static-clutter removal, detections marked.

    The map is :func:`metamoran.fusion.moving.detection_map` (the largest azimuth beam
    over the aliasing hypotheses, the statistic the CFAR thresholds) in dB over its
    median; each detection is drawn at its *measured* (aliased) velocity, labelled with
    its resolved velocity and SNR.
    """
    power, velocity_mps, range_m = detection_map(cube, config, array)
    power_db = 10.0 * np.log10(np.maximum(power, np.finfo(np.float32).tiny))
    floor_db = float(np.median(power_db))
    fig, ax = plt.subplots(figsize=(8, 4.5))
    mesh = ax.pcolormesh(range_m, velocity_mps, power_db - floor_db, shading="auto",
                         cmap="viridis", vmin=0.0, vmax=max(10.0, float(np.max(power_db)
                                                                         - floor_db)))
    fig.colorbar(mesh, ax=ax, label="power over median (dB)")
    span = 2 * config.max_velocity_mps
    for det in detections:
        aliased = det.velocity_mps - span * round(det.velocity_mps / span)
        ax.plot(det.range_m, aliased, "o", mfc="none", mec="red", ms=10)
        ax.annotate(f"{det.velocity_mps:+.1f} m/s, {det.snr_db:.0f} dB",
                    (det.range_m, aliased), textcoords="offset points", xytext=(6, 6),
                    color="red", fontsize=8)
    ax.set_xlabel("range (m)")
    ax.set_ylabel("measured radial velocity (m/s, aliased)")
    ax.set_title(title or "range-Doppler map after static-clutter removal")
    return _save(fig, path)


def plot_snr_vs_range(sweeps: dict[str, RangeSweep], path: str | Path) -> Path:
    """SNR (left) and |range error| (right) against range per class."""
    fig, (ax_snr, ax_err) = plt.subplots(1, 2, figsize=(10, 4))
    for label, sweep in sweeps.items():
        colour = _COLOURS.get(label)
        snr = sweep.median_snr_db()
        ax_snr.plot(sweep.range_m, snr, "o-", color=colour,
                    label=f"{label} (to {_fmt(sweep.max_detection_range_m)} m)")
        missed = ~np.isfinite(snr)
        if np.any(missed):
            ax_snr.plot(sweep.range_m[missed], np.zeros(missed.sum()), "x", color=colour)
        ax_err.plot(sweep.range_m, sweep.median_abs_range_error_m(), "o-", color=colour,
                    label=label)
    ax_snr.set_xlabel("range (m)")
    ax_snr.set_ylabel("SNR after range-Doppler-angle processing (dB)")
    ax_snr.set_title("moving targets: SNR (x = not detected)")
    ax_snr.legend()
    ax_err.axhline(1.5, color="grey", ls="--", lw=1)
    ax_err.set_xlabel("range (m)")
    ax_err.set_ylabel("|range - true depth| (m)")
    ax_err.set_title("depth error (dashed: 1.5 m)")
    return _save(fig, path)


def _fmt(value: float) -> str:
    return "-" if not math.isfinite(value) else f"{value:.0f}"


def _save(fig, path: str | Path) -> Path:
    from ...io.atomic import atomic_open

    path = Path(path)
    with atomic_open(path, "wb") as handle:
        fig.savefig(handle, format=path.suffix.lstrip(".") or "png", dpi=120,
                    bbox_inches="tight")
    plt.close(fig)
    return path


def main(argv: list[str] | None = None) -> int:
    """Run the range sweep on the simulator, write the JSON and the figures."""
    parser = argparse.ArgumentParser(prog="python -m metamoran.fusion.moving.figures")
    parser.add_argument("--out", required=True)
    parser.add_argument("--ranges", default="60,100,150,200,230,260,280,300,310")
    parser.add_argument("--labels", default="car,stop sign,person")
    parser.add_argument("--seeds", default="0")
    args = parser.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    ranges = np.array([float(r) for r in args.ranges.split(",")])
    labels = tuple(args.labels.split(","))
    seeds = tuple(int(s) for s in args.seeds.split(","))
    from .detect import detect_moving
    from .sweep import _scenario_simulator

    simulate = _scenario_simulator("long-range-moving")
    sweeps = sweep_detection_range(ranges, labels=labels, seeds=seeds, simulate=simulate)
    from ...io.atomic import atomic_write_json

    atomic_write_json(out / "range_sweep.json",
                      {label: sweep.to_dict() for label, sweep in sweeps.items()})
    plot_snr_vs_range(sweeps, out / "dop_longrange.png")
    car = sweeps.get("car")
    if car is not None and np.any(car.detected):
        index = int(np.flatnonzero(car.detected.any(axis=1))[-1])
        frame = simulate("car", float(car.range_m[index]), seeds[0])  # simulated again
        plot_range_doppler(frame.cube, frame.config, frame.array,
                           detect_moving(frame.cube, frame.config, frame.array),
                           out / "range_doppler.png",
                           title=f"car at {car.range_m[index]:.0f} m")
    print(json.dumps({label: sweep.to_dict() for label, sweep in sweeps.items()}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
