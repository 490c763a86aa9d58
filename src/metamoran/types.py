"""Typed records that flow from a capture bundle into the pipeline.

Readers in :mod:`metamoran.io` build these; nothing downstream reads files. Arrays are
numpy; angles are radians, lengths metres (CAPTURE_FORMAT.md, "Coordinate frames").
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol

import numpy as np

from .errors import InputError
from .radar.array import AntennaArray
from .radar.config import RadarConfig

__all__ = [
    "CameraModel",
    "Extrinsics",
    "Instance",
    "Segmentation",
    "ObjectTruth",
    "RadarCalibration",
    "FrameSource",
    "Capture",
    "OBJECT_LABELS",
    "CLUTTER_LABELS",
]

OBJECT_LABELS = ("car", "person", "stop sign")
"""Labels of objects of interest (CAPTURE_FORMAT.md, segmentation)."""

CLUTTER_LABELS = ("building", "fence", "pole", "wall", "train")
"""Labels treated as strong clutter, besides out-of-interest car/person instances."""


@dataclass(frozen=True)
class CameraModel:
    """Pinhole camera with OpenCV distortion (k1, k2, p1, p2, k3).

    ``K`` maps camera coordinates (OpenCV: x right, y down, z forward) to pixels with
    (0, 0) the centre of the top-left pixel.
    """

    K: np.ndarray
    dist: np.ndarray
    width: int
    height: int


@dataclass(frozen=True)
class Extrinsics:
    """Rigid transform camera -> radar: ``p_radar = rotation @ p_cam + translation_m``."""

    rotation: np.ndarray
    translation_m: np.ndarray

    def camera_to_radar(self, points_cam_m: np.ndarray) -> np.ndarray:
        """Map (..., 3) camera-frame points to the radar frame."""
        return points_cam_m @ self.rotation.T + self.translation_m

    def radar_to_camera(self, points_radar_m: np.ndarray) -> np.ndarray:
        """Map (..., 3) radar-frame points to the camera frame."""
        return (points_radar_m - self.translation_m) @ self.rotation


@dataclass(frozen=True)
class Instance:
    """One segmented instance: its id, label, score and boolean H x W mask."""

    id: int
    label: str
    score: float
    mask: np.ndarray


@dataclass(frozen=True)
class Segmentation:
    instances: tuple[Instance, ...] = ()


@dataclass(frozen=True)
class ObjectTruth:
    """Ground truth of one object of interest (``truth.json``; evaluation only)."""

    id: int
    label: str
    depth_m: float
    los: bool
    moving: bool
    velocity_mps: float
    azimuth_deg: tuple[float, float]
    extra: dict = field(default_factory=dict)


@dataclass(frozen=True)
class RadarCalibration:
    """TI channel calibration (``radar_calibration.json``; CAPTURE_FORMAT.md).

    ``range_bin`` (12, 16) int, 0-based bins of the ``interp``-times zero-padded FFT;
    ``peak_value`` (12, 16) complex; rows TX1..TX12, columns RX1..RX16 (device order).
    ``reference`` is the (tx, rx) 0-based reference channel.
    """

    slope_hz_per_s: float
    sample_rate_hz: float
    target_range_m: float
    interp: int
    reference: tuple[int, int]
    range_bin: np.ndarray
    peak_value: np.ndarray
    board: str = "mmwcas"
    n_samples: int | None = None  # ADC samples per chirp of the calibration capture


class FrameSource(Protocol):
    """Lazy access to the frames of one capture, each a complex64 cube
    (loops, tx, rx, samples) with TX in TX-id order (not chirp order)."""

    @property
    def n_frames(self) -> int: ...

    def frame(self, index: int) -> np.ndarray: ...


@dataclass(frozen=True)
class Capture:
    """Everything one capture bundle holds, validated (CAPTURE_FORMAT.md)."""

    root: Path
    config: RadarConfig
    array: AntennaArray
    frames: FrameSource
    frame_index: int = 1
    camera: CameraModel | None = None
    image: np.ndarray | None = None
    extrinsics: Extrinsics | None = None
    segmentation: Segmentation | None = None
    mono_depth_m: np.ndarray | None = None
    lidar_m: np.ndarray | None = None
    truth: tuple[ObjectTruth, ...] | None = None
    calibration: RadarCalibration | None = None

    def radar_cube(self) -> np.ndarray:
        """The selected frame, complex64 (loops, tx, rx, samples), TX-id order."""
        return self.frames.frame(self.frame_index)

    def radar_cubes(self, n_frames: int) -> np.ndarray:
        """``n_frames`` consecutive frames from the selected one, complex64
        (frames, loops, tx, rx, samples), TX-id order (:meth:`require_frames` first)."""
        frames = self.require_frames(n_frames)
        first = self.frames.frame(frames[0])
        cubes = np.empty((len(frames),) + first.shape, first.dtype)
        cubes[0] = first
        for k, index in enumerate(frames[1:], start=1):  # np.stack, one frame held at a time
            cubes[k] = self.frames.frame(index)
        return cubes

    def require_frames(self, n_frames: int) -> range:
        """The indices of ``n_frames`` consecutive frames from the selected one.

        Raises :class:`~metamoran.errors.InputError` (a ``ValueError``) naming the capture
        when it holds fewer frames after the selected one.
        """
        last = self.frame_index + int(n_frames) - 1
        if n_frames < 1 or last >= self.frames.n_frames:
            raise InputError(self.root, "radar frames",
                             expected=f"frames {self.frame_index}..{last} ({n_frames} from "
                                      f"the processed frame, {self.frame_index})",
                             found=f"frames 0..{self.frames.n_frames - 1}")
        return range(self.frame_index, last + 1)
