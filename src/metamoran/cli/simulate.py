"""``metamoran simulate``: write simulated capture bundles of a named scenario."""

from __future__ import annotations

import sys
from pathlib import Path

import click

from ..sim.bundle import N_FRAMES, PROCESSED_FRAME
from ..sim.scenarios import SCENARIOS


@click.command("simulate")
@click.argument("scenario", type=click.Choice(SCENARIOS))
@click.option("--out", "out_dir", required=True, type=click.Path(file_okay=False, path_type=Path),
              help="Folder that receives the bundles DIR/<scenario>_<seed>_<i>/.")
@click.option("--seed", default=0, show_default=True, type=click.IntRange(min=0),
              help="Seed of every random choice (same seed, same bundles).")
@click.option("--count", default=1, show_default=True, type=click.IntRange(min=1),
              help="Number of scenes (indices 0..K-1).")
@click.option("--frames", "n_frames", default=N_FRAMES, show_default=True,
              type=click.IntRange(min=PROCESSED_FRAME + 1),
              help="Radar frames per capture: frame 0 half empty (as a TDA2 card's first "
                   "often is), frame 1 the processed one, more for "
                   "'metamoran run --moving-frames'.")
def command(scenario: str, out_dir: Path, seed: int, count: int, n_frames: int) -> None:
    """Simulate COUNT scenes of SCENARIO as capture bundles (CAPTURE_FORMAT.md).

    Each bundle holds the MMWCAS radar files with their *.mmwave.json, the camera image,
    segmentation.json, mono_depth.npy, lidar.npy and truth.json (radar-only scenes
    have no camera products). Scenarios: depth-los, depth-plos (carts as occluders),
    long-range-static, long-range-moving, radar-only, reflectivity, orientation. A
    bundle already there is replaced, unless its folder holds other files too.
    """
    from tqdm import tqdm

    from ..io.bundle import check_bundle_replaceable
    from ..sim.bundle import simulate_capture

    bundles = [out_dir / f"{scenario}_{seed}_{index}" for index in range(count)]
    for bundle in bundles:  # all of them before the first is simulated
        check_bundle_replaceable(bundle)
    out_dir.mkdir(parents=True, exist_ok=True)
    progress = tqdm(range(count), desc=f"simulate {scenario}", unit="scene",
                    disable=count <= 1, file=sys.stderr)
    for index in progress:
        path = simulate_capture(scenario, bundles[index], seed=seed, index=index,
                                n_frames=n_frames)
        if count <= 1:
            click.echo(str(path))
    if count > 1:
        click.echo(str(out_dir))
