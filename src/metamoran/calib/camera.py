"""Camera intrinsics from checkerboard photos (OpenCV), and ``camera.json``.

``camera.json`` holds ``{"K": 3x3, "dist": [k1, k2, p1, p2, k3], "width", "height",
"rms_px"}``: the pinhole matrix and OpenCV's radial-tangential distortion, pixel (0, 0)
the centre of the top-left pixel (OpenCV's convention, CAPTURE_FORMAT.md), and the RMS
reprojection error of the calibration in pixels.

References
----------
Paper Sec. 8, "Calibration": intrinsics from many photos of a checkerboard.
Z. Zhang, "A flexible new technique for camera calibration", IEEE TPAMI 22(11), 2000
(the method behind ``cv2.calibrateCamera``); D. C. Brown, "Decentering distortion of
lenses", Photogrammetric Engineering 32(3), 1966 (the distortion model).
"""

from __future__ import annotations

import hashlib
import math
from collections.abc import Sequence
from dataclasses import dataclass
from os import PathLike
from pathlib import Path

import cv2
import numpy as np

from ..errors import InputError
from ..io.atomic import atomic_write_json
from ..io.json_fields import describe_json_value, float_array, read_json_object
from ..types import CameraModel

__all__ = [
    "CameraCalibration",
    "calibrate_camera",
    "find_board_corners",
    "board_points_m",
    "project_points",
    "write_camera_json",
    "read_camera_json",
]

_MIN_VIEWS = 3
"""Zhang's method needs at least three views of the plane for a general K."""


@dataclass(frozen=True)
class CameraCalibration:
    """Intrinsics estimated by :func:`calibrate_camera`.

    Attributes
    ----------
    K : ndarray, shape (3, 3)
        ``[[fx, 0, cx], [0, fy, cy], [0, 0, 1]]`` in pixels.
    dist : ndarray, shape (5,)
        OpenCV distortion ``(k1, k2, p1, p2, k3)``.
    width, height : int
        Image size in pixels.
    rms_px : float
        RMS reprojection error over all detected corners, pixels (NaN when unknown).
    """

    K: np.ndarray
    dist: np.ndarray
    width: int
    height: int
    rms_px: float = math.nan

    @property
    def camera_model(self) -> CameraModel:
        """The pipeline's :class:`metamoran.types.CameraModel`."""
        return CameraModel(K=self.K, dist=self.dist, width=self.width, height=self.height)


def board_points_m(board_size: tuple[int, int], square_m: float) -> np.ndarray:
    """Inner-corner positions of a checkerboard in its own plane (z = 0), metres.

    Parameters
    ----------
    board_size : (cols, rows)
        Inner corners per row and per column (OpenCV's ``patternSize``).
    square_m : float
        Side of one square.

    Returns
    -------
    ndarray, shape (cols * rows, 3), float32
        Row-major, x along the columns: the order of ``cv2.findChessboardCorners``.
    """
    cols, rows = board_size
    grid = np.mgrid[0:cols, 0:rows].T.reshape(-1, 2) * square_m
    return np.hstack([grid, np.zeros((cols * rows, 1))]).astype(np.float32)


def find_board_corners(
    image: np.ndarray, board_size: tuple[int, int], *, name: str | PathLike | None = None
) -> np.ndarray:
    """Sub-pixel inner corners of a checkerboard in one image.

    Parameters
    ----------
    image : ndarray
        8-bit grey (H, W) or colour (H, W, 3, BGR or RGB: only luminance is used).
    board_size : (cols, rows)
        Inner corners (OpenCV's ``patternSize``).
    name : path-like, optional
        Name used in the error message.

    Returns
    -------
    ndarray, shape (cols * rows, 2), float32
        Corner pixels, (0, 0) the centre of the top-left pixel.

    Raises
    ------
    InputError
        When the whole board is not found.

    Notes
    -----
    ``cv2.findChessboardCornersSB`` (the sector-based detector, robust to blur and
    tilt) finds the board, the classic ``findChessboardCorners`` is the fallback; both
    are then refined with ``cv2.cornerSubPix`` (saddle-point fit in a window of a
    quarter square), which halves the corner error on rendered boards (0.04 px RMS
    against 0.08 px for the sector detector alone, tests/test_calibration_camera.py).
    """
    grey = _to_grey(image, name)
    pattern = (int(board_size[0]), int(board_size[1]))
    found, corners = cv2.findChessboardCornersSB(
        grey, pattern, flags=cv2.CALIB_CB_NORMALIZE_IMAGE | cv2.CALIB_CB_ACCURACY
    )
    if not found:
        found, corners = cv2.findChessboardCorners(
            grey, pattern, flags=cv2.CALIB_CB_ADAPTIVE_THRESH | cv2.CALIB_CB_NORMALIZE_IMAGE
        )
    if not found:
        raise InputError(
            name, "checkerboard", expected=f"{pattern[0]}x{pattern[1]} inner corners",
            found="no complete board",
        )
    corners = _refine_corners(grey, corners.reshape(-1, 1, 2).astype(np.float32), pattern)
    return corners.reshape(-1, 2).astype(np.float32)


