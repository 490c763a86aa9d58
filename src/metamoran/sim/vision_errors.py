"""Error models that stand in for the vision networks in simulated captures.

Simulated bundles carry a ``segmentation.json`` and a ``mono_depth.npy`` like real ones
(CAPTURE_FORMAT.md). Their content is made from the renderer's exact instance map and
z-depth by the two models here, which reproduce how the paper's networks fail:

* :func:`segmentation_with_errors`: Detectron2-like instance masks (paper Sec. 4.1):
  boundary jitter, a random dilation/erosion per mask, small or far objects missed with
  a probability that falls with their pixel area, scores that fall with it too. Masks
  of partly occluded objects cover only the visible part because the render does.
* :func:`mono_depth_with_errors`: AdaBins-like metric depth (paper Sec. 4.1, Sec. 6,
  Sec. 10.1): output capped at 80 m (AdaBins' training range), far depths compressed
  (about 19.5 m error at 60 m), a per-object log-normal scale error, relative depth
  inside an object nearly right, and depth smeared across object edges so that mask
  borders carry foreground/background blends (the outliers Algorithm 2 removes).

The depth model's two free parameters are fitted (:func:`fit_mono_depth_error_model`)
to the paper's numbers and stored in ``metamoran/data/mono_depth_error_model.json``.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, fields
from importlib import resources
from os import PathLike
from pathlib import Path

import cv2
import numpy as np
from scipy import optimize

from ..errors import InputError
from ..io.json_fields import read_json_object
from ..types import Instance, Segmentation

__all__ = [
    "MonoDepthErrorModel",
    "segmentation_with_errors",
    "mono_depth_with_errors",
    "fit_mono_depth_error_model",
    "load_mono_depth_error_model",
    "write_mono_depth_error_model",
    "MONO_DEPTH_MODEL_VERSION",
]

MONO_DEPTH_MODEL_VERSION = 1
"""Version of the stored fit; bump when the model's form or its targets change."""

ADABINS_MAX_DEPTH_M = 80.0
"""AdaBins' outdoor model predicts depths up to 80 m (its KITTI training range; paper
Sec. 8 'Baselines', REFERENCE.md §2)."""

PAPER_MEDIAN_ERROR_M = 6.5
"""Median monocular (AdaBins) depth error over the paper's suite (Sec. 10.1, Fig. CDF)."""

PAPER_MEAN_ERROR_M = 8.48
"""Mean of the same errors (Sec. 10.1); long-tailed, reported here, not fitted."""

PAPER_ERROR_AT_60_M = 19.5
"""About 19.5 m of error for objects 60 m away (paper Sec. 4.1; REFERENCE.md §2)."""

PAPER_SUITE_DEPTH_RANGE_M = (3.0, 58.0)
"""Depths of the paper's 146 evaluation samples (Sec. 10.1)."""

PAPER_SUITE_SIZE = 146
"""Number of depth samples in the paper's evaluation (Sec. 10.1)."""

_DATA_FILE = "mono_depth_error_model.json"


@dataclass(frozen=True)
class MonoDepthErrorModel:
    """Parameters of the AdaBins-like monocular depth error model.

    The depth an object at true depth ``z`` gets is
    ``exp(sigma_log * n) * c(z_ref) + s * (z - z_ref)``, capped at ``cap_m``, with
    ``c(z) = saturation_m * (1 - exp(-z / saturation_m))`` (far depths compressed),
    ``n ~ N(0, 1)`` per object, ``z_ref`` the object's median true depth and
    ``s ~ N(1, relative_scale_sigma)`` per object.

    Attributes
    ----------
    saturation_m : float
        Compression depth (fitted).
    sigma_log : float
        Per-object log-normal scale error (fitted).
    cap_m : float
        Largest depth the network outputs (80 m, AdaBins).
    relative_scale_sigma : float
        Spread of the per-object scale of relative depth (chosen: 10 %).
    smooth_noise_relative : float
        Smooth within-object noise, as a fraction of depth (chosen: 0.5 %).
    smooth_correlation_px : float
        Correlation length of that noise and of the background's error field.
    edge_smear_px : float
        Width of the depth smear across object boundaries (chosen: 3 px at 1224 px,
        the ~4x upsampling blur of AdaBins' half-resolution output).
    min_depth_m : float
        Smallest output depth (AdaBins: 1e-3 m).
    """

    saturation_m: float
    sigma_log: float
    cap_m: float = ADABINS_MAX_DEPTH_M
    relative_scale_sigma: float = 0.10
    smooth_noise_relative: float = 0.005
    smooth_correlation_px: float = 24.0
    edge_smear_px: float = 3.0
    min_depth_m: float = 1e-3

    def compressed_depth_m(self, z_m: np.ndarray) -> np.ndarray:
        """Median predicted depth ``c(z)`` of a surface at true depth ``z_m``."""
        z_m = np.asarray(z_m, dtype=np.float64)
        return self.saturation_m * -np.expm1(-z_m / self.saturation_m)


