"""``metamoran segment``: run a local segmentation model on a capture's camera frame."""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import click


@click.command("segment")
@click.argument("capture", type=click.Path(exists=True, file_okay=False, path_type=Path))
@click.option("--model", "model_dir", required=True,
              type=click.Path(exists=True, file_okay=False, path_type=Path),
              help="Local model directory (save_pretrained of model + image processor).")
@click.option("--kind", type=click.Choice(["auto", "mask2former", "detr-panoptic"]),
              default="auto", show_default=True,
              help="Model family; auto reads model_type from config.json.")
@click.option("--device", type=click.Choice(["auto", "cpu", "cuda"]), default="auto",
              show_default=True)
@click.option("--score-threshold", type=click.FloatRange(0.0, 1.0), default=0.8,
              show_default=True, help="Minimum class probability of an instance.")
@click.option("--keep-background", is_flag=True,
              help="Also keep sky, road, ground and water segments.")
def command(capture: Path, model_dir: Path, kind: str, device: str, score_threshold: float,
            keep_background: bool) -> None:
    """Segment CAPTURE's camera image; write segmentation.json into it.

    The model is loaded from the local directory only (no download). The instances'
    labels are mapped to Metamoran's vocabulary (car, person, stop sign; building,
    fence, pole, wall, train; other names kept as occluders) and capture.json gets its
    "segmentation" key.
    """
    from ..vision.capture import segment_capture
    from ..vision.registry import load_segmenter

    segmenter = load_segmenter(model_dir, kind=kind, device=device,
                               score_threshold=score_threshold,
                               keep_background=keep_background)
    segmentation = segment_capture(capture, segmenter)
    counts = Counter(instance.label for instance in segmentation.instances)
    summary = ", ".join(f"{label} x{n}" for label, n in sorted(counts.items())) or "none"
    click.echo(f"{capture}: {len(segmentation.instances)} instances ({summary}) "
               f"with {segmenter.name} on {segmenter.device}")
