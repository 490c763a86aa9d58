"""Load a capture bundle (CAPTURE_FORMAT.md) into a validated :class:`types.Capture`.

A bundle is a directory with ``capture.json`` naming its parts: the radar data (an
MMWCAS ``radar/`` folder or an ``adc.npy`` cube), and optionally the camera model and
image, extrinsics, segmentation, monocular depth, lidar, ground truth and channel
calibration. Every JSON document is checked against its schema in
``metamoran/schemas/``; every array against the shape the contract gives. Bad input
raises :class:`metamoran.errors.InputError` naming the file, the field, and expected
against found.

References
----------
docs/CAPTURE_FORMAT.md (the project's copy of the contract). Paper Sec. 8
("Implementation and Evaluation"): radar, camera and lidar of one scene.
"""

from __future__ import annotations

import json
from importlib import resources
from os import PathLike
from pathlib import Path

import jsonschema
import numpy as np
from PIL import Image

from ..errors import InputError
from ..radar.array import AntennaArray, mmwcas_array
from ..radar.config import RadarConfig
from ..types import CameraModel, Capture, Extrinsics, ObjectTruth
from .json_fields import check_rotation, describe_json_value, read_json, short_json
from .mmwcas import open_mmwcas
from .segmentation import read_segmentation

__all__ = ["load_capture", "read_truth", "read_mono_depth", "read_lidar", "NpyFrames",
           "load_schema", "validate_json", "read_json_document"]

MANIFEST_NAME = "capture.json"
"""The file name of a bundle's manifest (CAPTURE_FORMAT.md, "Capture directory")."""

CAPTURE_FORMAT_NAME = "metamoran.capture"
"""``format`` of ``capture.json`` (CAPTURE_FORMAT.md)."""

CAPTURE_FORMAT_VERSION = 1
"""``version`` of ``capture.json`` this reader understands."""

DEFAULT_FRAME_INDEX = 1
"""Frame processed when ``radar.frame`` is absent: the TDA2's first frame is often bad."""



# --- JSON schemas -----------------------------------------------------------------------


def load_schema(name: str) -> dict:
    """The JSON Schema ``metamoran/schemas/<name>.json`` (capture, segmentation, truth,
    radar_calibration, result)."""
    text = resources.files("metamoran").joinpath("schemas", f"{name}.json").read_text()
    return json.loads(text)


def validate_json(doc: object, schema_name: str, *, path: str | PathLike | None) -> None:
    """Check ``doc`` against schema ``schema_name``; raise the most relevant violation.

    Raises
    ------
    InputError
        One line: the file, the JSON location (``camera.K[1]``), expected vs found.
    """
    validator = jsonschema.Draft202012Validator(load_schema(schema_name))
    error = jsonschema.exceptions.best_match(validator.iter_errors(doc))
    if error is not None:
        raise _schema_error(error, path)


def read_json_document(path: str | PathLike, schema_name: str) -> dict:
    """Read a JSON file and validate it against ``schema_name``."""
    path = Path(path)
    doc = read_json(path, f"{schema_name} file")
    validate_json(doc, schema_name, path=path)
    return doc


def _json_location(parts) -> str:
    text = ""
    for part in parts:
        text += f"[{part}]" if isinstance(part, int) else (f".{part}" if text else str(part))
    return text or "document"


def _schema_error(error: jsonschema.ValidationError, path) -> InputError:
    where = _json_location(error.absolute_path)
    kind, rule, value = error.validator, error.validator_value, error.instance
    if kind == "required":
        missing = next((k for k in rule if isinstance(value, dict) and k not in value), rule)
        name = f"{where}.{missing}" if error.absolute_path else str(missing)
        return InputError(path, name, expected="present", found="missing")
    if kind == "type":
        expected = " or ".join(rule) if isinstance(rule, list) else rule
        return InputError(path, where, expected=expected,
                          found=describe_json_value(value))
    if kind in ("minItems", "maxItems"):
        return InputError(path, where, expected=f"{'>=' if kind == 'minItems' else '<='} "
                          f"{rule} items", found=f"{len(value)} items")
    if kind in ("const", "enum"):
        return InputError(path, where, expected=short_json(rule), found=short_json(value))
    if kind == "additionalProperties" and rule is False and isinstance(value, dict):
        allowed = tuple(error.schema.get("properties", {}))
        unknown = next(k for k in value if k not in allowed)
        name = f"{where}.{unknown}" if error.absolute_path else str(unknown)
        return InputError(path, name, expected="one of the keys " + ", ".join(allowed),
                          found="an unknown key")
    if kind in ("minimum", "exclusiveMinimum", "maximum", "exclusiveMaximum"):
        sign = {"minimum": ">=", "exclusiveMinimum": ">", "maximum": "<=",
                "exclusiveMaximum": "<"}[kind]
        return InputError(path, where, expected=f"{sign} {rule}", found=short_json(value))
    return InputError(path, where, expected=f"{kind} {short_json(rule)}", found=short_json(value))


