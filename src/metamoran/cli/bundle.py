"""``metamoran bundle``: a capture bundle from a rig's recording and calibration files."""

from __future__ import annotations

from pathlib import Path

import click

_FILE = click.Path(exists=True, dir_okay=False, path_type=Path)


@click.command("bundle")
@click.argument("radar_dir", type=click.Path(exists=True, file_okay=False, path_type=Path))
@click.option("--out", "out_dir", required=True, type=click.Path(path_type=Path),
              help="Capture folder to create (absent or empty); written under a "
                   "temporary name and renamed in once it loads back.")
@click.option("--mmwave-json", "mmwave_json", type=_FILE,
              help="The recording's *.mmwave.json, when it is not (or not alone) in "
                   "RADAR_DIR; copied into the bundle instead.")
@click.option("--frame", "frame_index", default=1, show_default=True,
              type=click.IntRange(min=0),
              help="0-based frame to process (radar.frame; the TDA2 card's first frame "
                   "is often bad).")
@click.option("--camera", "camera_json", type=_FILE,
              help="camera.json of 'metamoran calibrate camera' (K, dist, image size).")
@click.option("--image", "image_path", type=_FILE,
              help="Camera frame of this capture, of --camera's size (needs --camera): an "
                   "8-bit RGB PNG is copied; an 8-bit RGB, RGBA, greyscale (with or without "
                   "alpha) or palette image in any format Pillow reads (PNG, TIFF, JPEG, "
                   "...) becomes an RGB PNG, alpha dropped; 16-bit and float images are "
                   "refused.")
@click.option("--extrinsics", "extrinsics_json", type=_FILE,
              help="extrinsics.json of 'metamoran calibrate extrinsics'.")
@click.option("--radar-calibration", "calibration_json", type=_FILE,
              help="radar_calibration.json of 'metamoran calibrate radar'.")
@click.option("--segmentation", type=_FILE, help="segmentation.json to include.")
@click.option("--mono-depth", type=_FILE, help="mono_depth.npy to include.")
@click.option("--lidar", type=_FILE, help="lidar.npy (radar frame) to include.")
@click.option("--truth", type=_FILE, help="truth.json to include (for metamoran eval).")
@click.option("--link", is_flag=True,
              help="Hard-link the radar files instead of copying them (same file system).")
def command(radar_dir: Path, out_dir: Path, mmwave_json: Path | None, frame_index: int,
            camera_json: Path | None, image_path: Path | None,
            extrinsics_json: Path | None, calibration_json: Path | None,
            segmentation: Path | None, mono_depth: Path | None, lidar: Path | None,
            truth: Path | None, link: bool) -> None:
    """Make a capture bundle (CAPTURE_FORMAT.md) from an mmWave Studio MMWCAS folder.

    RADAR_DIR is the folder mmWave Studio recorded into (chip data and index files and
    one *.mmwave.json). Every part is checked first, as 'metamoran run' reads it; then
    capture.json is written and the bundle loaded back before it is renamed into place.
    'metamoran segment' and 'metamoran depth' can add segmentation and monocular depth
    to the bundle afterwards.
    """
    from ..calib.camera import read_camera_json
    from ..calib.extrinsics import read_extrinsics_json
    from ..io.assemble import assemble_capture
    from ..io.capture import load_capture

    camera = None if camera_json is None else read_camera_json(camera_json).camera_model
    extrinsics = None if extrinsics_json is None else read_extrinsics_json(extrinsics_json)
    final = assemble_capture(
        out_dir, radar_dir=radar_dir, mmwave_json=mmwave_json, frame_index=frame_index,
        camera=camera,
        image=image_path, extrinsics=extrinsics, radar_calibration=calibration_json,
        segmentation=segmentation, mono_depth=mono_depth, lidar=lidar, truth=truth,
        link=link,
    )
    capture = load_capture(final)
    if capture.calibration is not None:
        from .calibrate_radar import warn_channels_off_the_reflector

        warn_channels_off_the_reflector(capture.calibration, command="bundle",
                                        source=str(calibration_json))
    parts = [name for name, present in (
        ("image", capture.image is not None), ("camera", capture.camera is not None),
        ("extrinsics", capture.extrinsics is not None),
        ("radar calibration", capture.calibration is not None),
        ("segmentation", capture.segmentation is not None),
        ("monocular depth", capture.mono_depth_m is not None),
        ("lidar", capture.lidar_m is not None), ("truth", capture.truth is not None),
    ) if present]
    click.echo(f"{final}: {capture.frames.n_frames} frames, frame {capture.frame_index} "
               f"processed; {', '.join(parts) or 'radar only'}")
