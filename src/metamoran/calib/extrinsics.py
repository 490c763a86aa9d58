"""Radar-camera extrinsics from corner reflectors seen by both sensors.

Each reflector gives a radar measurement (range, azimuth, elevation in the radar frame
of CAPTURE_FORMAT.md) and the pixel where the camera sees it. The rigid transform
``p_radar = R p_cam + t`` is the one that projects every radar point onto its pixel.

The radar's three coordinates are not equally good: range (a few cm) and azimuth (the
86-element ULA, ~0.1-0.2 deg) are fine, elevation (TX1-TX3 give an aperture of only
6 lambda/2) is ~1 deg. Residuals are therefore pixel residuals whitened by their
predicted covariance: the pixel noise plus the radar point's covariance pushed through
the projection. An elevation error of 1 deg moves the projected point by ~fy * 1 deg
(17 px at fy = 1000) along the image's vertical, so that direction is weighted ~20x
less than the horizontal one; a reflector's range barely moves its pixel at all.

``PAIRS.json``::

    {"pairs": [{"range_m": 7.31, "azimuth_deg": -12.4, "elevation_deg": 1.5,
                "pixel_uv": [412.3, 498.0], "height_m": 0.42}, ...]}

``height_m`` (optional) is the reflector's height above the radar origin measured by
hand; it is fused with the radar's elevation (see :class:`MeasurementNoise`).

References
----------
Paper Sec. 8, "Calibration": a joint radar-camera calibration with targets that are
strong for both sensors gives the Euclidean transform applied before fusion.
R. Hartley, A. Zisserman, "Multiple View Geometry", 2nd ed., Sec. 4.2 and 5.2 (Sampson
/ first-order error propagation) and Sec. 4.7 (RANSAC); M. Fischler, R. Bolles, CACM
24(6), 1981 (RANSAC).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from os import PathLike
from pathlib import Path

import cv2
import numpy as np
from scipy.optimize import least_squares
from scipy.spatial.transform import Rotation

from ..errors import InputError
from ..io.atomic import atomic_write_json
from ..io.json_fields import (
    check_rotation,
    describe_json_value,
    float_array,
    is_finite_number,
    read_json,
    read_json_object,
)
from ..types import Extrinsics
from .camera import project_points

__all__ = [
    "ReflectorPairs",
    "MeasurementNoise",
    "ExtrinsicsCalibration",
    "calibrate_extrinsics",
    "radar_points_m",
    "read_pairs_json",
    "write_extrinsics_json",
    "read_extrinsics_json",
]

_MIN_PAIRS = 4
"""Minimal subset: 4 reflectors (8 pixel equations for 6 unknowns, and a well-posed PnP)."""

_REFINED_CANDIDATES = 5
"""RANSAC subsets (best PnP scores) that are refined before the final choice."""

_CHI2_2DOF_999 = 13.815510557964274
"""99.9 % quantile of chi-square with 2 degrees of freedom (-2 ln 0.001): the inlier test
on a whitened 2-D pixel residual."""


@dataclass(frozen=True)
class ReflectorPairs:
    """Radar measurements of n reflectors and the pixels where the camera sees them.

    Attributes
    ----------
    range_m, azimuth_rad, elevation_rad : ndarray, shape (n,)
        Radar-frame spherical coordinates (azimuth = atan2(x, y), elevation =
        atan2(z, hypot(x, y)); CAPTURE_FORMAT.md).
    pixel_uv : ndarray, shape (n, 2)
        Pixel (u, v), (0, 0) the centre of the top-left pixel.
    height_m : ndarray, shape (n,), optional
        Height of each reflector above the radar origin (radar z) measured by hand,
        NaN where not measured. It sharpens the radar's coarse elevation.
    """

    range_m: np.ndarray
    azimuth_rad: np.ndarray
    elevation_rad: np.ndarray
    pixel_uv: np.ndarray
    height_m: np.ndarray | None = None

    def __post_init__(self) -> None:
        n = np.asarray(self.range_m).shape[0]
        if self.height_m is None:
            object.__setattr__(self, "height_m", np.full(n, np.nan))
        for name in ("range_m", "azimuth_rad", "elevation_rad", "pixel_uv", "height_m"):
            object.__setattr__(self, name, np.asarray(getattr(self, name), dtype=float))
        shapes_ok = (
            self.range_m.shape == (n,) and self.azimuth_rad.shape == (n,)
            and self.elevation_rad.shape == (n,) and self.pixel_uv.shape == (n, 2)
            and self.height_m.shape == (n,)
        )
        if not shapes_ok:
            raise InputError(None, "reflector pairs", expected="n ranges, angles and (n, 2) pixels",
                             found=(self.range_m.shape, self.pixel_uv.shape))

    def __len__(self) -> int:
        return self.range_m.shape[0]

    def subset(self, index: np.ndarray) -> ReflectorPairs:
        return ReflectorPairs(self.range_m[index], self.azimuth_rad[index],
                              self.elevation_rad[index], self.pixel_uv[index],
                              self.height_m[index])


@dataclass(frozen=True)
class MeasurementNoise:
    """1-sigma measurement noise used to weight the residuals.

    Defaults: MMWCAS range ~3 cm (a fraction of the 4-12 cm bins after interpolation),
    azimuth 0.15 deg (86-element ULA, 1.4 deg beamwidth, high-SNR reflector), elevation
    1 deg (6 lambda/2 elevation aperture), corner-reflector pixel 0.5 px, a reflector
    height measured with a tape 1 cm.
    """

    range_m: float = 0.03
    azimuth_rad: float = math.radians(0.15)
    elevation_rad: float = math.radians(1.0)
    pixel_px: float = 0.5
    height_m: float = 0.01


@dataclass(frozen=True)
class ExtrinsicsCalibration:
    """Result of :func:`calibrate_extrinsics`.

    Attributes
    ----------
    rotation : ndarray, shape (3, 3)
        R of ``p_radar = R p_cam + t``.
    translation_m : ndarray, shape (3,)
        t, metres.
    rms_px : float
        RMS pixel distance between each inlier's projected radar point and its pixel
        (dominated by the radar's elevation noise, not a measure of the fit's error).
    rms_whitened : float
        RMS of the whitened residuals of the inliers (about 1 when the noise model holds).
    inliers : ndarray of int
        Indices of the pairs kept.
    rotation_std_deg : ndarray, shape (3,)
        1-sigma error of R about the radar's x, y, z axes (pitch, roll, yaw), from the
        inverse Fisher information of the inlier fit (the Cramer-Rao bound under the
        noise model).
    translation_std_m : ndarray, shape (3,)
        1-sigma error of t along the radar's x, y, z axes.
    """

    rotation: np.ndarray
    translation_m: np.ndarray
    rms_px: float
    rms_whitened: float
    inliers: np.ndarray
    rotation_std_deg: np.ndarray
    translation_std_m: np.ndarray

    @property
    def extrinsics(self) -> Extrinsics:
        """The pipeline's :class:`metamoran.types.Extrinsics`."""
        return Extrinsics(rotation=self.rotation, translation_m=self.translation_m)