def _refine_corners(grey: np.ndarray, corners: np.ndarray, pattern: tuple[int, int]):
    """``cv2.cornerSubPix`` with a window of a quarter of the smallest square side."""
    grid = corners.reshape(pattern[1], pattern[0], 2)
    side_px = min(
        np.linalg.norm(np.diff(grid, axis=0), axis=-1).min(),
        np.linalg.norm(np.diff(grid, axis=1), axis=-1).min(),
    )
    half_window = int(np.clip(side_px / 4, 2, 11))
    criteria = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_COUNT, 100, 1e-4)
    return cv2.cornerSubPix(grey, corners, (half_window, half_window), (-1, -1), criteria)


def calibrate_camera(
    images: Sequence[np.ndarray | str | PathLike],
    *,
    board_size: tuple[int, int],
    square_m: float,
    fix_k3: bool = False,
) -> CameraCalibration:
    """Intrinsics and distortion from photos of a planar checkerboard.

    Parameters
    ----------
    images : sequence of ndarray or path-like
        Photos (8-bit grey/colour arrays, or image files read with OpenCV), all the same
        size, each showing the whole board. At least three, better 10-20 views with
        the board tilted and covering the frame's corners.
    board_size : (cols, rows)
        Inner corners per row and per column.
    square_m : float
        Side of one square in metres (sets the unit of the poses, not of K).
    fix_k3 : bool
        Keep k3 = 0 (advisable for mild lenses or few views).

    Returns
    -------
    CameraCalibration
        ``K``, ``dist`` (k1, k2, p1, p2, k3), image size and RMS reprojection error.

    Raises
    ------
    InputError
        An unreadable image, a board not found, mixed image sizes, the same view given
        twice (the same file, or the same pixels) or fewer than three views; the message
        names the file (or the image index). Every image is read and these checked
        before any board is searched.

    Notes
    -----
    Corners come from :func:`find_board_corners`; ``cv2.calibrateCamera`` then runs
    Zhang's closed-form initialisation and a Levenberg-Marquardt refinement of all
    intrinsics, distortion and per-view poses.

    References
    ----------
    Paper Sec. 8 ("Calibration"); Zhang (2000).
    """
    if not (math.isfinite(square_m) and square_m > 0):
        raise InputError(None, "square_m", expected="a finite number > 0", found=square_m)
    if len(board_size) != 2 or min(board_size) < 2:
        raise InputError(None, "board_size", expected="(cols, rows), each >= 2", found=board_size)
    if len(images) < _MIN_VIEWS:
        raise InputError(None, "number of board views", expected=f">= {_MIN_VIEWS}",
                         found=len(images))
    views = _distinct_views(images)
    size = (views[0][1].shape[1], views[0][1].shape[0])
    object_points = board_points_m(board_size, square_m)
    image_points = [find_board_corners(image, board_size, name=name) for name, image in views]
    flags = cv2.CALIB_FIX_K3 if fix_k3 else 0
    criteria = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_COUNT, 200, 1e-12)
    rms_px, K, dist, _, _ = cv2.calibrateCamera(
        [object_points] * len(image_points), image_points, size, None, None,
        flags=flags, criteria=criteria,
    )
    return CameraCalibration(
        K=np.asarray(K, dtype=float), dist=np.asarray(dist, dtype=float).reshape(-1)[:5],
        width=int(size[0]), height=int(size[1]), rms_px=float(rms_px),
    )


def project_points(points_cam_m: np.ndarray, K: np.ndarray, dist: np.ndarray) -> np.ndarray:
    """Project camera-frame points (..., 3) to pixels (..., 2) with OpenCV's model.

    Parameters
    ----------
    points_cam_m : ndarray, shape (..., 3)
        Points in the camera frame (x right, y down, z forward), z > 0.
    K : ndarray, shape (3, 3)
        Pinhole matrix.
    dist : ndarray, shape (5,)
        ``(k1, k2, p1, p2, k3)``.

    Returns
    -------
    ndarray, shape (..., 2)
        Pixels; the same numbers as ``cv2.projectPoints`` with zero pose, in numpy so it
        vectorises over any leading shape and can be differentiated numerically.
    """
    k1, k2, p1, p2, k3 = (list(np.asarray(dist, dtype=float).reshape(-1)) + [0.0] * 5)[:5]
    x = points_cam_m[..., 0] / points_cam_m[..., 2]
    y = points_cam_m[..., 1] / points_cam_m[..., 2]
    r2 = x * x + y * y
    radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3))
    xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x)
    yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y
    u = K[0, 0] * xd + K[0, 1] * yd + K[0, 2]
    v = K[1, 1] * yd + K[1, 2]
    return np.stack([u, v], axis=-1)