# --- segmentation ----------------------------------------------------------------------


def segmentation_with_errors(
    instance_map: np.ndarray,
    labels: dict,
    *,
    rng: np.random.Generator,
    half_detection_area_px: float = 120.0,
    detection_log_width: float = 0.7,
    max_detection_probability: float = 0.98,
    boundary_jitter_px: float = 0.7,
    boundary_jitter_relative: float = 0.02,
    dilation_sigma_px: float = 0.8,
    label_map: dict | None = None,
) -> Segmentation:
    """Instance segmentation of a rendered frame with the errors of a real network.

    Parameters
    ----------
    instance_map : ndarray of int, (H, W)
        Exact visible instance ids from the renderer, 0 for background.
    labels : dict
        ``{instance_id: label}``; ids absent from it are not segmented.
    rng : numpy.random.Generator
    half_detection_area_px : float
        Visible area at which an object is found half the time (COCO-trained Mask
        R-CNN/Detectron2 recall falls sharply below ~32 x 32 px, AP_small vs AP_large).
    detection_log_width : float
        Width of that transition in natural-log area units.
    max_detection_probability : float
        Detection probability of large objects.
    boundary_jitter_px, boundary_jitter_relative : float
        Boundary noise standard deviation ``boundary_jitter_px + boundary_jitter_relative
        * sqrt(area)``: the mask head's 28 x 28 resolution makes boundary error grow with
        object size.
    dilation_sigma_px : float
        Standard deviation of a per-mask uniform dilation (positive) or erosion.
    label_map : dict, optional
        Renames labels; a label mapped to ``None`` is never segmented.

    Returns
    -------
    metamoran.types.Segmentation
        Instances sorted by score, ``id`` = the scene's instance id, boolean masks.

    Notes
    -----
    A mask is perturbed through its signed distance function: ``sd + offset + field > 0``
    with a per-mask ``offset`` (dilation/erosion) and a smooth random ``field`` (boundary
    jitter). Occlusion needs no model here: the render already gives the visible part
    (paper Sec. 7, partial LOS). The score is the detection probability plus noise, so it
    falls with area as a network's confidence does.

    References
    ----------
    Paper Sec. 4.1 (segmentation front-end) and Sec. 7 (partial occlusion).
    """
    instance_map = _check_instance_map(instance_map)
    ids, areas = np.unique(instance_map[instance_map > 0], return_counts=True)
    area_by_id = dict(zip(ids.tolist(), areas.tolist(), strict=True))
    instances = []
    for instance_id in sorted(labels):
        label = labels[instance_id]
        if label_map is not None and label in label_map:
            label = label_map[label]
        area = area_by_id.get(int(instance_id), 0)
        if label is None or area == 0:
            continue
        probability = max_detection_probability * _logistic(
            (np.log(area) - np.log(half_detection_area_px)) / detection_log_width
        )
        if rng.random() >= probability:
            continue
        jitter_px = boundary_jitter_px + boundary_jitter_relative * np.sqrt(area)
        mask = _perturbed_mask(
            instance_map == instance_id, jitter_px, rng.normal(0.0, dilation_sigma_px), rng
        )
        if not mask.any():
            continue
        score = float(np.clip(probability + rng.normal(0.0, 0.03), 0.05, 0.999))
        instances.append(Instance(id=int(instance_id), label=str(label), score=score, mask=mask))
    instances.sort(key=lambda instance: -instance.score)
    return Segmentation(instances=tuple(instances))


def _logistic(x: float) -> float:
    return float(1.0 / (1.0 + np.exp(-x)))


def _check_instance_map(instance_map: np.ndarray) -> np.ndarray:
    instance_map = np.asarray(instance_map)
    if instance_map.ndim != 2 or not np.issubdtype(instance_map.dtype, np.integer):
        raise InputError(
            None, "instance_map", expected="2-D integer array",
            found=f"{instance_map.ndim}-D {instance_map.dtype}",
        )
    return instance_map