# --- adc.npy frames --------------------------------------------------------------------


class NpyFrames:
    """Frames of an ``adc.npy`` capture (a :class:`types.FrameSource`), memory-mapped.

    The file holds complex64 (frames, loops, chirp slot, rx, samples); ``frame(i)``
    returns (loops, tx, rx, samples) in TX-id order: TX ``t`` is slot
    ``slot_of_tx[t]`` where ``tx_order[slot] = t``. A frame is checked when it is read
    (the file stays memory-mapped): a NaN or infinite sample, which no ADC produces and
    which would spread through every FFT into wrong depths, is an :class:`InputError`.
    """

    def __init__(self, path: Path, data: np.ndarray, config: RadarConfig) -> None:
        self.path = path
        self.config = config
        self._data = data
        self._slot_of_tx = np.argsort(np.asarray(config.tx_order))

    @property
    def n_frames(self) -> int:
        return int(self._data.shape[0])

    def frame(self, index: int) -> np.ndarray:
        """Frame ``index``, complex64 (loops, tx, rx, samples), TX-id order."""
        if isinstance(index, bool) or not isinstance(index, int | np.integer):
            raise TypeError(f"frame index must be an integer, got {type(index).__name__}")
        if not 0 <= index < self.n_frames:
            raise InputError(self.path, "frame index", expected=f"0..{self.n_frames - 1}",
                             found=int(index))
        frame = np.ascontiguousarray(self._data[index][:, self._slot_of_tx])
        bad = frame.size - int(np.count_nonzero(np.isfinite(frame)))
        if bad:
            raise InputError(self.path, f"samples of frame {index}",
                             expected="finite complex values", found=f"{bad} NaN or infinite")
        return frame

    def __len__(self) -> int:
        return self.n_frames


def _open_adc_npy(path: Path, config: RadarConfig, n_rx: int) -> NpyFrames:
    if not path.is_file():
        raise InputError(path, "radar data (adc.npy)", expected="present", found="missing")
    data = _load_npy(path, "radar data (adc.npy)", mmap_mode="r")
    if data.dtype != np.complex64:
        raise InputError(path, "dtype", expected="complex64", found=data.dtype)
    expected = ("frames", config.n_loops, config.n_chirps_per_loop, n_rx, config.n_samples)
    if data.ndim != 5 or tuple(data.shape[1:]) != expected[1:]:
        raise InputError(path, "shape (frames, loops, tx, rx, samples)",
                         expected=f"(frames, {', '.join(str(e) for e in expected[1:])})",
                         found=tuple(data.shape))
    return NpyFrames(path, data, config)


def _check_tx_order_uses_array(config: RadarConfig, n_tx: int, path: Path) -> None:
    if sorted(config.tx_order) != list(range(n_tx)):
        raise InputError(path, "radar.config.tx_order",
                         expected=f"each of TX 0..{n_tx - 1} once (one chirp per TX per loop)",
                         found=list(config.tx_order))


# --- antenna positions given in capture.json --------------------------------------------

GRID_TOLERANCE_STEPS = 0.01
"""Largest distance of a virtual element (TX + RX) from its grid point, in grid steps,
for the positions to count as on the grid (this project's choice: 1 % of a lambda/2 step
is a phase error of at most 2 pi x 0.005 rad, 1.8 degrees, at end-fire)."""

POSITION_MERGE_TOLERANCE_M = 1e-6
"""Virtual coordinates closer than 1 µm are one position when the grid step is inferred:
far below any mmWave element spacing (lambda/2 = 1.95 mm at 76.8 GHz, REFERENCE.md §1)
and above the rounding of positions written with 7 or more decimals of a metre."""

MAX_GRID_SUBDIVISION = 8
"""The grid step is looked for among the smallest gap between distinct virtual coordinates
divided by 1 .. 8 (a layout whose closest elements are more than 8 steps apart is not
taken for a grid; this project's choice)."""


