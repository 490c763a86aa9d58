""":class:`RunSettings`: the options of one run of the pipeline on a capture."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path

__all__ = ["RunSettings"]


@dataclass(frozen=True)
class RunSettings:
    """The options of ``metamoran run``, as one picklable value for worker processes.

    ``object_ids`` (None: every car, person and stop sign), ``coherent``,
    ``cancel_clutter``, ``use_weak_bounds`` with ``weak_bounds_path`` (None: the shipped
    table), ``radar_only`` and ``moving_frames`` become the pipeline's
    :class:`~metamoran.fusion.pipeline.PipelineOptions`; ``segmenter_dir`` and
    ``depth_dir`` name local vision models used when the capture lacks their output;
    ``frame_index`` overrides ``capture.json``'s ``radar.frame``; ``figures`` writes the
    figures beside ``result.json``; ``resume`` skips an output folder that is up to date.
    """

    object_ids: tuple[int, ...] | None = None
    coherent: bool = False
    cancel_clutter: bool = True
    use_weak_bounds: bool = True
    weak_bounds_path: Path | None = None
    segmenter_dir: Path | None = None
    depth_dir: Path | None = None
    radar_only: bool = False
    moving_frames: int = 1
    frame_index: int | None = None
    figures: bool = True
    resume: bool = False

    def recorded_options(self) -> dict:
        """The options that decide the output (all but ``resume``), for ``run.json``."""
        options = dataclasses.asdict(self)
        del options["resume"]
        return options
