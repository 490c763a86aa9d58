"""Assemble a capture bundle from what a real rig records (``metamoran bundle``).

A rig leaves an mmWave Studio MMWCAS folder, a camera frame, and the files of
``metamoran calibrate`` (camera intrinsics, radar-camera extrinsics, the radar channel
calibration). :func:`assemble_capture` checks each of them against the contract, with
the same readers :func:`metamoran.io.capture.load_capture` uses, so that a bad input is
refused by name before anything is written; then it writes the bundle CAPTURE_FORMAT.md
lays out (the recorder's files unchanged under ``radar/``, ``capture.json`` written for
them) into a temporary folder, loads it back with :func:`load_capture`, and only then
renames it into place.

References
----------
docs/CAPTURE_FORMAT.md, "Capture directory". docs/calibration.md (where the camera,
extrinsics and radar calibration files come from). Paper Sec. 8 ("Implementation and Evaluation").
"""

from __future__ import annotations

import errno
import os
import re
import shutil
from os import PathLike
from pathlib import Path

from PIL import Image

from ..errors import InputError
from ..radar.array import mmwcas_array
from ..radar.config import read_mmwave_json
from ..types import CameraModel, Extrinsics
from .atomic import atomic_directory, atomic_write_json, check_output_directory
from .bundle import FILE_NAMES, capture_json_dict
from .capture import (
    _calibration,
    load_capture,
    read_lidar,
    read_mono_depth,
    read_truth,
    validate_json,
)
from .mmwcas import mmwcas_files, open_mmwcas
from .segmentation import read_segmentation

__all__ = ["assemble_capture"]

_CONVERTIBLE_IMAGE_MODES = ("RGB", "RGBA", "L", "LA", "P", "PA")
"""Pillow modes of a camera frame that become 8-bit RGB without a choice of scale
(CAPTURE_FORMAT.md: ``image.png`` is 8-bit RGB): 8-bit colour, greyscale or palette, an
alpha channel dropped (a camera frame has no meaningful alpha). A 16-bit or float frame
is refused: its scaling to 8 bits would be a guess."""

_DEEP_SAMPLES = re.compile(r";(16|32)")
"""A Pillow raw mode of 16- or 32-bit samples (``RGB;16B``): Pillow opens a 16-bit RGB
PNG or TIFF as mode ``RGB``, keeping only the high bytes."""


def assemble_capture(
    out_dir: str | PathLike,
    *,
    radar_dir: str | PathLike,
    mmwave_json: str | PathLike | None = None,
    frame_index: int = 1,
    camera: CameraModel | None = None,
    image: str | PathLike | None = None,
    extrinsics: Extrinsics | None = None,
    radar_calibration: str | PathLike | None = None,
    segmentation: str | PathLike | None = None,
    mono_depth: str | PathLike | None = None,
    lidar: str | PathLike | None = None,
    truth: str | PathLike | None = None,
    link: bool = False,
) -> Path:
    """Write a capture bundle around a recorded MMWCAS capture.

    Parameters
    ----------
    out_dir : path-like
        The bundle to create: absent or an empty folder (an existing capture is never
        replaced).
    radar_dir : path-like
        The mmWave Studio capture folder (chip data and index files and one
        ``*.mmwave.json``); its capture files are copied, unchanged, into ``radar/``.
    mmwave_json : path-like, optional
        The recording's ``*.mmwave.json`` when it is kept outside ``radar_dir`` (or the
        folder holds several): copied into ``radar/`` instead of the folder's own.
    frame_index : int
        ``radar.frame``, the 0-based frame the pipeline processes (default 1: the first
        frame a TDA2 card records is often bad); it must exist.
    camera : CameraModel, optional
        Intrinsics and image size (``metamoran calibrate camera``'s ``camera.json``).
        Without ``image`` the bundle describes a camera that failed.
    image : path-like, optional
        The camera frame, any format Pillow reads, of the camera's size. An 8-bit RGB
        PNG is copied byte for byte; greyscale, palette or other formats are converted
        to an 8-bit RGB PNG.
    extrinsics : Extrinsics, optional
        Camera-to-radar transform (``metamoran calibrate extrinsics``).
    radar_calibration : path-like, optional
        ``radar_calibration.json`` (``metamoran calibrate radar``); it must be for the
        MMWCAS board's 12 x 16 channels.
    segmentation, mono_depth, lidar, truth : path-like, optional
        ``segmentation.json``, ``mono_depth.npy``, ``lidar.npy`` and ``truth.json``,
        copied unchanged once valid (masks and depth of the camera's size).
    link : bool
        Hard-link the radar files instead of copying them (no second copy of a
        multi-gigabyte capture; the bundle must be on the recording's file system).

    Returns
    -------
    Path
        ``out_dir``, absolute.

    Raises
    ------
    InputError
        A part that breaks the contract (named, expected against found, by the reader
        :func:`~metamoran.io.capture.load_capture` uses for it); an image without a
        camera or of another size; ``frame_index`` not a recorded frame; ``out_dir``
        not empty; ``link`` across file systems. Nothing is written then.

    Notes
    -----
    The result is what :func:`~metamoran.io.capture.load_capture` reads: the bundle is
    loaded back from its temporary folder before it is renamed into place.
    """
    radar_dir = Path(radar_dir)
    if mmwave_json is None:
        frames = open_mmwcas(radar_dir)
    else:
        mmwave_json = Path(mmwave_json)
        frames = open_mmwcas(radar_dir, config=read_mmwave_json(mmwave_json),
                             config_source=mmwave_json)
    if not 0 <= frame_index < frames.n_frames:
        raise InputError(radar_dir, "frame to process", expected=f"0..{frames.n_frames - 1} "
                         "(the recorded frames)", found=frame_index)
    if image is not None and camera is None:
        raise InputError(image, "camera frame", expected="a camera model (camera.json) "
                         "for it", found="none")
    convert_image = None if image is None else _image_conversion(Path(image), camera)
    copies = _checked_copies(camera, radar_calibration=radar_calibration,
                             segmentation=segmentation, mono_depth=mono_depth, lidar=lidar,
                             truth=truth)
    final = _empty_output(out_dir, radar_dir)
    manifest = capture_json_dict(
        config=frames.config, frame_index=frame_index, camera=camera,
        has_image=image is not None, extrinsics=extrinsics,
        has_segmentation=segmentation is not None, has_mono_depth=mono_depth is not None,
        has_lidar=lidar is not None, has_truth=truth is not None,
        has_calibration=radar_calibration is not None,
    )
    validate_json(manifest, "capture", path=final / "capture.json")
    with atomic_directory(final) as tmp:
        _place_radar_files(radar_dir, tmp / FILE_NAMES["radar"], mmwave_json=mmwave_json,
                           link=link)
        if image is not None:
            _place_image(Path(image), tmp / FILE_NAMES["image"], convert=convert_image)
        for key, source in copies.items():
            shutil.copyfile(source, tmp / FILE_NAMES[key])
        atomic_write_json(tmp / "capture.json", manifest)
        load_capture(tmp)
    return final