def _grid_coordinates_m(tx_m: np.ndarray, rx_m: np.ndarray) -> np.ndarray:
    """The coordinates that :attr:`AntennaArray.virtual_grid_index` divides by the step:
    virtual x from the leftmost element, and virtual z (elevation 0 is z = 0)."""
    virtual = tx_m[:, None, :] + rx_m[None, :, :]
    x, z = virtual[..., 0].ravel(), virtual[..., 2].ravel()
    return np.concatenate([x - x.min(), z])


def _off_grid_steps(coordinates_m: np.ndarray, step_m: float) -> float:
    """Largest distance of a coordinate from a multiple of ``step_m``, in steps."""
    ratio = coordinates_m / step_m
    return float(np.abs(ratio - np.rint(ratio)).max())


def _what_the_folder_is(path: Path) -> str:
    """A hint for a folder given as a capture that has no ``capture.json``: an mmWave
    Studio recording, or a folder of capture bundles; empty otherwise."""
    if not path.is_dir():
        return ""
    if any(path.glob("*.mmwave.json")):
        return (" (the folder is an mmWave Studio recording: 'metamoran bundle' makes a "
                "capture of it)")
    bundles = sorted(p.parent.name for p in path.glob("*/capture.json"))
    if len(bundles) == 1:
        return f" (the folder holds one capture bundle: give that, {path / bundles[0]})"
    if bundles:
        return (f" (the folder holds {len(bundles)} capture bundles, {bundles[0]}, ...: "
                f"give them, e.g. {path}/*/)")
    return ""


def _infer_grid_step_m(coordinates_m: np.ndarray) -> float | None:
    """The step of the regular grid that virtual coordinates lie on, or None.

    Parameters
    ----------
    coordinates_m : ndarray
        Virtual x (from the leftmost element) and z coordinates, metres.

    Returns
    -------
    float or None
        The largest step ``d`` with every coordinate within :data:`GRID_TOLERANCE_STEPS`
        of a multiple of ``d``, refined by least squares over all coordinates; None when
        the coordinates are all one point or on no grid.

    Notes
    -----
    Candidates are the smallest gap ``g`` between distinct coordinates (merged within
    :data:`POSITION_MERGE_TOLERANCE_M`) divided by k = 1 .. :data:`MAX_GRID_SUBDIVISION`:
    the grid's step divides every gap, and ``g`` itself for a gap-free ULA. For each, the
    integer index ``n = rint(c / d)`` of every coordinate gives ``d = sum(n c) /
    sum(n^2)``, which is then checked against the tolerance.
    """
    distinct = np.unique(coordinates_m)
    distinct = distinct[np.concatenate([[True], np.diff(distinct) > POSITION_MERGE_TOLERANCE_M])]
    if distinct.size < 2:
        return None
    smallest_gap_m = float(np.diff(distinct).min())
    for k in range(1, MAX_GRID_SUBDIVISION + 1):
        index = np.rint(coordinates_m / (smallest_gap_m / k))
        step_m = float(np.dot(index, coordinates_m) / np.dot(index, index))
        if _off_grid_steps(coordinates_m, step_m) <= GRID_TOLERANCE_STEPS:
            return step_m
    return None


def _array_from_positions(manifest: Path, where: dict, config: RadarConfig) -> AntennaArray:
    """The array of ``radar.config``'s positions; the step is ``element_spacing_m`` when
    given, else inferred from the positions; both must put every virtual element on the
    grid and give an azimuth ULA at elevation 0, as the pipeline beamforms over it."""
    tx_m = np.asarray(where["tx_positions_m"], dtype=float)
    rx_m = np.asarray(where["rx_positions_m"], dtype=float)
    coordinates_m = _grid_coordinates_m(tx_m, rx_m)
    what = "radar.config.tx_positions_m + rx_positions_m"
    if "element_spacing_m" in where:
        spacing_m = float(where["element_spacing_m"])
        off = _off_grid_steps(coordinates_m, spacing_m)
        if off > GRID_TOLERANCE_STEPS:
            inferred = _infer_grid_step_m(coordinates_m)
            raise InputError(
                manifest, "radar.config.element_spacing_m",
                expected="the grid step of the virtual positions (TX + RX)"
                         + ("" if inferred is None else f", {inferred:.7g} m"),
                found=f"{spacing_m:.7g} m (a virtual element {off:.2f} steps off its grid)")
    else:
        inferred = _infer_grid_step_m(coordinates_m)
        if inferred is None and np.ptp(coordinates_m) > POSITION_MERGE_TOLERANCE_M:
            raise InputError(manifest, what,
                             expected="virtual positions (TX + RX) on a regular grid",
                             found="no common step (positions in metres, x and z)")
        spacing_m = inferred if inferred is not None else 0.5 * config.wavelength_m
    array = AntennaArray(tx_positions_m=tx_m, rx_positions_m=rx_m, element_spacing_m=spacing_m)
    if not np.any(array.virtual_grid_index[..., 1] == 0):
        raise InputError(manifest, what, expected="virtual elements at elevation 0 (z = 0)",
                         found="none")
    try:
        array.azimuth_ula()
    except ValueError:
        raise InputError(manifest, what,
                         expected="a gap-free azimuth ULA at elevation 0 (needed for azimuth)",
                         found=f"gaps (grid step {spacing_m:.7g} m)") from None
    return array