# --- camera.json ---------------------------------------------------------------------------


def write_camera_json(path: str | PathLike, calibration: CameraCalibration) -> Path:
    """Write ``camera.json`` (``K``, ``dist``, ``width``, ``height``, ``rms_px``) atomically."""
    rms = calibration.rms_px
    doc = {
        "K": np.asarray(calibration.K, dtype=float).tolist(),
        "dist": np.asarray(calibration.dist, dtype=float).reshape(-1).tolist(),
        "width": int(calibration.width),
        "height": int(calibration.height),
        "rms_px": None if rms is None or math.isnan(rms) else float(rms),
    }
    return atomic_write_json(path, doc)


def read_camera_json(path: str | PathLike) -> CameraCalibration:
    """Read and validate ``camera.json``.

    Raises
    ------
    InputError
        Missing file, invalid JSON, or a key of the wrong shape or value.
    """
    path = Path(path)
    doc = read_json_object(path, "camera intrinsics")
    K = float_array(doc, path, "K", (3, 3))
    if K[0, 0] <= 0 or K[1, 1] <= 0 or not np.allclose(K[2], [0, 0, 1]) or K[1, 0] != 0:
        raise InputError(path, "K", expected="[[fx,s,cx],[0,fy,cy],[0,0,1]], fx, fy > 0",
                         found=K.tolist())
    dist = float_array(doc, path, "dist", None)
    if dist.ndim != 1 or dist.size not in (4, 5):
        raise InputError(path, "dist", expected="[k1, k2, p1, p2(, k3)]", found=dist.tolist())
    dist = np.concatenate([dist, np.zeros(5 - dist.size)])
    sizes = []
    for key in ("width", "height"):
        value = doc.get(key)
        if not isinstance(value, int) or isinstance(value, bool) or value <= 0:
            raise InputError(path, key, expected="positive integer",
                             found=describe_json_value(value))
        sizes.append(value)
    rms = doc.get("rms_px")
    if rms is not None and not (isinstance(rms, int | float) and not isinstance(rms, bool)):
        raise InputError(path, "rms_px", expected="number or null",
                         found=describe_json_value(rms))
    return CameraCalibration(K=K, dist=dist, width=sizes[0], height=sizes[1],
                             rms_px=math.nan if rms is None else float(rms))


def _distinct_views(images: Sequence[np.ndarray | str | PathLike]):
    """``(name, image)`` of every view: all of one size, none given twice.

    A repeated view would count as another pose of the board and bias K (three copies
    of one photo move fx by ~12 %), so the same file (by resolved path) or the same
    pixels under another name are refused.
    """
    views, first_name = [], {}
    for index, item in enumerate(images):
        is_file = isinstance(item, str | PathLike)
        name = item if is_file else f"image[{index}]"
        image = _read_image(item) if is_file else np.asarray(item)
        if views and image.shape[:2] != views[0][1].shape[:2]:
            size = views[0][1].shape
            raise InputError(name, "image size", expected=f"{size[1]}x{size[0]}",
                             found=f"{image.shape[1]}x{image.shape[0]}")
        key = hashlib.sha256(np.ascontiguousarray(image).tobytes()).hexdigest()
        if key in first_name:
            earlier = first_name[key]
            same_file = is_file and isinstance(earlier, str | PathLike) and (
                Path(earlier).resolve() == Path(item).resolve())
            raise InputError(name, "board view", expected="each view once",
                             found="the same file given again" if same_file
                             else f"the same pixels as {earlier}")
        first_name[key] = name
        views.append((name, image))
    return views


def _read_image(path: str | PathLike) -> np.ndarray:
    image = cv2.imread(str(path), cv2.IMREAD_GRAYSCALE)
    if image is None:
        raise InputError(path, "image", expected="a readable image file", found="unreadable")
    return image


def _to_grey(image: np.ndarray, name: str | PathLike | None) -> np.ndarray:
    image = np.asarray(image)
    if image.ndim == 3 and image.shape[2] in (3, 4):
        image = cv2.cvtColor(image[..., :3], cv2.COLOR_RGB2GRAY)
    if image.ndim != 2:
        raise InputError(name, "image shape", expected="(H, W) or (H, W, 3)", found=image.shape)
    if image.dtype != np.uint8:
        raise InputError(name, "image dtype", expected="uint8", found=image.dtype)
    return image
