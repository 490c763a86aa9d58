"""Write a complete capture bundle exactly as CAPTURE_FORMAT.md lays it out.

:func:`write_capture_bundle` is what the simulator and test fixtures call: it writes the
radar data (an MMWCAS ``radar/`` folder, or ``adc.npy``), ``capture.json`` and every
optional part into a temporary directory and renames it into place
(:func:`metamoran.io.atomic.atomic_directory`), so a bundle is either complete or
absent. :func:`metamoran.io.capture.load_capture` reads it back.

References
----------
docs/CAPTURE_FORMAT.md, "Capture directory". Paper Sec. 8 (radar, camera, lidar).
"""

from __future__ import annotations

from collections.abc import Sequence
from os import PathLike
from pathlib import Path

import numpy as np
from PIL import Image

from ..radar.array import AntennaArray, mmwcas_array
from ..radar.config import RadarConfig
from ..types import CameraModel, Extrinsics, ObjectTruth, RadarCalibration, Segmentation
from .atomic import atomic_directory, atomic_save_npy, atomic_write_json
from .capture import CAPTURE_FORMAT_NAME, CAPTURE_FORMAT_VERSION, MANIFEST_NAME, validate_json
from .mmwcas import write_mmwcas
from .segmentation import write_segmentation

__all__ = ["write_capture_bundle", "capture_json_dict", "truth_json_dict", "FILE_NAMES"]

FILE_NAMES = {
    "radar": "radar",
    "adc": "adc.npy",
    "image": "image.png",
    "segmentation": "segmentation.json",
    "mono_depth": "mono_depth.npy",
    "lidar": "lidar.npy",
    "truth": "truth.json",
    "calibration": "radar_calibration.json",
}
"""File names inside a bundle (CAPTURE_FORMAT.md, "Capture directory")."""

def check_bundle_replaceable(out_dir: str | PathLike) -> Path:
    """Check, before any work, that writing a bundle to ``out_dir`` loses nothing.

    An absent or empty folder, or one holding only a bundle's own files
    (:data:`FILE_NAMES`, ``capture.json``: an earlier bundle there, e.g. the same scene
    simulated again), may be replaced. Anything else in it (a user's notes, the
    ``result.json`` and figures of ``metamoran run CAPTURE --out CAPTURE``) would be
    lost with the folder, so it is refused.

    Returns
    -------
    Path
        ``out_dir`` made absolute (:func:`~metamoran.io.atomic.check_output_directory`).

    Raises
    ------
    InputError
        If ``out_dir`` holds files that are not a bundle's, naming them; or as
        :func:`~metamoran.io.atomic.check_output_directory`.
    """
    from ..errors import InputError
    from .atomic import check_output_directory

    final = check_output_directory(out_dir)
    if not final.is_dir():
        return final
    own = {*FILE_NAMES.values(), MANIFEST_NAME}
    foreign = sorted(entry.name for entry in final.iterdir() if entry.name not in own)
    if foreign:
        shown = ", ".join(foreign[:4]) + (f", ... ({len(foreign)} in all)"
                                          if len(foreign) > 4 else "")
        raise InputError(final, "existing folder of the bundle", expected="absent or only "
                         "a capture bundle's files (it is replaced)",
                         found=f"also {shown}: move them or write the bundle elsewhere")
    return final


def truth_json_dict(truth: Sequence[ObjectTruth]) -> dict:
    """The ``truth.json`` document; each object's ``extra`` keys are written beside the
    contract's (they may not shadow them)."""
    objects = []
    for item in truth:
        entry = {
            "id": int(item.id), "label": str(item.label), "depth_m": float(item.depth_m),
            "los": bool(item.los), "moving": bool(item.moving),
            "velocity_mps": float(item.velocity_mps),
            "azimuth_deg": [float(item.azimuth_deg[0]), float(item.azimuth_deg[1])],
        }
        clash = sorted(set(item.extra) & set(entry))
        if clash:
            raise ValueError(f"ObjectTruth.extra may not redefine {clash}")
        entry.update(item.extra)
        objects.append(entry)
    return {"objects": objects}


def _camera_dict(camera: CameraModel, *, with_image: bool) -> dict:
    doc = {}
    if with_image:
        doc["image"] = FILE_NAMES["image"]
    doc.update({
        "width": int(camera.width), "height": int(camera.height),
        "K": np.asarray(camera.K, dtype=float).tolist(),
        "dist": np.asarray(camera.dist, dtype=float).reshape(-1).tolist(),
    })
    return doc


def _radar_config_dict(config: RadarConfig, array: AntennaArray) -> dict:
    doc = config.to_dict()
    doc["tx_positions_m"] = np.asarray(array.tx_positions_m, dtype=float).tolist()
    doc["rx_positions_m"] = np.asarray(array.rx_positions_m, dtype=float).tolist()
    doc["element_spacing_m"] = float(array.element_spacing_m)
    return doc


