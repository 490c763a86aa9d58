"""``metamoran calibrate extrinsics``: radar-camera transform from reflector pairs."""

from __future__ import annotations

import math
from pathlib import Path

import click
import numpy as np

from .options import BoundedNumber

_SIGMA = BoundedNumber(float, minimum=0, open_below=True)
"""A 1-sigma noise option: finite and > 0."""


@click.command("extrinsics")
@click.argument("pairs_path", metavar="PAIRS.json",
                type=click.Path(exists=True, dir_okay=False, path_type=Path))
@click.option("--camera", "camera_path", required=True,
              type=click.Path(exists=True, dir_okay=False, path_type=Path),
              help="camera.json from 'metamoran calibrate camera'.")
@click.option("--out", "out_path", required=True,
              type=click.Path(dir_okay=False, path_type=Path), help="extrinsics.json to write.")
@click.option("--range-sigma-m", type=_SIGMA, default=0.03, show_default=True)
@click.option("--azimuth-sigma-deg", type=_SIGMA, default=0.15, show_default=True)
@click.option("--elevation-sigma-deg", type=_SIGMA, default=1.0, show_default=True)
@click.option("--pixel-sigma-px", type=_SIGMA, default=0.5, show_default=True)
@click.option("--height-sigma-m", type=_SIGMA, default=0.01, show_default=True,
              help="Noise of the optional hand-measured reflector heights.")
def command(pairs_path: Path, camera_path: Path, out_path: Path, range_sigma_m: float,
            azimuth_sigma_deg: float, elevation_sigma_deg: float, pixel_sigma_px: float,
            height_sigma_m: float) -> None:
    """Solve p_radar = R p_cam + t from corner reflectors seen by radar and camera.

    PAIRS.json: {"pairs": [{"range_m", "azimuth_deg", "elevation_deg", "pixel_uv": [u, v],
    "height_m" (optional)}, ...]}, every pixel inside --camera's image. Writes {"R",
    "t_m", "rms_px", "inliers", ...}.
    """
    from ..calib.camera import read_camera_json
    from ..calib.extrinsics import (
        MeasurementNoise,
        calibrate_extrinsics,
        read_pairs_json,
        write_extrinsics_json,
    )
    from ..errors import InputError

    pairs = read_pairs_json(pairs_path)
    camera = read_camera_json(camera_path)
    noise = MeasurementNoise(
        range_m=range_sigma_m, azimuth_rad=math.radians(azimuth_sigma_deg),
        elevation_rad=math.radians(elevation_sigma_deg), pixel_px=pixel_sigma_px,
        height_m=height_sigma_m,
    )
    try:
        calibration = calibrate_extrinsics(pairs, camera.K, camera.dist, noise=noise,
                                           image_size=(camera.width, camera.height))
    except InputError as exc:
        raise InputError(pairs_path, exc.what, expected=exc.expected, found=exc.found) from None
    write_extrinsics_json(out_path, calibration)
    rejected = sorted(set(range(len(pairs))) - set(calibration.inliers.tolist()))
    click.echo(
        f"wrote {out_path}: {calibration.inliers.size}/{len(pairs)} inliers "
        f"(rejected {rejected}), t = {np.round(calibration.translation_m, 3).tolist()} m, "
        f"sigma rotation {np.round(calibration.rotation_std_deg, 2).tolist()} deg, "
        f"sigma t {np.round(100 * calibration.translation_std_m, 1).tolist()} cm, "
        f"RMS {calibration.rms_px:.2f} px"
    )
