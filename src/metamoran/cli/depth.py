"""``metamoran depth``: run a local metric monocular depth model on a capture's frame."""

from __future__ import annotations

from pathlib import Path

import click
import numpy as np


@click.command("depth")
@click.argument("capture", type=click.Path(exists=True, file_okay=False, path_type=Path))
@click.option("--model", "model_dir", required=True,
              type=click.Path(exists=True, file_okay=False, path_type=Path),
              help="Local model directory (save_pretrained of model + image processor).")
@click.option("--kind", type=click.Choice(["auto", "depth-anything", "zoedepth", "dpt"]),
              default="auto", show_default=True,
              help="Model family; auto reads model_type from config.json.")
@click.option("--device", type=click.Choice(["auto", "cpu", "cuda"]), default="auto",
              show_default=True)
@click.option("--assume-metric", is_flag=True,
              help="DPT only: vouch that the checkpoint predicts metres (not MiDaS).")
def command(capture: Path, model_dir: Path, kind: str, device: str,
            assume_metric: bool) -> None:
    """Estimate metric depth for CAPTURE's camera image; write mono_depth.npy into it.

    The model is loaded from the local directory only (no download). The output is
    float32 H x W metres (NaN unknown) at the image's size, and capture.json gets its
    "mono_depth" key.
    """
    from ..vision.capture import estimate_capture_depth
    from ..vision.registry import detect_kind, load_depth_estimator

    if kind == "auto":
        kind = detect_kind(model_dir, task="depth")
    if assume_metric and kind != "dpt":
        raise click.UsageError(f"--assume-metric applies to DPT models only, not {kind}")
    options = {"assume_metric": True} if assume_metric else {}
    estimator = load_depth_estimator(model_dir, kind=kind, device=device, **options)
    depth_m = estimate_capture_depth(capture, estimator)
    finite = np.isfinite(depth_m)
    if finite.any():
        spread = (f"{np.min(depth_m[finite]):.2f}-{np.max(depth_m[finite]):.2f} m, "
                  f"median {np.median(depth_m[finite]):.2f} m")
    else:
        spread = "no valid depth"
    click.echo(f"{capture}: mono depth {depth_m.shape[1]}x{depth_m.shape[0]} ({spread}, "
               f"{100 * finite.mean():.1f}% valid) with {estimator.name} on {estimator.device}")