def _smooth_field(
    shape: tuple[int, int], correlation_px: float, rng: np.random.Generator
) -> np.ndarray:
    """Zero-mean, unit-variance random field with the given correlation length.

    White noise on a grid ``correlation_px`` coarser, upsampled bicubically: the same
    kind of field as Gaussian-filtered white noise at a fraction of the cost.
    """
    height, width = shape
    coarse_shape = (
        int(np.ceil(height / correlation_px)) + 3, int(np.ceil(width / correlation_px)) + 3
    )
    coarse = rng.standard_normal(coarse_shape).astype(np.float32)
    scale = correlation_px
    size = (int(np.ceil(coarse_shape[1] * scale)), int(np.ceil(coarse_shape[0] * scale)))
    fine = cv2.resize(coarse, size, interpolation=cv2.INTER_CUBIC)
    offset = int(scale)
    fine = fine[offset : offset + height, offset : offset + width]
    std = float(fine.std())
    return (fine - fine.mean()) / (std if std > 0 else 1.0)


def _perturbed_mask(
    mask: np.ndarray, jitter_px: float, offset_px: float, rng: np.random.Generator
) -> np.ndarray:
    """Mask with smooth boundary jitter and a uniform dilation/erosion, in its bbox."""
    rows, cols = np.nonzero(mask)
    margin = int(np.ceil(3 * jitter_px + 2 * abs(offset_px))) + 2
    r0, r1 = max(rows.min() - margin, 0), min(rows.max() + margin + 1, mask.shape[0])
    c0, c1 = max(cols.min() - margin, 0), min(cols.max() + margin + 1, mask.shape[1])
    crop = mask[r0:r1, c0:c1].astype(np.uint8)
    inside = cv2.distanceTransform(crop, cv2.DIST_L2, 5)
    outside = cv2.distanceTransform(1 - crop, cv2.DIST_L2, 5)
    signed_px = np.where(crop > 0, inside - 0.5, 0.5 - outside)
    correlation_px = max(2.0, 3.0 * jitter_px)
    field = _smooth_field(crop.shape, correlation_px, rng) * jitter_px
    out = np.zeros_like(mask, dtype=bool)
    out[r0:r1, c0:c1] = signed_px + offset_px + field > 0
    return out


# --- monocular depth -------------------------------------------------------------------


def mono_depth_with_errors(
    z_depth_m: np.ndarray,
    instance_map: np.ndarray,
    labels: dict | None = None,
    *,
    rng: np.random.Generator,
    model: MonoDepthErrorModel | None = None,
) -> np.ndarray:
    """Monocular metric depth of a rendered frame with AdaBins-like errors.

    Parameters
    ----------
    z_depth_m : ndarray, (H, W)
        True camera z-depth from the renderer, NaN for sky.
    instance_map : ndarray of int, (H, W)
        Visible instance ids, 0 for background (ground, sky).
    labels : dict, optional
        ``{instance_id: label}``; accepted for symmetry with the segmentation model, every
        object gets the same error statistics whatever its class.
    rng : numpy.random.Generator
    model : MonoDepthErrorModel, optional
        Default: the fitted parameters of ``mono_depth_error_model.json``.

    Returns
    -------
    ndarray, float32, (H, W)
        Depth in metres in ``[model.min_depth_m, model.cap_m]``; sky gets ``cap_m``.

    Notes
    -----
    Steps: (1) each object's pixels get ``exp(sigma_log n) c(z_ref) + s (z - z_ref)``
    plus smooth 0.5 % noise: a large per-object offset, but relative depth inside an
    object nearly right (paper Sec. 1/6: "the relative depth variation within an object
    ... is captured to a sufficient degree of accuracy", Algorithm 2 then only shifts
    it); (2) the
    background gets ``c(z)`` times a smooth log-normal field; (3) within
    ``edge_smear_px`` of an instance boundary the depth is blended with its Gaussian
    blur, so pixels on mask borders mix foreground and background depth (Sec. 6,
    Fig. mmwavebeamform(b): monocular edges "deviate quite significantly"); (4) clip to
    ``[min_depth_m, cap_m]``.

    References
    ----------
    Paper Sec. 4.1, Sec. 6 "Correcting Relative Errors", Sec. 8 "Baselines", Sec. 10.1.
    """
    model = load_mono_depth_error_model() if model is None else model
    z_depth_m = np.asarray(z_depth_m, dtype=np.float64)
    instance_map = _check_instance_map(instance_map)
    if z_depth_m.shape != instance_map.shape:
        raise InputError(
            None, "z_depth_m shape", expected=instance_map.shape, found=z_depth_m.shape
        )
    shape = z_depth_m.shape
    sky = ~np.isfinite(z_depth_m)
    background = (instance_map == 0) & ~sky
    smooth_object = _smooth_field(shape, model.smooth_correlation_px, rng)
    smooth_scene = _smooth_field(shape, 8 * model.smooth_correlation_px, rng)

    predicted = np.full(shape, model.cap_m)
    predicted[background] = model.compressed_depth_m(z_depth_m[background]) * np.exp(
        model.sigma_log * smooth_scene[background]
    )
    _predict_objects(predicted, z_depth_m, instance_map, smooth_object, model, rng)
    predicted = np.clip(predicted, model.min_depth_m, model.cap_m)
    predicted = _smear_edges(predicted, instance_map, model.edge_smear_px)
    return np.clip(predicted, model.min_depth_m, model.cap_m).astype(np.float32)