# --- the manifest's parts -------------------------------------------------------------


def _resolve(root: Path, manifest: Path, relative: str, what: str) -> Path:
    path = root / relative
    if not path.exists():
        raise InputError(path, what, expected=f"present (named in {manifest.name})",
                         found="missing")
    return path


def _radar(root: Path, manifest: Path, radar: dict) -> tuple[RadarConfig, AntennaArray, object]:
    data_path = _resolve(root, manifest, radar["data"], "radar data")
    config, array = None, None
    if "config" in radar:
        where = radar["config"]
        config = RadarConfig.from_dict(where, path=manifest)
        if "tx_positions_m" in where and "rx_positions_m" in where:
            array = _array_from_positions(manifest, where, config)
    if data_path.suffix == ".npy":  # the schema requires config and positions here
        _check_tx_order_uses_array(config, array.n_tx, manifest)
        return config, array, _open_adc_npy(data_path, config, array.n_rx)
    if radar["board"] != "mmwcas":
        raise InputError(manifest, "radar.board", expected="mmwcas (for a radar/ folder)",
                         found=radar["board"])
    frames = open_mmwcas(data_path, config=config,
                         config_source=None if config is None else manifest)
    array = array if array is not None else mmwcas_array()
    n_rx = frames.shape[2]
    if array.n_rx != n_rx:
        raise InputError(manifest, "radar.config.rx_positions_m",
                         expected=f"{n_rx} RX (MMWCAS folder)", found=array.n_rx)
    _check_tx_order_uses_array(frames.config, array.n_tx, manifest)
    return frames.config, array, frames


def _camera(root: Path, manifest: Path, doc: dict) -> tuple[CameraModel, np.ndarray | None]:
    K = np.asarray(doc["K"], dtype=float)
    if not (np.allclose(K[2], [0.0, 0.0, 1.0]) and K[0, 0] > 0 and K[1, 1] > 0
            and K[1, 0] == 0):
        raise InputError(manifest, "camera.K",
                         expected="[[fx, s, cx], [0, fy, cy], [0, 0, 1]] with fx, fy > 0",
                         found=K.tolist())
    camera = CameraModel(K=K, dist=np.asarray(doc["dist"], dtype=float),
                         width=int(doc["width"]), height=int(doc["height"]))
    image = None
    if "image" in doc and (root / doc["image"]).exists():
        image = _read_image(root / doc["image"], camera)
    # a named image that is absent is a camera failure (CAPTURE_FORMAT.md: "image.png ...
    # optional: absent = camera failure"): the capture has a camera but no image
    return camera, image


def _read_image(path: Path, camera: CameraModel) -> np.ndarray:
    try:
        with Image.open(path) as picture:
            mode, size = picture.mode, picture.size
            if mode != "RGB":
                raise InputError(path, "image mode", expected="8-bit RGB", found=mode)
            if size != (camera.width, camera.height):
                raise InputError(path, "image size (width x height)",
                                 expected=f"{camera.width}x{camera.height} (camera)",
                                 found=f"{size[0]}x{size[1]}")
            return np.asarray(picture, dtype=np.uint8).copy()
    except OSError as exc:
        raise InputError(path, "image", expected="a readable PNG", found=str(exc)) from None


def _extrinsics(manifest: Path, doc: dict) -> Extrinsics:
    rotation = check_rotation(manifest, "extrinsics.R", np.asarray(doc["R"], dtype=float))
    return Extrinsics(rotation=rotation, translation_m=np.asarray(doc["t_m"], dtype=float))


NPY_MAGIC = b"\x93NUMPY"
"""First six bytes of every ``.npy`` file (NumPy's ``.npy`` format, NEP 1)."""


