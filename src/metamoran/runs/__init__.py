"""Running Metamoran on capture folders into output folders: the library under
``metamoran run``.

One capture goes through :func:`run_capture` (load, the local vision models when the
capture lacks their output, the pipeline, ``result.json``, figures and ``run.json``
renamed into the output folder); many go through :func:`run_captures` (one output
subfolder each, serially or on a local Dask cluster, a failure reported and the others
run). A run is skipped with ``resume`` when its output folder already holds the result
of the same capture files, options and code (:mod:`.record`).

Modules
-------
settings
    :class:`RunSettings`, the options of a run (one picklable value for workers).
loading
    The capture as a run reads it: ``--frame``, a broken ground truth left out.
vision
    :class:`VisionModels`, each local model loaded once, and :func:`with_vision`.
record
    The ``run.json`` of a run and whether an output folder is up to date.
capture
    :func:`run_capture` -> :class:`CaptureRun`.
batch
    :func:`run_captures` -> :class:`BatchOutcome`, one :class:`CaptureOutcome` each.
"""

from .batch import BatchOutcome, CaptureOutcome, run_captures
from .capture import CaptureRun, ObjectLine, run_capture
from .record import code_version, is_up_to_date
from .settings import RunSettings
from .vision import VisionModels, with_vision

__all__ = ["BatchOutcome", "CaptureOutcome", "CaptureRun", "ObjectLine", "RunSettings",
           "VisionModels", "code_version", "is_up_to_date", "run_capture", "run_captures",
           "with_vision"]