def _image_conversion(path: Path, camera: CameraModel) -> bool:
    """Whether the camera frame must be converted (False: an 8-bit RGB PNG, copied)."""
    try:
        with Image.open(path) as picture:
            fmt, mode, size = picture.format, picture.mode, picture.size
            raw_mode = _raw_mode(picture)
    except OSError as exc:
        raise InputError(path, "camera frame", expected="an image file Pillow reads",
                         found=str(exc)) from None
    deep = _DEEP_SAMPLES.search(raw_mode)
    if mode not in _CONVERTIBLE_IMAGE_MODES or deep:
        raise InputError(path, "camera frame mode",
                         expected="8-bit RGB, RGBA, greyscale (L, LA) or palette (P, PA)",
                         found=f"{mode}, {deep.group(1)}-bit samples" if deep else mode)
    if size != (camera.width, camera.height):
        raise InputError(path, "camera frame size (width x height)",
                         expected=f"{camera.width}x{camera.height} (camera)",
                         found=f"{size[0]}x{size[1]}")
    return not (fmt == "PNG" and mode == "RGB")


def _raw_mode(picture: Image.Image) -> str:
    """The samples' layout in the file (``RGB;16B``), from its first tile ('' if none)."""
    if not picture.tile:
        return ""
    args = picture.tile[0][3]  # (codec, extents, offset, args): args is or starts with it
    raw = args[0] if isinstance(args, tuple) and args else args
    return raw if isinstance(raw, str) else ""


def _checked_copies(camera: CameraModel | None, **sources) -> dict[str, Path]:
    """The optional files, each validated by its contract reader, under their bundle keys."""
    shape = None if camera is None else (camera.height, camera.width)
    checks = {
        "radar_calibration": lambda p: _calibration(p, "an MMWCAS capture", "mmwcas",
                                                    mmwcas_array()),
        "segmentation": lambda p: read_segmentation(p, image_shape=shape),
        "mono_depth": lambda p: read_mono_depth(p, camera),
        "lidar": read_lidar,
        "truth": read_truth,
    }
    copies = {}
    for key, source in sources.items():
        if source is None:
            continue
        source = Path(source)
        if not source.is_file():
            raise InputError(source, key.replace("_", " "), expected="a file",
                             found="missing" if not source.exists() else "a folder")
        checks[key](source)
        copies["calibration" if key == "radar_calibration" else key] = source
    return copies


def _empty_output(out_dir: str | PathLike, radar_dir: Path) -> Path:
    """``out_dir`` checked: absent or empty, and not inside the recording."""
    final = check_output_directory(out_dir)
    if final.is_dir() and any(final.iterdir()):
        raise InputError(final, "output capture folder", expected="absent or empty",
                         found=f"{sum(1 for _ in final.iterdir())} entries")
    recording = radar_dir.resolve()
    if final == recording or recording in final.parents:
        raise InputError(final, "output capture folder",
                         expected="outside the recording", found=f"inside {recording}")
    return final


def _place_radar_files(radar_dir: Path, target: Path, *, mmwave_json: Path | None,
                       link: bool) -> None:
    target.mkdir()
    sources = mmwcas_files(radar_dir, with_config=mmwave_json is None)
    if mmwave_json is not None:  # readers look for *.mmwave.json in the folder
        name = mmwave_json.name
        name = name if name.endswith(".mmwave.json") else f"{mmwave_json.stem}.mmwave.json"
        shutil.copyfile(mmwave_json, target / name)
    for source in sources:
        destination = target / source.name
        if not link:
            shutil.copyfile(source, destination)
            continue
        try:
            os.link(source, destination)
        except OSError as exc:
            if exc.errno not in (errno.EXDEV, errno.EPERM, errno.EMLINK):
                raise
            raise InputError(source, "hard link into the bundle",
                             expected="the bundle on the recording's file system "
                             "(or no --link, to copy)", found=exc.strerror) from None


def _place_image(source: Path, destination: Path, *, convert: bool) -> None:
    if not convert:
        shutil.copyfile(source, destination)
        return
    with Image.open(source) as picture:
        picture.convert("RGB").save(destination, format="PNG")