def _load_npy(path: Path, what: str, *, mmap_mode: str | None = None) -> np.ndarray:
    """``np.load`` without pickles; a file that is not a ``.npy`` array says so."""
    try:
        with path.open("rb") as handle:
            magic = handle.read(len(NPY_MAGIC))
    except OSError as exc:
        raise InputError(path, what, expected="a readable .npy file",
                         found=exc.strerror) from None
    if magic != NPY_MAGIC:
        raise InputError(path, what, expected="a .npy array",
                         found="not a .npy file (no NUMPY header)")
    try:
        return np.load(path, mmap_mode=mmap_mode, allow_pickle=False)
    except (ValueError, OSError, EOFError) as exc:
        found = "an object array (pickled data)" if "pickle" in str(exc) else str(exc)
        raise InputError(path, what, expected="a .npy array", found=found) from None


def read_mono_depth(path: str | PathLike, camera: CameraModel | None = None) -> np.ndarray:
    """Read and validate ``mono_depth.npy``: float32 (H, W) metres, NaN where unknown.

    Raises
    ------
    InputError
        Not a ``.npy`` array (or a pickle), not float32, not 2-D or not the camera's
        (height, width), or pixels that are negative, zero or infinite.
    """
    path = Path(path)
    depth = _load_npy(path, "monocular depth")
    if depth.dtype != np.float32:
        raise InputError(path, "monocular depth dtype", expected="float32", found=depth.dtype)
    expected = "2-D (H, W)" if camera is None else f"({camera.height}, {camera.width}) (camera)"
    if depth.ndim != 2 or (camera is not None and depth.shape != (camera.height, camera.width)):
        raise InputError(path, "monocular depth shape", expected=expected, found=depth.shape)
    kinds = {"negative": depth < 0, "zero": depth == 0, "infinite": np.isinf(depth)}
    kinds["negative"] &= ~kinds["infinite"]
    found = [f"{int(np.count_nonzero(mask))} {name}" for name, mask in kinds.items()
             if np.any(mask)]
    if found:
        raise InputError(path, "monocular depth values",
                         expected="finite metres > 0, or NaN where unknown",
                         found=", ".join(found) + " pixels")
    return depth


def read_lidar(path: str | PathLike) -> np.ndarray:
    """Read and validate ``lidar.npy``: float32 (N, 3) points in the radar frame.

    Raises
    ------
    InputError
        Not a ``.npy`` array (or a pickle), not float32 or not (N, 3).
    """
    path = Path(path)
    points = _load_npy(path, "lidar points")
    if points.dtype != np.float32:
        raise InputError(path, "lidar dtype", expected="float32", found=points.dtype)
    if points.ndim != 2 or points.shape[1] != 3:
        raise InputError(path, "lidar shape", expected="(N, 3)", found=points.shape)
    return points


_TRUTH_KEYS = ("id", "label", "depth_m", "los", "moving", "velocity_mps", "azimuth_deg")


def read_truth(path: str | PathLike) -> tuple[ObjectTruth, ...]:
    """Read and validate ``truth.json`` (schema ``truth``; other keys go to ``extra``).

    Raises
    ------
    InputError
        Missing file, invalid JSON, or an object without the contract's keys and types.
    """
    path = Path(path)
    doc = read_json_document(path, "truth")
    objects = []
    for entry in doc["objects"]:
        objects.append(ObjectTruth(
            id=int(entry["id"]), label=entry["label"], depth_m=float(entry["depth_m"]),
            los=bool(entry["los"]), moving=bool(entry["moving"]),
            velocity_mps=float(entry["velocity_mps"]),
            azimuth_deg=(float(entry["azimuth_deg"][0]), float(entry["azimuth_deg"][1])),
            extra={k: v for k, v in entry.items() if k not in _TRUTH_KEYS},
        ))
    return tuple(objects)


def _calibration(path: Path, board_source: str, board: str | None, array: AntennaArray):
    """The channel calibration, which must be for this capture's board (``board``, as
    ``board_source`` gives it) and array."""
    from .radar_calibration import read_radar_calibration  # calibration's module

    calibration = read_radar_calibration(path)
    if board is not None and calibration.board != board:
        raise InputError(path, "board", expected=f"{board!r} ({board_source})",
                         found=repr(calibration.board))
    table = np.shape(calibration.range_bin)
    if table != (array.n_tx, array.n_rx):
        raise InputError(path, "range_bin / peak_value (TX x RX)",
                         expected=f"{array.n_tx} x {array.n_rx} (the capture's array)",
                         found=f"{table[0]} x {table[1]}")
    return calibration