def radar_points_m(range_m, azimuth_rad, elevation_rad) -> np.ndarray:
    """Radar-frame Cartesian points (n, 3) from range, azimuth and elevation.

    ``x = r cos(el) sin(az), y = r cos(el) cos(az), z = r sin(el)`` (CAPTURE_FORMAT.md).
    """
    r, az, el = (np.asarray(a, dtype=float) for a in (range_m, azimuth_rad, elevation_rad))
    return np.stack(
        [r * np.cos(el) * np.sin(az), r * np.cos(el) * np.cos(az), r * np.sin(el)], axis=-1
    )


def calibrate_extrinsics(
    pairs: ReflectorPairs,
    K: np.ndarray,
    dist: np.ndarray,
    *,
    noise: MeasurementNoise = MeasurementNoise(),
    inlier_chi2: float = _CHI2_2DOF_999,
    max_subsets: int = 300,
    seed: int = 0,
    image_size: tuple[int, int] | None = None,
) -> ExtrinsicsCalibration:
    """Estimate ``p_radar = R p_cam + t`` from reflectors seen by radar and camera.

    Parameters
    ----------
    pairs : ReflectorPairs
        At least 4 reflectors, spread in azimuth, range and height (not all on a line).
    K, dist : ndarray
        Camera intrinsics (3 x 3) and OpenCV distortion (k1, k2, p1, p2, k3).
    noise : MeasurementNoise
        1-sigma noise of the radar coordinates and of the pixels (sets the weights and
        the inlier test).
    inlier_chi2 : float
        Inlier threshold on the squared whitened residual of one pair (2 dof; default
        the 99.9 % quantile, 13.8).
    max_subsets : int
        RANSAC subsets of 4 pairs to try (all subsets when there are fewer).
    seed : int
        Seed of the subset sampler (the result is deterministic).
    image_size : (width, height), optional
        The camera's image size (``camera.json``); every pixel must lie in the image,
        which catches the intrinsics of another camera or resolution.

    Returns
    -------
    ExtrinsicsCalibration
        R, t, pixel RMS, whitened RMS and the inlier indices.

    Raises
    ------
    InputError
        Fewer than 4 pairs, a pixel outside ``image_size``, or no subset with 4
        consistent pairs.

    Notes
    -----
    1. Radar points ``P_i`` from (range, azimuth, elevation); their covariance
       ``Sigma_i = J_s diag(sigma_r^2, sigma_az^2, sigma_el^2) J_s^T``.
    2. Residual of pair i for the camera-from-radar pose (R_c, t_c):
       ``e_i = proj(R_c P_i + t_c) - uv_i``, covariance
       ``S_i = J_i Sigma_i J_i^T + sigma_px^2 I`` (``J_i`` the projection Jacobian
       times R_c); whitened ``L_i^-1 e_i`` with ``S_i = L_i L_i^T``. To first order
       this is the maximum-likelihood estimate with each reflector's true position
       eliminated (Hartley & Zisserman Sec. 4.2.5).
    3. RANSAC: for subsets of 4 pairs, SQPnP (``cv2.solvePnP``) on the radar points
       gives a start, the whitened least squares refines it on the subset; the subset
       whose pose makes most pairs pass ``e^T S^-1 e < inlier_chi2`` wins.
    4. The pose is refined on the inliers (``scipy.optimize.least_squares``, soft-L1
       loss at 2 sigma) and the inlier set re-evaluated until it stops changing.

    Rotation about the radar's x axis (pitch) and the vertical offset are set mainly by
    the radar's elevation, hence known ~sigma_el / sqrt(n) at best: spread reflectors
    in height and range and use many of them.

    References
    ----------
    Paper Sec. 8 ("Calibration"); Hartley & Zisserman Sec. 4.2, 4.7; Fischler & Bolles
    (1981).
    """
    n = len(pairs)
    if n < _MIN_PAIRS:
        raise InputError(None, "reflector pairs", expected=f">= {_MIN_PAIRS}", found=n)
    if image_size is not None:
        _check_pixels_in_image(pairs.pixel_uv, image_size)
    K = np.asarray(K, dtype=float)
    dist = np.asarray(dist, dtype=float).reshape(-1)
    elevation_rad, elevation_sigma_rad = _fused_elevation(pairs, noise)
    points_m = radar_points_m(pairs.range_m, pairs.azimuth_rad, elevation_rad)
    covariance = _radar_covariance(pairs.range_m, pairs.azimuth_rad, elevation_rad,
                                   noise, elevation_sigma_rad)
    problem = _Problem(points_m, covariance, pairs.pixel_uv, K, dist, noise.pixel_px)
    best = _ransac(problem, inlier_chi2=inlier_chi2, max_subsets=max_subsets, seed=seed)
    if best is None:
        raise InputError(None, "reflector pairs", expected="4 mutually consistent pairs",
                         found="none (check the pixel/radar association and intrinsics)")
    pose, inliers = _refine_on_inliers(problem, *best, inlier_chi2=inlier_chi2)
    errors = problem.pixel_errors(pose)[inliers]
    whitened = problem.whitened(pose, inliers)
    rotation, translation_m = _radar_from_camera(pose)
    rotation_std_deg, translation_std_m = _uncertainty(problem, pose, inliers)
    return ExtrinsicsCalibration(
        rotation=rotation,
        translation_m=translation_m,
        rms_px=float(np.sqrt(np.mean(np.sum(errors**2, axis=-1)))),
        rms_whitened=float(np.sqrt(np.mean(whitened**2))),
        inliers=np.flatnonzero(inliers),
        rotation_std_deg=rotation_std_deg,
        translation_std_m=translation_std_m,
    )


