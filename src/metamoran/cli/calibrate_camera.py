"""``metamoran calibrate camera``: intrinsics from checkerboard photos to ``camera.json``."""

from __future__ import annotations

import re
from pathlib import Path

import click

from ..errors import InputError
from .options import BoundedNumber


def _parse_board(value: str) -> tuple[int, int]:
    match = re.fullmatch(r"\s*(\d+)\s*[xX]\s*(\d+)\s*", value)
    if not match or min(int(match.group(1)), int(match.group(2))) < 2:
        raise InputError(None, "--board", expected="COLSxROWS inner corners, each >= 2, "
                         "e.g. 9x6", found=value)
    return int(match.group(1)), int(match.group(2))


@click.command("camera")
@click.argument("images", nargs=-1, required=True,
                type=click.Path(exists=True, dir_okay=False, path_type=Path))
@click.option("--board", "board", required=True,
              help="Inner corners COLSxROWS (e.g. 9x6 for a board of 10 x 7 squares).")
@click.option("--square-m", type=BoundedNumber(float, minimum=0, open_below=True),
              required=True, help="Side of one square, metres.")
@click.option("--out", "out_path", required=True,
              type=click.Path(dir_okay=False, path_type=Path), help="camera.json to write.")
@click.option("--fix-k3", is_flag=True, help="Keep k3 = 0 (mild lenses, few views).")
def command(images: tuple[Path, ...], board: str, square_m: float, out_path: Path,
            fix_k3: bool) -> None:
    """Calibrate the camera's K and distortion from IMAGES of a checkerboard.

    Each image is one view: a file given twice (or two files with the same pixels) is
    refused.

    Writes {"K", "dist", "width", "height", "rms_px"} (OpenCV model, pixel (0, 0) the
    centre of the top-left pixel).
    """
    from ..calib.camera import calibrate_camera, write_camera_json

    calibration = calibrate_camera(list(images), board_size=_parse_board(board),
                                   square_m=square_m, fix_k3=fix_k3)
    write_camera_json(out_path, calibration)
    K = calibration.K
    click.echo(
        f"wrote {out_path}: {len(images)} views, fx {K[0, 0]:.2f} fy {K[1, 1]:.2f} "
        f"cx {K[0, 2]:.2f} cy {K[1, 2]:.2f} px, RMS {calibration.rms_px:.3f} px"
    )