def capture_json_dict(
    *,
    config: RadarConfig,
    array: AntennaArray | None = None,
    adc_npy: bool = False,
    frame_index: int = 1,
    camera: CameraModel | None = None,
    has_image: bool = False,
    extrinsics: Extrinsics | None = None,
    has_segmentation: bool = False,
    has_mono_depth: bool = False,
    has_lidar: bool = False,
    has_truth: bool = False,
    has_calibration: bool = False,
) -> dict:
    """The ``capture.json`` manifest of a bundle written by :func:`write_capture_bundle`.

    Parameters
    ----------
    config : RadarConfig
        Written into ``radar.config`` for ``adc.npy`` bundles (with the array).
    array : AntennaArray, optional
        Needed for ``adc.npy`` bundles (default :func:`mmwcas_array`).
    adc_npy : bool
        ``radar.data`` is ``adc.npy`` instead of the ``radar/`` folder.
    frame_index : int
        ``radar.frame``.
    camera, extrinsics : optional
        Written as the ``camera`` and ``extrinsics`` blocks.
    has_image, has_segmentation, has_mono_depth, has_lidar, has_truth, has_calibration
        Which optional files the bundle holds (their names are :data:`FILE_NAMES`).

    Returns
    -------
    dict
        Valid against ``schemas/capture.json``.
    """
    if has_image and camera is None:
        raise ValueError("an image needs a camera model")
    data = FILE_NAMES["adc"] if adc_npy else FILE_NAMES["radar"] + "/"
    radar: dict = {"board": "mmwcas", "data": data, "frame": int(frame_index)}
    if adc_npy:
        radar["config"] = _radar_config_dict(config, array or mmwcas_array())
    if has_calibration:
        radar["calibration"] = FILE_NAMES["calibration"]
    doc: dict = {"format": CAPTURE_FORMAT_NAME, "version": CAPTURE_FORMAT_VERSION,
                 "radar": radar}
    if camera is not None:
        doc["camera"] = _camera_dict(camera, with_image=has_image)
    if extrinsics is not None:
        doc["extrinsics"] = {
            "R": np.asarray(extrinsics.rotation, dtype=float).tolist(),
            "t_m": np.asarray(extrinsics.translation_m, dtype=float).reshape(-1).tolist(),
        }
    for key, present in (("segmentation", has_segmentation), ("mono_depth", has_mono_depth),
                         ("lidar", has_lidar), ("truth", has_truth)):
        if present:
            doc[key] = FILE_NAMES[key]
    return doc


def _check_image(image: np.ndarray, camera: CameraModel) -> np.ndarray:
    image = np.asarray(image)
    if image.dtype != np.uint8 or image.shape != (camera.height, camera.width, 3):
        raise ValueError(
            f"image must be uint8 ({camera.height}, {camera.width}, 3) to match the camera, "
            f"got {image.dtype} {image.shape}"
        )
    return image


def _adc_cube_in_slot_order(frames: np.ndarray, config: RadarConfig,
                            array: AntennaArray) -> np.ndarray:
    cube = np.asarray(frames)
    expected = (config.n_loops, config.n_chirps_per_loop, array.n_rx, config.n_samples)
    if cube.ndim != 5 or cube.shape[1:] != expected:
        raise ValueError(f"frames must have shape (n_frames, {expected[0]}, {expected[1]}, "
                         f"{expected[2]}, {expected[3]}), got {cube.shape}")
    if sorted(config.tx_order) != list(range(array.n_tx)):
        raise ValueError(f"tx_order must use each of TX 0..{array.n_tx - 1} once, "
                         f"got {config.tx_order}")
    if not np.all(np.isfinite(cube)):
        raise ValueError("frames must be finite (the reader refuses NaN or infinite samples)")
    # slot k holds TX tx_order[k] (CAPTURE_FORMAT.md: adc.npy TX axis in chirp-slot order)
    return np.ascontiguousarray(cube[:, :, list(config.tx_order)], dtype=np.complex64)


