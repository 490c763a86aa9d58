"""Reading and writing everything that crosses the file system (CAPTURE_FORMAT.md).

Modules
-------
atomic
    ``atomic_write_bytes/text/json``, ``atomic_save_npy``, ``atomic_open`` and
    ``atomic_directory``: write under a temporary name beside the target, then rename.
mmwcas
    TI MMWCAS cascade captures: ``open_mmwcas`` (lazy, memory-mapped
    :class:`~metamoran.types.FrameSource`), ``write_mmwcas`` (chip data and index files,
    2 GB rollover), ``write_mmwave_json``, ``quantize_to_int16``.
capture
    ``load_capture(path) -> Capture``: validates ``capture.json`` and every part it names
    (``read_truth``, ``read_mono_depth``, ``read_lidar`` for single files); the ``adc.npy``
    form; JSON Schema helpers ``load_schema`` / ``validate_json``.
segmentation
    ``segmentation.json`` with COCO RLE masks: ``read_segmentation``,
    ``write_segmentation``, ``segmentation_dict``.
bundle
    ``write_capture_bundle`` (the whole bundle, atomically), ``capture_json_dict``,
    ``truth_json_dict``.
assemble
    ``assemble_capture``: a bundle around a recorded MMWCAS folder and the rig's
    calibration files, each checked by the reader ``load_capture`` uses (``metamoran
    bundle``).
radar_calibration
    ``radar_calibration.json`` (owned by the calibration area).
json_fields
    JSON reading and field checks the readers share (``read_json``,
    ``read_json_object``, ``float_array``, ``check_rotation``), each failure an
    :class:`~metamoran.errors.InputError` naming the file and the JSON location.
run_record
    ``run.json`` beside a run's result: a key over the capture files, options and code
    (``run_record``, ``recorded_key``, ``write_run_record``; ``metamoran run --resume``).

The JSON Schemas of capture.json, segmentation.json, truth.json, radar_calibration.json
and result.json live in ``metamoran/schemas/``.
"""
