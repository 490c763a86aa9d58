"""``metamoran simulate``: write simulated capture bundles of a named scenario or of a
scene file."""

from __future__ import annotations

import sys
from pathlib import Path

import click

from ..sim.bundle import N_FRAMES, PROCESSED_FRAME
from ..sim.scenarios import SCENARIOS


@click.command("simulate")
@click.argument("scenario", type=click.Choice(SCENARIOS), required=False)
@click.option("--scene", "scene_file", type=click.Path(dir_okay=False, path_type=Path),
              help="A scene file (docs/scene-file.md) instead of SCENARIO: the objects "
                   "placed by hand, optionally among a site's clutter.")
@click.option("--out", "out_dir", required=True, type=click.Path(file_okay=False, path_type=Path),
              help="Folder that receives the bundles DIR/<scenario>_<seed>_<i>/ (a scene "
                   "file's: DIR/<its name>_<seed>_<i>/).")
@click.option("--seed", default=0, show_default=True, type=click.IntRange(min=0),
              help="Seed of every random choice (same seed, same bundles).")
@click.option("--count", default=1, show_default=True, type=click.IntRange(min=1),
              help="Number of scenes (indices 0..K-1; of a scene file, K draws of its "
                   "random parts: scatterer phases, gait, site clutter, noise).")
@click.option("--frames", "n_frames", default=N_FRAMES, show_default=True,
              type=click.IntRange(min=PROCESSED_FRAME + 1),
              help="Radar frames per capture: frame 0 half empty (as a TDA2 card's first "
                   "often is), frame 1 the processed one, more for "
                   "'metamoran run --moving-frames'.")
def command(scenario: str | None, scene_file: Path | None, out_dir: Path, seed: int,
            count: int, n_frames: int) -> None:
    """Simulate COUNT scenes of SCENARIO, or of a --scene file, as capture bundles
    (CAPTURE_FORMAT.md).

    Each bundle holds the MMWCAS radar files with their *.mmwave.json, the camera image,
    segmentation.json, mono_depth.npy, lidar.npy and truth.json (radar-only scenes
    have no camera products). Scenarios: depth-los, depth-plos (carts as occluders),
    long-range-static, long-range-moving, radar-only, reflectivity, orientation. A
    bundle already there is replaced, unless its folder holds other files too.
    """
    from tqdm import tqdm

    from ..io.bundle import check_bundle_replaceable
    from ..sim.bundle import simulate_capture

    if (scenario is None) == (scene_file is None):
        raise click.UsageError("give a SCENARIO or --scene FILE" if scenario is None else
                               "give a SCENARIO or --scene FILE, not both")
    source = scenario
    if scene_file is not None:
        from ..sim.scene_file import read_scene_file, scene_file_warnings

        source = read_scene_file(scene_file)
        scenario = source.name
        for warning in scene_file_warnings(source):
            click.echo(f"metamoran simulate: warning: {scene_file}: {warning}", err=True)
    bundles = [out_dir / f"{scenario}_{seed}_{index}" for index in range(count)]
    for bundle in bundles:  # all of them before the first is simulated
        check_bundle_replaceable(bundle)
    out_dir.mkdir(parents=True, exist_ok=True)
    progress = tqdm(range(count), desc=f"simulate {scenario}", unit="scene",
                    disable=count <= 1, file=sys.stderr)
    for index in progress:
        path = simulate_capture(source, bundles[index], seed=seed, index=index,
                                n_frames=n_frames)
        if count <= 1:
            click.echo(str(path))
    if count > 1:
        click.echo(str(out_dir))