# --- the public reader ------------------------------------------------------------------


def load_capture(path: str | PathLike, *, truth: bool = True) -> Capture:
    """Load and validate a capture bundle.

    Parameters
    ----------
    path : path-like
        The capture directory, or its ``capture.json``.
    truth : bool, optional
        Read and validate ``truth.json`` (default). False: leave it unread and
        ``Capture.truth`` None, so that a missing or malformed ground truth cannot stop
        the pipeline (CAPTURE_FORMAT.md: truth.json is "used only for evaluation, never
        by the pipeline"). Evaluation keeps the default.

    Returns
    -------
    Capture
        Radar configuration, antenna array and lazy frames; optional parts (camera,
        image, extrinsics, segmentation, monocular depth, lidar, truth, calibration)
        are ``None`` when ``capture.json`` does not name them. ``image`` is also
        ``None`` when ``camera.image`` names a file that is absent (a camera failure);
        any other named file that is absent is an error.

    Raises
    ------
    InputError
        Any violation of CAPTURE_FORMAT.md: manifest fields missing or of the wrong type,
        a named file missing, radar files inconsistent (see
        :func:`metamoran.io.mmwcas.open_mmwcas`), ``radar.frame`` out of range, image
        not 8-bit RGB of the camera's size, depth not float32 (H, W) of the camera's
        size, lidar not float32 (N, 3), a rotation that is not one; ``radar.config``
        positions on no regular grid (or off the grid of ``element_spacing_m``), or whose
        elevation-0 row is not a gap-free azimuth ULA; a radar calibration whose
        ``board`` is not ``radar.board`` or whose tables are not the array's TX x RX.

    Notes
    -----
    For an MMWCAS ``radar/`` folder the configuration comes from its ``*.mmwave.json``
    and the array is :func:`metamoran.radar.array.mmwcas_array`. For ``adc.npy`` both
    come from ``radar.config``; the cube's TX axis is in chirp-slot order there and is
    returned in TX-id order by ``frames.frame``. Radar data stay memory-mapped. Without
    ``radar.config.element_spacing_m`` the array's grid step is inferred from its
    positions (:func:`_infer_grid_step_m`), not taken from the chirp's wavelength: the
    positions are in metres, and the layout's grid is a property of the board (the
    cascade's is lambda/2 at 76.8 GHz, REFERENCE.md §1).
    """
    path = Path(path)
    manifest = path / MANIFEST_NAME if path.is_dir() else path
    if not manifest.is_file():
        raise InputError(manifest, "capture manifest", expected="capture.json",
                         found=f"missing{_what_the_folder_is(path)}")
    root = manifest.parent
    doc = read_json_document(manifest, "capture")
    config, array, frames = _radar(root, manifest, doc["radar"])
    frame_index = int(doc["radar"].get("frame", DEFAULT_FRAME_INDEX))
    if not 0 <= frame_index < frames.n_frames:
        raise InputError(manifest, "radar.frame", expected=f"0..{frames.n_frames - 1}",
                         found=frame_index)
    camera = image = None
    if "camera" in doc:
        camera, image = _camera(root, manifest, doc["camera"])
    parts: dict[str, object] = {}
    if "extrinsics" in doc:
        parts["extrinsics"] = _extrinsics(manifest, doc["extrinsics"])
    if "segmentation" in doc:
        seg_path = _resolve(root, manifest, doc["segmentation"], "segmentation")
        shape = None if camera is None else (camera.height, camera.width)
        parts["segmentation"] = read_segmentation(seg_path, image_shape=shape)
    if "mono_depth" in doc:
        parts["mono_depth_m"] = read_mono_depth(
            _resolve(root, manifest, doc["mono_depth"], "monocular depth"), camera)
    if "lidar" in doc:
        parts["lidar_m"] = read_lidar(_resolve(root, manifest, doc["lidar"], "lidar points"))
    if truth and "truth" in doc:
        parts["truth"] = read_truth(_resolve(root, manifest, doc["truth"], "truth"))
    if "calibration" in doc["radar"]:
        parts["calibration"] = _calibration(
            _resolve(root, manifest, doc["radar"]["calibration"], "radar calibration"),
            f"radar.board of {manifest.name}", doc["radar"].get("board"), array)
    return Capture(root=root, config=config, array=array, frames=frames,
                   frame_index=frame_index, camera=camera, image=image, **parts)