def _predict_objects(
    predicted: np.ndarray, z_depth_m: np.ndarray, instance_map: np.ndarray,
    smooth_field: np.ndarray, model: MonoDepthErrorModel, rng: np.random.Generator,
) -> None:
    flat_ids = instance_map.ravel()
    order = np.argsort(flat_ids, kind="stable")
    ids, starts = np.unique(flat_ids[order], return_index=True)
    bounds = np.append(starts, len(order))
    flat_pred = predicted.reshape(-1)
    flat_z = z_depth_m.reshape(-1)
    flat_field = smooth_field.reshape(-1)
    for k, instance_id in enumerate(ids):
        if instance_id == 0:
            continue
        pixels = order[bounds[k] : bounds[k + 1]]
        z = flat_z[pixels]
        finite = np.isfinite(z)
        if not finite.any():
            continue
        z_ref = float(np.median(z[finite]))
        center_m = float(model.compressed_depth_m(z_ref)) * np.exp(
            model.sigma_log * rng.standard_normal()
        )
        relative_scale = 1.0 + model.relative_scale_sigma * rng.standard_normal()
        depth = center_m + relative_scale * (z - z_ref)
        depth += model.smooth_noise_relative * z_ref * flat_field[pixels]
        flat_pred[pixels] = np.where(finite, depth, model.cap_m)


def _smear_edges(predicted: np.ndarray, instance_map: np.ndarray, width_px: float) -> np.ndarray:
    """Blend depth with its Gaussian blur near instance boundaries (weight exp(-d²/2w²))."""
    if width_px <= 0:
        return predicted
    boundary = np.zeros(instance_map.shape, dtype=bool)
    vertical = instance_map[1:, :] != instance_map[:-1, :]
    horizontal = instance_map[:, 1:] != instance_map[:, :-1]
    boundary[1:, :] |= vertical
    boundary[:-1, :] |= vertical
    boundary[:, 1:] |= horizontal
    boundary[:, :-1] |= horizontal
    if not boundary.any():
        return predicted
    distance_px = cv2.distanceTransform((~boundary).astype(np.uint8), cv2.DIST_L2, 5)
    weight = np.exp(-0.5 * (distance_px / width_px) ** 2)
    blurred = cv2.GaussianBlur(
        predicted.astype(np.float32), (0, 0), sigmaX=width_px, borderType=cv2.BORDER_REFLECT
    )
    return weight * blurred + (1 - weight) * predicted


# --- fitting and storage ----------------------------------------------------------------


def _suite_errors_m(
    depths_m: np.ndarray, normals: np.ndarray, model: MonoDepthErrorModel
) -> np.ndarray:
    """Absolute depth error at an object's centre for true depths and N(0,1) draws."""
    predicted = np.exp(model.sigma_log * normals) * model.compressed_depth_m(depths_m)
    return np.abs(np.clip(predicted, model.min_depth_m, model.cap_m) - depths_m)


