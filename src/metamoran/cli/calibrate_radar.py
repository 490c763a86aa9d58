"""``metamoran calibrate radar``: TI channel calibration to ``radar_calibration.json``."""

from __future__ import annotations

import re
from pathlib import Path

import click
import numpy as np

from ..errors import InputError
from ..radar.calibration import SEARCH_HALF_WIDTH_M
from .options import BoundedNumber

_OPTION_NAMES = {"target_range_m": "--target-range-m", "sample_rate_hz": "--sample-rate-hz",
                 "interp": "--interp"}
"""The library's argument names and the options they come from (for its messages)."""


@click.command("radar")
@click.argument("source", type=click.Path(exists=True, path_type=Path))
@click.option(
    "--out", "out_path", required=True, type=click.Path(dir_okay=False, path_type=Path),
    help="radar_calibration.json to write.",
)
@click.option(
    "--target-range-m", type=BoundedNumber(float, minimum=SEARCH_HALF_WIDTH_M), default=5.0,
    show_default=True,
    help=f"Corner reflector range (>= {SEARCH_HALF_WIDTH_M:g} m); its peak is searched within "
         f"+/- {SEARCH_HALF_WIDTH_M:g} m.",
)
@click.option(
    "--frame", "frame_index", type=BoundedNumber(int, minimum=0), default=None,
    help="0-based frame of a CAPTURE (default: the capture's radar.frame); a TI .mat "
         "holds no frames and refuses it.",
)
@click.option(
    "--sample-rate-hz", type=BoundedNumber(float, minimum=0, open_below=True), default=None,
    help="ADC rate of a TI .mat that does not store it (default 8e6, TI's cascade profile).",
)
@click.option("--interp", type=BoundedNumber(int, minimum=1), default=5, show_default=True,
              help="FFT zero-padding factor (>= 1).")
def command(
    source: Path,
    out_path: Path,
    target_range_m: float,
    frame_index: int | None,
    sample_rate_hz: float | None,
    interp: int,
) -> None:
    """Estimate the cascade's per-channel frequency/phase calibration.

    SOURCE is a capture directory recorded with a corner reflector at about
    --target-range-m on boresight (all 12 TX), or TI's calibrateResults*.mat (its peaks
    are recomputed from Rx_fft).
    """
    from ..io.radar_calibration import write_radar_calibration

    calibration = _calibration(source, target_range_m=target_range_m, frame_index=frame_index,
                               sample_rate_hz=sample_rate_hz, interp=interp)
    write_radar_calibration(out_path, calibration)
    click.echo(_summary(calibration, out_path))
    warn_channels_off_the_reflector(calibration, command="calibrate radar")


def _calibration(source: Path, *, target_range_m: float, frame_index: int | None,
                 sample_rate_hz: float | None, interp: int):
    """The calibration of a TI .mat or of a capture's frame; options that SOURCE's kind
    does not take are refused before anything is read."""
    from ..radar.calibration import calibration_from_ti_mat, estimate_calibration

    is_mat = source.is_file() and source.suffix.lower() == ".mat"
    if not (is_mat or source.is_dir()):
        raise InputError(source, "calibration source", expected="capture directory or .mat",
                         found="other file")
    if is_mat and frame_index is not None:
        raise InputError(source, "--frame", expected="only with a capture directory (a TI "
                         ".mat holds one averaged spectrum)", found=frame_index)
    if is_mat:
        return _with_option_names(
            calibration_from_ti_mat, source, sample_rate_hz=sample_rate_hz,
            target_range_m=target_range_m, interp=interp,
        )
    if sample_rate_hz is not None:
        raise InputError(
            source, "--sample-rate-hz", expected="only with a .mat file", found=sample_rate_hz
        )
    from ..io.capture import load_capture  # the capture reader pulls in the MMWCAS reader

    capture = load_capture(source, truth=False)
    index = capture.frame_index if frame_index is None else frame_index
    if not 0 <= index < capture.frames.n_frames:
        raise InputError(
            source, "--frame", expected=f"0..{capture.frames.n_frames - 1}", found=index
        )
    return _with_option_names(
        estimate_calibration, capture.frames.frame(index), capture.config,
        target_range_m=target_range_m, interp=interp, source=source,
    )


def _with_option_names(function, *args, **kwargs):
    """``function(*args, **kwargs)``; its InputErrors name the options the arguments come
    from (``--target-range-m``, not ``target_range_m``)."""
    try:
        return function(*args, **kwargs)
    except InputError as exc:
        what = re.sub(r"\b(" + "|".join(_OPTION_NAMES) + r")\b",
                      lambda match: _OPTION_NAMES[match.group(1)], exc.what)
        raise InputError(exc.path, what, expected=exc.expected, found=exc.found) from None


def warn_channels_off_the_reflector(calibration, *, command: str, source: str = "") -> None:
    """A warning on stderr naming how many channels of ``calibration`` peaked away from
    the reflector (:func:`metamoran.radar.calibration.channels_off_the_reflector`);
    ``source`` names the file when the command did not make it."""
    from ..radar.calibration import off_reflector_warning

    message = off_reflector_warning(calibration)
    if message is not None:
        click.echo(f"metamoran {command}: warning: {source + ': ' if source else ''}"
                   f"{message}", err=True)


def _summary(calibration, out_path: Path) -> str:
    from ..constants import SPEED_OF_LIGHT_M_PER_S

    ref_tx, ref_rx = calibration.reference
    ref_bin = int(calibration.range_bin[ref_tx, ref_rx])
    n_bins = calibration.interp * (calibration.n_samples or 0)
    metres_per_bin = (
        SPEED_OF_LIGHT_M_PER_S * calibration.sample_rate_hz
        / (2 * abs(calibration.slope_hz_per_s) * n_bins) if n_bins else float("nan")
    )
    offsets = calibration.range_bin - ref_bin
    reference_peak = calibration.peak_value[ref_tx, ref_rx]
    phase_deg = np.degrees(np.angle(calibration.peak_value / reference_peak))
    return (
        f"wrote {out_path}: reference TX{ref_tx + 1}/RX{ref_rx + 1} peak bin {ref_bin} "
        f"({ref_bin * metres_per_bin:.3f} m); bin offsets {offsets.min()}..{offsets.max()}; "
        f"phase offsets {phase_deg.min():.1f}..{phase_deg.max():.1f} deg"
    )
