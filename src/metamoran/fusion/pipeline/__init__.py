"""``run_pipeline``: one capture in, per-object depth and depth image out.

Stages (timed in ``timing_s``): radar samples -> object spans and contours -> raw
heatmaps (naive baseline) -> per object: clutter cancellation outside its angles,
weak-reflection and known-occluder cancellation inside its span, matched filter P(d),
d* with the occlusion rule, depth image -> moving objects (hook) -> result.

Each object is ranged as if it were the capture's only object of interest (the paper's
captures hold one target): the clutter cancellation protects its own span only, so
the other cars, persons and signs are strong clutter to it, and its result is the
one ``object_ids=(its id,)`` gives.

Two hooks are single calls, for modules written separately:
``metamoran.fusion.moving.moving_objects(capture, cube=cube, objects=objects)
-> list[dict]`` (the ``moving`` list of result.json; it may give not-found objects a
Doppler depth) and
``metamoran.fusion.radar_only.run_radar_only(capture, cube=cube) -> list[ObjectResult]``
(``mode: "radar_only"`` when the camera, its segmentation or its depth is missing).

Modules
-------
One file per step; this package re-exports the public names, the private step helpers
stay in their modules.

==============  =======================================================================
``run``         :func:`run_pipeline`: the stages, their timing, the radar-only and
                moving-object hooks, the targets and their spans
``ranging``     one object ranged in its span (``_range_object``)
``reflectors``  the other reflectors in a span: known ones cancelled, unknown ones
                ranged and set aside
``search``      the depth window searched and the size prior's bounds
``options``     :class:`PipelineOptions`
==============  =======================================================================

References
----------
Paper Sec. 5 (Algorithm 1), Sec. 5.2-5.3, Sec. 6 (Algorithm 2), Sec. 7.1.
"""

from .options import PipelineOptions
from .run import run_pipeline

__all__ = ["PipelineOptions", "run_pipeline"]