def fit_mono_depth_error_model(
    *,
    median_error_m: float = PAPER_MEDIAN_ERROR_M,
    error_at_60_m: float = PAPER_ERROR_AT_60_M,
    suite_depth_range_m: tuple[float, float] = PAPER_SUITE_DEPTH_RANGE_M,
    cap_m: float = ADABINS_MAX_DEPTH_M,
    n_samples: int = 40_000,
    seed: int = 0,
) -> tuple[MonoDepthErrorModel, dict]:
    """Fit ``saturation_m`` and ``sigma_log`` to the paper's monocular depth errors.

    Parameters
    ----------
    median_error_m : float
        Target median absolute error over objects uniformly spread over
        ``suite_depth_range_m`` (paper: 6.5 m over 3-58 m).
    error_at_60_m : float
        Target median absolute error of objects at 60 m (paper: ~19.5 m).
    suite_depth_range_m : (float, float)
    cap_m : float
    n_samples : int
        Monte Carlo draws per statistic (common random numbers, so the fit is smooth).
    seed : int

    Returns
    -------
    model : MonoDepthErrorModel
    report : dict
        Targets, achieved values and the mean error over the suite (paper: 8.48 m,
        a check, not fitted).

    Notes
    -----
    Solves the two equations with ``scipy.optimize.least_squares`` in log-parameters.
    Errors are those at an object's centre, where edge smear and the small within-object
    terms do not reach; the full map model is checked against the same numbers in
    ``tests/test_sim_vision_errors.py``.
    """
    rng = np.random.default_rng(seed)
    low_m, high_m = suite_depth_range_m
    suite_depths_m = rng.uniform(low_m, high_m, n_samples)
    suite_normals = rng.standard_normal(n_samples)
    far_normals = rng.standard_normal(n_samples)
    far_depths_m = np.full(n_samples, 60.0)

    def model_of(log_params: np.ndarray) -> MonoDepthErrorModel:
        return MonoDepthErrorModel(
            saturation_m=float(np.exp(log_params[0])), sigma_log=float(np.exp(log_params[1])),
            cap_m=cap_m,
        )

    def residuals(log_params: np.ndarray) -> np.ndarray:
        model = model_of(log_params)
        median_m = np.median(_suite_errors_m(suite_depths_m, suite_normals, model))
        far_m = np.median(_suite_errors_m(far_depths_m, far_normals, model))
        return np.array([median_m - median_error_m, far_m - error_at_60_m])

    solution = optimize.least_squares(
        residuals, x0=np.log([80.0, 0.2]), method="lm", diff_step=1e-3
    )
    model = model_of(solution.x)
    errors_m = _suite_errors_m(suite_depths_m, suite_normals, model)
    report = {
        "targets": {
            "median_error_m": median_error_m,
            "error_at_60_m": error_at_60_m,
            "suite_depth_range_m": list(suite_depth_range_m),
            "source": "Metamoran paper Sec. 4.1 (19.5 m at 60 m), Sec. 10.1 (median 6.5 m, "
            "mean 8.48 m over 146 samples, 3-58 m); REFERENCE.md section 2",
        },
        "achieved": {
            "median_error_m": float(np.median(errors_m)),
            "error_at_60_m": float(
                np.median(_suite_errors_m(far_depths_m, far_normals, model))
            ),
            "mean_error_m": float(np.mean(errors_m)),
            "paper_mean_error_m_not_fitted": PAPER_MEAN_ERROR_M,
        },
        "fit": {"n_samples": n_samples, "seed": seed, "success": bool(solution.success)},
    }
    return model, report


def write_mono_depth_error_model(
    path: str | PathLike, model: MonoDepthErrorModel, report: dict
) -> Path:
    """Store a fitted model (with its version and fit report) as JSON, atomically."""
    from ..io.atomic import atomic_write_json

    payload = {
        "version": MONO_DEPTH_MODEL_VERSION,
        "model": "adabins-like compression + per-object log-normal scale",
        "parameters": asdict(model),
        **report,
    }
    return atomic_write_json(path, payload)


def load_mono_depth_error_model(path: str | PathLike | None = None) -> MonoDepthErrorModel:
    """Read fitted parameters (default: the packaged ``mono_depth_error_model.json``)."""
    if path is None:
        text = resources.files("metamoran").joinpath("data", _DATA_FILE).read_text()
        source = f"metamoran/data/{_DATA_FILE}"
        payload = json.loads(text)
    else:
        source = str(path)
        payload = read_json_object(path, "monocular depth error model")
    if payload.get("version") != MONO_DEPTH_MODEL_VERSION:
        raise InputError(
            source, "model version", expected=MONO_DEPTH_MODEL_VERSION,
            found=payload.get("version"),
        )
    parameters = payload.get("parameters", {})
    known = {f.name for f in fields(MonoDepthErrorModel)}
    if not {"saturation_m", "sigma_log"} <= set(parameters) or set(parameters) - known:
        raise InputError(
            source, "parameters", expected=sorted(known), found=sorted(parameters)
        )
    return MonoDepthErrorModel(**{k: float(v) for k, v in parameters.items()})
