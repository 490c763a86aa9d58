"""``metamoran calibrate``: radar channels, camera intrinsics, radar-camera extrinsics."""

from __future__ import annotations

import click

from . import calibrate_camera, calibrate_extrinsics, calibrate_radar


@click.group("calibrate")
def command() -> None:
    """Calibrate a rig: radar channels (TI procedure), camera intrinsics, extrinsics.

    Workflow for a new rig: ``calibrate radar`` on a corner-reflector capture at 5 m,
    ``calibrate camera`` on checkerboard photos, then ``calibrate extrinsics`` on
    corner reflectors seen by both sensors.
    """


command.add_command(calibrate_radar.command)
command.add_command(calibrate_camera.command)
command.add_command(calibrate_extrinsics.command)