def write_capture_bundle(
    out_dir: str | PathLike,
    *,
    config: RadarConfig,
    frames: object,
    array: AntennaArray | None = None,
    camera: CameraModel | None = None,
    image: np.ndarray | None = None,
    extrinsics: Extrinsics | None = None,
    segmentation: Segmentation | None = None,
    mono_depth_m: np.ndarray | None = None,
    lidar_m: np.ndarray | None = None,
    truth: Sequence[ObjectTruth] | None = None,
    calibration: RadarCalibration | None = None,
    frame_index: int = 1,
    adc_npy: bool = False,
) -> Path:
    """Write a capture bundle (CAPTURE_FORMAT.md) atomically.

    Parameters
    ----------
    out_dir : path-like
        The bundle directory; replaced only once the new bundle is complete, and only
        when it holds nothing but a bundle's files (:func:`check_bundle_replaceable`).
    config : RadarConfig
        The radar configuration.
    frames : ndarray or tuple
        (n_frames, loops, tx, rx, samples) in TX-id order. MMWCAS form (default):
        int16-valued complex, int16 (I, Q) pairs or an (I, Q) tuple, rx = 16, as
        :func:`metamoran.io.mmwcas.write_mmwcas` takes. ``adc_npy=True``: any complex
        values, stored as complex64 in chirp-slot order.
    array : AntennaArray, optional
        Antenna layout for ``adc.npy`` (default :func:`mmwcas_array`); an MMWCAS folder
        always implies :func:`mmwcas_array`, so another array is refused there.
    camera : CameraModel, optional
        Camera model; without ``image`` it describes a camera that failed.
    image : ndarray of uint8, shape (height, width, 3), optional
        Written as ``image.png``.
    extrinsics : Extrinsics, optional
        Camera-to-radar transform.
    segmentation : Segmentation, optional
        Written as ``segmentation.json`` (compressed RLE).
    mono_depth_m : ndarray, shape (height, width), optional
        Written as float32 ``mono_depth.npy``.
    lidar_m : ndarray, shape (N, 3), optional
        Written as float32 ``lidar.npy`` (radar frame).
    truth : sequence of ObjectTruth, optional
        Written as ``truth.json``.
    calibration : RadarCalibration, optional
        Written as ``radar_calibration.json`` by
        :func:`metamoran.io.radar_calibration.write_radar_calibration`.
    frame_index : int
        ``radar.frame``, the frame to process; must exist.
    adc_npy : bool
        Write ``adc.npy`` instead of the MMWCAS ``radar/`` folder.

    Returns
    -------
    Path
        ``out_dir``.
    """
    out_dir = Path(out_dir)
    if image is not None and camera is None:
        raise ValueError("an image needs a camera model")
    if not adc_npy and array is not None and not _same_array(array, mmwcas_array()):
        raise ValueError("an MMWCAS radar/ folder implies mmwcas_array(); use adc_npy=True "
                         "for another antenna layout")
    n_frames = _n_frames(frames)
    if not 0 <= frame_index < n_frames:
        raise ValueError(f"frame_index {frame_index} is not in 0..{n_frames - 1}")
    if camera is not None and mono_depth_m is not None:
        if np.shape(mono_depth_m) != (camera.height, camera.width):
            raise ValueError(f"mono_depth_m must have shape ({camera.height}, {camera.width})"
                             f", got {np.shape(mono_depth_m)}")
    if lidar_m is not None and (np.ndim(lidar_m) != 2 or np.shape(lidar_m)[1] != 3):
        raise ValueError(f"lidar_m must have shape (N, 3), got {np.shape(lidar_m)}")
    manifest = capture_json_dict(
        config=config, array=array, adc_npy=adc_npy, frame_index=frame_index, camera=camera,
        has_image=image is not None, extrinsics=extrinsics,
        has_segmentation=segmentation is not None, has_mono_depth=mono_depth_m is not None,
        has_lidar=lidar_m is not None, has_truth=truth is not None,
        has_calibration=calibration is not None,
    )
    validate_json(manifest, "capture", path=out_dir / MANIFEST_NAME)
    check_bundle_replaceable(out_dir)
    with atomic_directory(out_dir) as tmp:
        if adc_npy:
            cube = _adc_cube_in_slot_order(frames, config, array or mmwcas_array())
            atomic_save_npy(tmp / FILE_NAMES["adc"], cube)
        else:
            write_mmwcas(tmp / FILE_NAMES["radar"], frames, config)
        if image is not None:
            Image.fromarray(_check_image(image, camera), mode="RGB").save(
                tmp / FILE_NAMES["image"], format="PNG")
        if segmentation is not None:
            write_segmentation(tmp / FILE_NAMES["segmentation"], segmentation)
        if mono_depth_m is not None:
            atomic_save_npy(tmp / FILE_NAMES["mono_depth"],
                            np.asarray(mono_depth_m, dtype=np.float32))
        if lidar_m is not None:
            atomic_save_npy(tmp / FILE_NAMES["lidar"], np.asarray(lidar_m, dtype=np.float32))
        if truth is not None:
            atomic_write_json(tmp / FILE_NAMES["truth"], truth_json_dict(truth))
        if calibration is not None:
            from .radar_calibration import write_radar_calibration  # calibration's module

            write_radar_calibration(tmp / FILE_NAMES["calibration"], calibration)
        atomic_write_json(tmp / MANIFEST_NAME, manifest)
    return out_dir


def _n_frames(frames: object) -> int:
    if isinstance(frames, tuple) and len(frames) == 2:
        return int(np.shape(frames[0])[0])
    return int(np.shape(frames)[0])


def _same_array(a: AntennaArray, b: AntennaArray) -> bool:
    return (a.tx_positions_m.shape == b.tx_positions_m.shape
            and a.rx_positions_m.shape == b.rx_positions_m.shape
            and np.allclose(a.tx_positions_m, b.tx_positions_m, rtol=0, atol=1e-9)
            and np.allclose(a.rx_positions_m, b.rx_positions_m, rtol=0, atol=1e-9))
