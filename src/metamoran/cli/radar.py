"""``metamoran radar``: detect point reflectors in one frame of a capture."""

from __future__ import annotations

import json
from pathlib import Path

import click
import numpy as np

_JSON_KEYS = ("range_m", "azimuth_deg", "elevation_deg", "velocity_mps", "snr_db")


@click.command("radar")
@click.argument("capture", type=click.Path(exists=True, path_type=Path))
@click.option("--frame", "frame_index", type=click.IntRange(min=0), default=None,
              help="0-based frame to process [default: capture.json radar.frame].")
@click.option("--json", "as_json", is_flag=True,
              help='Print only {"detections": [{"range_m", "azimuth_deg", "elevation_deg", '
                   '"velocity_mps", "snr_db"}, ...]} on stdout.')
@click.option("--plot", "plot_path", type=click.Path(dir_okay=False, path_type=Path),
              default=None,
              help="Write a range-azimuth heatmap (dB) with the detections marked, in the "
                   "format its suffix names (.png, .pdf, .svg, .jpg, .tif, .webp, .eps, ...); "
                   "its folder must exist.")
@click.option("--static-removal", is_flag=True,
              help="Subtract the mean over loops first: report moving reflectors only.")
@click.option("--pfa", type=click.FloatRange(min=0, max=1, min_open=True, max_open=True),
              default=1e-6, show_default=True,
              help="CFAR false-alarm probability per range-Doppler cell.")
def command(capture: Path, frame_index: int | None, as_json: bool, plot_path: Path | None,
            static_removal: bool, pfa: float) -> None:
    """Detect reflectors in one radar frame of CAPTURE (a capture directory).

    The chain: channel calibration (when capture.json names one), range FFT, Doppler
    FFT, non-coherent integration over the 192 virtual channels, 2-D CA-CFAR on
    range-Doppler, then for each detection TDM-MIMO Doppler compensation, azimuth from
    the 86-element ULA and elevation from the elevation rows.

    Output: a table (range m, azimuth and elevation in degrees positive right/up,
    radial velocity m/s positive moving away, SNR dB), or JSON with --json.
    """
    from ..errors import InputError
    from ..io.capture import load_capture
    from ..radar.detect import detect_targets

    plot_format = None if plot_path is None else _plot_format(plot_path)
    loaded = load_capture(capture, truth=False)
    try:
        loaded.array.azimuth_ula()
    except ValueError as exc:
        raise InputError(loaded.root, "radar antenna array",
                         expected="a gap-free azimuth ULA (needed for azimuth)",
                         found=str(exc)) from None
    index = loaded.frame_index if frame_index is None else frame_index
    cube = loaded.frames.frame(index)
    if loaded.calibration is not None:
        from ..radar.calibration import apply_calibration

        cube = apply_calibration(cube, loaded.calibration, loaded.config)
    detections = detect_targets(cube, loaded.config, loaded.array, remove_static=static_removal,
                                pfa=pfa)
    rows = [d.to_json_dict() for d in detections]
    if plot_path is not None:
        _write_plot(plot_path, cube, loaded, rows, remove_static=static_removal,
                    title=f"{loaded.root.name} frame {index}", plot_format=plot_format)
    if as_json:
        click.echo(json.dumps({"detections": [{k: row[k] for k in _JSON_KEYS} for row in rows]}))
        return
    calibrated = "calibrated" if loaded.calibration is not None else "uncalibrated"
    click.echo(f"{loaded.root}: frame {index} ({calibrated}), {len(rows)} detection(s)")
    if rows:
        click.echo(f"{'range_m':>9} {'azimuth_deg':>12} {'elevation_deg':>14} "
                   f"{'velocity_mps':>13} {'snr_db':>7}")
    for row in rows:
        click.echo(f"{row['range_m']:9.3f} {row['azimuth_deg']:12.2f} "
                   f"{row['elevation_deg']:14.2f} {row['velocity_mps']:13.3f} "
                   f"{row['snr_db']:7.1f}")
    if plot_path is not None:
        click.echo(f"wrote {plot_path}")


_UNWRITABLE_PLOT_FORMATS = frozenset({"pgf"})
"""Formats matplotlib lists but cannot write here: pgf needs a LaTeX install to measure
the labels' text."""


def _plot_format(path: Path) -> str:
    """The matplotlib format of ``--plot PATH`` (its suffix), checked before any work.

    Raises
    ------
    InputError
        The folder does not exist (it is not created), or the suffix is not a format
        matplotlib writes; the message lists the accepted suffixes.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    from ..errors import InputError

    folder = path.absolute().parent
    if not folder.is_dir():
        raise InputError(path, "--plot folder", expected="an existing folder",
                         found=f"{folder} is a file" if folder.exists()
                         else f"{folder} does not exist")
    formats = sorted(set(FigureCanvasAgg.get_supported_filetypes()) - _UNWRITABLE_PLOT_FORMATS)
    plot_format = path.suffix.lower().lstrip(".")
    if plot_format not in formats:
        raise InputError(path, "--plot suffix",
                         expected=f"an image format: {', '.join('.' + f for f in formats)}",
                         found=path.suffix or "none")
    return plot_format


def _write_plot(path: Path, cube: np.ndarray, loaded, rows: list[dict], *,
                remove_static: bool, title: str, plot_format: str) -> None:
    """Range-azimuth heatmap in dB (FFT beamformer), detections as circles; written
    atomically in ``plot_format`` (a matplotlib format name, e.g. ``"png"``)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..io.atomic import atomic_open
    from ..radar.processing import range_azimuth_map

    power, range_m, azimuth_rad = range_azimuth_map(
        cube, loaded.config, loaded.array, remove_static=remove_static
    )
    power_db = 10.0 * np.log10(np.maximum(power, np.finfo(np.float32).tiny))
    figure, axes = plt.subplots(figsize=(8, 6), constrained_layout=True)
    mesh = axes.pcolormesh(np.rad2deg(azimuth_rad), range_m, power_db, shading="nearest",
                           vmin=max(float(power_db.max()) - 60.0,
                                    float(np.percentile(power_db, 5))),
                           vmax=float(power_db.max()),
                           cmap="viridis")
    figure.colorbar(mesh, ax=axes, label="beamformed power (dB)")
    if rows:
        axes.scatter([r["azimuth_deg"] for r in rows], [r["range_m"] for r in rows],
                     s=80, facecolors="none", edgecolors="red", linewidths=1.5,
                     label=f"detections ({len(rows)})")
        axes.legend(loc="upper right")
    axes.set_xlabel("azimuth (deg, positive right)")
    axes.set_ylabel("range (m)")
    axes.set_title(title)
    with atomic_open(path, "wb") as handle:
        figure.savefig(handle, format=plot_format, dpi=100)
    plt.close(figure)