def _check_pixels_in_image(pixel_uv: np.ndarray, image_size: tuple[int, int]) -> None:
    """Refuse the first pixel outside a width x height image (pixel (0, 0)'s centre at
    (0, 0), so the image spans -0.5..width - 0.5 by -0.5..height - 0.5)."""
    width, height = image_size
    outside = ((pixel_uv < -0.5) | (pixel_uv > np.array([width, height]) - 0.5)).any(axis=1)
    if outside.any():
        index = int(np.flatnonzero(outside)[0])
        raise InputError(
            None, f"pairs[{index}].pixel_uv",
            expected=f"a pixel of the camera's {width}x{height} image (u -0.5..{width - 0.5:g},"
                     f" v -0.5..{height - 0.5:g}; is camera.json this camera's?)",
            found=f"[{pixel_uv[index, 0]:g}, {pixel_uv[index, 1]:g}] "
                  f"({int(outside.sum())} of {outside.size} pairs outside)",
        )


def _radar_from_camera(pose: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(R, t) of p_radar = R p_cam + t from the camera-from-radar pose [rotvec, t_c]."""
    rotation_c = Rotation.from_rotvec(pose[:3]).as_matrix()
    return rotation_c.T, -rotation_c.T @ pose[3:]


def _uncertainty(problem: _Problem, pose: np.ndarray, inliers: np.ndarray):
    """1-sigma rotation (deg, radar axes) and translation (m) from (J^T J)^-1."""
    jacobian = _numeric_jacobian(lambda x: problem.whitened(x, inliers), pose)
    covariance = np.linalg.pinv(jacobian.T @ jacobian)
    rotation, translation = _radar_from_camera(pose)

    def radar_side(x):
        r, t = _radar_from_camera(x)
        return np.concatenate([Rotation.from_matrix(r @ rotation.T).as_rotvec(), t])

    to_radar = _numeric_jacobian(radar_side, pose)
    radar_cov = to_radar @ covariance @ to_radar.T
    std = np.sqrt(np.clip(np.diag(radar_cov), 0, None))
    return np.degrees(std[:3]), std[3:]


def _numeric_jacobian(function, x: np.ndarray, step: float = 1e-6) -> np.ndarray:
    columns = []
    for i in range(x.size):
        delta = np.zeros_like(x)
        delta[i] = step
        columns.append((function(x + delta) - function(x - delta)) / (2 * step))
    return np.stack(columns, axis=-1)


# --- the least-squares problem ---------------------------------------------------------------


def _fused_elevation(pairs: ReflectorPairs, noise: MeasurementNoise):
    """Radar elevation, fused with a hand-measured height where one is given.

    A height h at range r is an elevation asin(h / r) with sigma ~ sigma_h / (r cos el);
    the two estimates are combined by inverse-variance weighting.
    """
    elevation = pairs.elevation_rad.copy()
    sigma = np.full(elevation.shape, noise.elevation_rad)
    known = np.isfinite(pairs.height_m)
    if np.any(known):
        ratio = np.clip(pairs.height_m[known] / pairs.range_m[known], -1.0, 1.0)
        from_height = np.arcsin(ratio)
        sigma_height = noise.height_m / (pairs.range_m[known] * np.cos(from_height))
        w_radar, w_height = 1 / noise.elevation_rad**2, 1 / sigma_height**2
        elevation[known] = (w_radar * elevation[known] + w_height * from_height) / (
            w_radar + w_height
        )
        sigma[known] = 1 / np.sqrt(w_radar + w_height)
    return elevation, sigma


def _radar_covariance(range_m, azimuth_rad, elevation_rad, noise, elevation_sigma_rad):
    """(n, 3, 3) Cartesian covariance of each radar point, first-order from its spherical one."""
    r, az, el = range_m, azimuth_rad, elevation_rad
    ce, se, ca, sa = np.cos(el), np.sin(el), np.cos(az), np.sin(az)
    jacobian = np.stack(
        [
            np.stack([ce * sa, ce * ca, se], axis=-1),  # d/d range
            np.stack([r * ce * ca, -r * ce * sa, 0 * r], axis=-1),  # d/d azimuth
            np.stack([-r * se * sa, -r * se * ca, r * ce], axis=-1),  # d/d elevation
        ],
        axis=-1,
    )  # (n, 3 xyz, 3 params)
    variance = np.stack(
        [np.full(r.shape, noise.range_m**2), np.full(r.shape, noise.azimuth_rad**2),
         np.asarray(elevation_sigma_rad) ** 2], axis=-1,
    )
    return jacobian @ (variance[:, :, None] * np.swapaxes(jacobian, -1, -2))


class _Problem:
    """Whitened pixel residuals of the camera-from-radar pose ``[rotvec, t_c]``."""

    def __init__(self, points_m, covariance, pixel_uv, K, dist, pixel_sigma_px):
        self.points_m, self.covariance, self.pixel_uv = points_m, covariance, pixel_uv
        self.K, self.dist, self.pixel_variance = K, dist, pixel_sigma_px**2

    def camera_points(self, pose: np.ndarray) -> np.ndarray:
        rotation = Rotation.from_rotvec(pose[:3]).as_matrix()
        return self.points_m @ rotation.T + pose[3:]

    def pixel_errors(self, pose: np.ndarray) -> np.ndarray:
        cam = self.camera_points(pose)
        if np.any(cam[:, 2] <= 1e-6):
            return np.full(self.pixel_uv.shape, 1e6)
        return project_points(cam, self.K, self.dist) - self.pixel_uv

    def _pixel_covariance(self, pose: np.ndarray) -> np.ndarray:
        """(n, 2, 2): pixel noise + radar covariance through the projection (numerical J)."""
        rotation = Rotation.from_rotvec(pose[:3]).as_matrix()
        cam = self.points_m @ rotation.T + pose[3:]
        step = 1e-4 * np.maximum(cam[:, 2:3], 1.0)
        columns = []
        for axis in range(3):
            delta = np.zeros(3)
            delta[axis] = 1.0
            plus = project_points(cam + step * delta, self.K, self.dist)
            minus = project_points(cam - step * delta, self.K, self.dist)
            columns.append((plus - minus) / (2 * step))
        jacobian = np.stack(columns, axis=-1) @ rotation  # d pixel / d radar point
        spread = jacobian @ self.covariance @ np.swapaxes(jacobian, -1, -2)
        return spread + self.pixel_variance * np.eye(2)

    def mahalanobis2(self, pose: np.ndarray) -> np.ndarray:
        errors = self.pixel_errors(pose)
        if np.any(np.abs(errors) >= 1e6):
            return np.full(errors.shape[0], np.inf)
        cov = self._pixel_covariance(pose)
        return np.einsum("ni,nij,nj->n", errors, np.linalg.inv(cov), errors)

    def whitened(self, pose: np.ndarray, mask: np.ndarray) -> np.ndarray:
        errors = self.pixel_errors(pose)[mask]
        if np.any(np.abs(errors) >= 1e6):
            return np.full(errors.size, 1e3)
        lower = np.linalg.cholesky(self._pixel_covariance(pose)[mask])
        return np.linalg.solve(lower, errors[..., None])[..., 0].ravel()

    def fit(self, start: np.ndarray, mask: np.ndarray, *, robust: bool) -> np.ndarray:
        result = least_squares(
            self.whitened, start, args=(mask,), method="trf", x_scale="jac",
            loss="soft_l1" if robust else "linear", f_scale=2.0, max_nfev=200,
        )
        return result.x


def _pnp_start(problem: _Problem, subset: np.ndarray) -> np.ndarray | None:
    try:
        ok, rvec, tvec = cv2.solvePnP(
            problem.points_m[subset], problem.pixel_uv[subset], problem.K, problem.dist,
            flags=cv2.SOLVEPNP_SQPNP,
        )
    except cv2.error:  # degenerate subset (e.g. collinear reflectors)
        return None
    if not ok:
        return None
    return np.concatenate([rvec.ravel(), tvec.ravel()])


def _subsets(n: int, max_subsets: int, seed: int):
    """All 4-subsets when they are few, else ``max_subsets`` random distinct ones."""
    if math.comb(n, _MIN_PAIRS) <= max_subsets:
        yield from (np.array(c) for c in itertools.combinations(range(n), _MIN_PAIRS))
        return
    rng = np.random.default_rng(seed)
    for _ in range(max_subsets):
        yield np.sort(rng.choice(n, _MIN_PAIRS, replace=False))


def _ransac(problem: _Problem, *, inlier_chi2: float, max_subsets: int, seed: int):
    """Best (pose, inlier mask): most inliers, then lowest truncated cost.

    Each subset's SQPnP pose is scored as it is (no refinement: that keeps hundreds of
    subsets cheap); the few best-scoring ones are then refined on their inliers and
    re-scored, which absorbs the PnP pose's error from the radar's coarse elevation.
    """
    n = problem.points_m.shape[0]
    scored = []
    for subset in _subsets(n, max_subsets, seed):
        start = _pnp_start(problem, subset)
        if start is None:
            continue
        d2 = problem.mahalanobis2(start)
        inliers = d2 < inlier_chi2
        if inliers.sum() >= _MIN_PAIRS:
            scored.append(((int(inliers.sum()), -float(np.minimum(d2, inlier_chi2).sum())),
                           start, inliers))
    scored.sort(key=lambda item: item[0], reverse=True)
    best, best_score = None, (-1, -np.inf)
    for _, start, inliers in scored[:_REFINED_CANDIDATES]:
        pose = problem.fit(start, inliers, robust=True)
        d2 = problem.mahalanobis2(pose)
        refined = d2 < inlier_chi2
        score = (int(refined.sum()), -float(np.minimum(d2, inlier_chi2).sum()))
        if refined.sum() >= _MIN_PAIRS and score > best_score:
            best, best_score = (pose, refined), score
    return best


def _refine_on_inliers(problem: _Problem, pose, inliers, *, inlier_chi2: float):
    for _ in range(5):
        pose = problem.fit(pose, inliers, robust=True)
        updated = problem.mahalanobis2(pose) < inlier_chi2
        if updated.sum() < _MIN_PAIRS or np.array_equal(updated, inliers):
            break
        inliers = updated
    return pose, inliers


# --- files -----------------------------------------------------------------------------------


def read_pairs_json(path: str | PathLike) -> ReflectorPairs:
    """Read ``PAIRS.json`` (see the module docstring; degrees at the interface).

    Raises
    ------
    InputError
        Missing/invalid file, or a pair with a missing or non-numeric field (the message
        names the pair's index and key).
    """
    path = Path(path)
    doc = read_json(path, "reflector pairs")
    if not isinstance(doc, dict):
        raise InputError(path, "document", expected='an object {"pairs": [...]}',
                         found=describe_json_value(doc))
    if "pairs" not in doc:
        raise InputError(path, "pairs", expected="present", found="missing")
    items = doc["pairs"]
    if not isinstance(items, list):
        raise InputError(path, "pairs", expected="an array of reflector objects",
                         found=describe_json_value(items))
    columns = {"range_m": [], "azimuth_deg": [], "elevation_deg": [], "pixel_uv": [],
               "height_m": []}
    for index, item in enumerate(items):
        if not isinstance(item, dict):
            raise InputError(path, f"pairs[{index}]", expected="object",
                             found=describe_json_value(item))
        for key in ("range_m", "azimuth_deg", "elevation_deg"):
            value = item.get(key)
            if not is_finite_number(value):
                raise InputError(path, f"pairs[{index}].{key}", expected="number",
                                 found=describe_json_value(value))
            columns[key].append(float(value))
        uv = item.get("pixel_uv")
        if not (isinstance(uv, list) and len(uv) == 2 and all(is_finite_number(x) for x in uv)):
            raise InputError(path, f"pairs[{index}].pixel_uv", expected="[u, v]",
                             found=describe_json_value(uv))
        columns["pixel_uv"].append([float(x) for x in uv])
        height = item.get("height_m")
        if height is not None and not is_finite_number(height):
            raise InputError(path, f"pairs[{index}].height_m", expected="number or absent",
                             found=describe_json_value(height))
        columns["height_m"].append(math.nan if height is None else float(height))
        if columns["range_m"][-1] <= 0:
            raise InputError(path, f"pairs[{index}].range_m", expected="> 0",
                             found=columns["range_m"][-1])
    if len(items) < _MIN_PAIRS:
        raise InputError(path, "pairs", expected=f">= {_MIN_PAIRS} reflectors", found=len(items))
    return ReflectorPairs(
        range_m=np.array(columns["range_m"]),
        azimuth_rad=np.radians(columns["azimuth_deg"]),
        elevation_rad=np.radians(columns["elevation_deg"]),
        pixel_uv=np.array(columns["pixel_uv"]),
        height_m=np.array(columns["height_m"]),
    )


def write_extrinsics_json(path: str | PathLike, calibration: ExtrinsicsCalibration) -> Path:
    """Write ``{"R", "t_m", "rms_px", "inliers"}`` atomically.

    ``inliers`` lists the 0-based indices of the pairs kept. Extra keys:
    ``rms_whitened``, ``rotation_std_deg`` (pitch, roll, yaw about the radar's x, y, z)
    and ``t_std_m`` (1-sigma, from the fit's Fisher information).
    """
    doc = {
        "R": np.asarray(calibration.rotation, dtype=float).tolist(),
        "t_m": np.asarray(calibration.translation_m, dtype=float).tolist(),
        "rms_px": float(calibration.rms_px),
        "inliers": [int(i) for i in calibration.inliers],
        "rms_whitened": float(calibration.rms_whitened),
        "rotation_std_deg": np.asarray(calibration.rotation_std_deg, dtype=float).tolist(),
        "t_std_m": np.asarray(calibration.translation_std_m, dtype=float).tolist(),
    }
    return atomic_write_json(path, doc)


def read_extrinsics_json(path: str | PathLike) -> Extrinsics:
    """Read ``extrinsics.json`` (``R`` 3x3 rotation, ``t_m`` 3-vector) as :class:`Extrinsics`."""
    path = Path(path)
    doc = read_json_object(path, "extrinsics")
    rotation = check_rotation(path, "R", float_array(doc, path, "R", (3, 3)))
    return Extrinsics(rotation=rotation, translation_m=float_array(doc, path, "t_m", (3,)))
