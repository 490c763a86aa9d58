"""``segmentation.json``: instance masks as COCO run-length encoding (RLE).

Each instance carries ``id``, ``label``, ``score`` and ``mask = {"size": [H, W],
"counts": ...}``. ``counts`` is either COCO's compressed RLE string or an uncompressed
list of run lengths; runs alternate background/foreground starting with background and
scan the mask column by column (column-major), as COCO defines. Reading accepts both;
writing produces compressed strings.

References
----------
CAPTURE_FORMAT.md, "segmentation.json". Lin et al., "Microsoft COCO: Common Objects in
Context" (ECCV 2014), and the ``pycocotools.mask`` RLE format. Paper Sec. 4.1 (image
segmentation gives each object's mask and instance id).
"""

from __future__ import annotations

import warnings
from os import PathLike
from pathlib import Path

import numpy as np
from pycocotools import mask as coco_mask

from ..errors import InputError
from ..types import Instance, Segmentation
from .atomic import atomic_write_json

__all__ = ["read_segmentation", "write_segmentation", "segmentation_dict", "encode_mask",
           "decode_mask"]


def encode_mask(mask: np.ndarray) -> dict:
    """COCO compressed RLE ``{"size": [H, W], "counts": str}`` of a boolean H x W mask."""
    mask = np.asarray(mask)
    if mask.ndim != 2:
        raise ValueError(f"a mask must be 2-D (H, W), got shape {mask.shape}")
    rle = coco_mask.encode(np.asfortranarray(mask.astype(np.uint8)))
    return {"size": [int(mask.shape[0]), int(mask.shape[1])],
            "counts": rle["counts"].decode("ascii")}


def decode_mask(rle: dict, *, path: str | PathLike | None = None,
                where: str = "mask") -> np.ndarray:
    """Boolean H x W mask of a COCO RLE (compressed string or uncompressed counts).

    Raises
    ------
    InputError
        If the run lengths are negative or do not add up to H * W (checked before
        pycocotools decodes, since its C decoder does not bound-check the runs).
    """
    height, width = (int(v) for v in rle["size"])
    counts = rle["counts"]
    if isinstance(counts, str):
        runs = _runs_of_compressed(counts, path=path, where=where)
    else:
        runs = list(counts)
    if runs and min(runs) < 0:
        raise InputError(path, f"{where}.counts", expected="non-negative run lengths",
                         found=min(runs))
    if sum(runs) != height * width:
        raise InputError(path, f"{where}.counts",
                         expected=f"runs summing to H*W = {height * width}", found=sum(runs))
    if isinstance(counts, str):
        compressed = {"size": [height, width], "counts": counts.encode("ascii")}
    else:
        compressed = coco_mask.frPyObjects({"size": [height, width], "counts": runs},
                                           height, width)
    with warnings.catch_warnings():  # pycocotools' Cython __array__ predates NumPy 2
        warnings.simplefilter("ignore", DeprecationWarning)
        return coco_mask.decode(compressed).astype(bool)


def segmentation_dict(segmentation: Segmentation) -> dict:
    """The ``segmentation.json`` document: instances with compressed RLE masks."""
    instances = []
    for instance in segmentation.instances:
        instances.append({
            "id": int(instance.id),
            "label": str(instance.label),
            "score": float(instance.score),
            "mask": encode_mask(instance.mask),
        })
    return {"instances": instances}


def write_segmentation(path: str | PathLike, segmentation: Segmentation) -> Path:
    """Write ``segmentation.json`` (compressed RLE masks) atomically; return the path."""
    return atomic_write_json(path, segmentation_dict(segmentation))


def read_segmentation(
    path: str | PathLike, *, image_shape: tuple[int, int] | None = None
) -> Segmentation:
    """Read ``segmentation.json`` into a :class:`types.Segmentation`.

    Parameters
    ----------
    path : path-like
        The JSON file.
    image_shape : (int, int), optional
        (height, width) every mask must have (the camera image's size).

    Returns
    -------
    Segmentation
        Instances in file order, each mask a boolean (H, W) array.

    Raises
    ------
    InputError
        Missing file, invalid JSON, fields missing or of the wrong type (checked against
        ``schemas/segmentation.json``), a bad RLE, a mask size other than
        ``image_shape``, or two instances with one id.
    """
    from .capture import read_json_document  # capture.py imports this module

    path = Path(path)
    doc = read_json_document(path, "segmentation")
    instances, seen = [], set()
    for k, entry in enumerate(doc["instances"]):
        where = f"instances[{k}]"
        size = tuple(entry["mask"]["size"])
        if image_shape is not None and size != tuple(image_shape):
            raise InputError(path, f"{where}.mask.size", expected=f"{list(image_shape)} "
                             "(camera height, width)", found=list(size))
        if entry["id"] in seen:
            raise InputError(path, f"{where}.id", expected="unique instance ids",
                             found=f"{entry['id']} twice")
        seen.add(entry["id"])
        mask = decode_mask(entry["mask"], path=path, where=f"{where}.mask")
        instances.append(Instance(id=int(entry["id"]), label=entry["label"],
                                  score=float(entry["score"]), mask=mask))
    return Segmentation(instances=tuple(instances))


def _runs_of_compressed(text: str, *, path: str | PathLike | None, where: str) -> list[int]:
    """Run lengths of a COCO compressed RLE string (pycocotools ``rleFrString``).

    Each run is a little-endian base-32 number in characters ``48 + value`` (bit 0x20 =
    more characters follow, bit 0x10 of the last one = negative); from the third run on
    the value is a difference to the run two places before.
    """
    runs: list[int] = []
    position = 0
    while position < len(text):
        value, shift, more = 0, 0, True
        while more:
            if position >= len(text):
                raise InputError(path, f"{where}.counts", expected="a complete COCO RLE "
                                 "string", found="a string ending inside a number")
            code = ord(text[position]) - 48
            if not 0 <= code < 64:
                raise InputError(path, f"{where}.counts", expected="COCO RLE characters "
                                 "'0'..'o'", found=repr(text[position]))
            value |= (code & 0x1F) << shift
            more = bool(code & 0x20)
            position += 1
            shift += 5
            if not more and code & 0x10:
                value -= 1 << shift
        if len(runs) > 2:
            value += runs[-2]
        runs.append(value)
    return runs
