"""Confidence of a chosen depth: the probability that it is the object's own return.

The matched filter's robust z-score says how far the chosen P(d) peak stands above the
rest of the search, not whether it is the object's: a car beyond the configuration's
range, or one mostly hidden behind another, still gives a high peak (a nearer reflector
in its span). :func:`depth_confidence` combines what the pipeline knows when it chooses
d* (Sec. 5-7) in a logistic model of P(|d* - d| <= :data:`GROSS_ERROR_M`):

- ``log_z``: log of the robust z of P(d*) over the search (:func:`max` with 1);
- ``truncated``: the mask is cut by an instance in front (Sec. 7.1);
- ``abs_log_depth_over_mono``: |log(d* / monocular depth)|, how far the radar moved
  from the camera's guess;
- ``mono_beyond_passband``: the monocular depth lies beyond the configuration's IF pass
  band (:attr:`metamoran.radar.config.RadarConfig.if_passband_range_m`), where the radar
  cannot see;
- ``runner_up``: the largest raw-P(d) local maximum more than 3 range cells from d*,
  over P(d*) (capped at 2: above 1 a rule chose a lesser peak);
- which rule chose d* (:func:`metamoran.fusion.occlusion.choose_peak`; "strongest
  peak" is the reference) and the class (car is the reference).

The coefficients are fitted on simulated development captures (never the evaluation's
seed 0) and shipped in ``data/depth_confidence.json``; its ``source`` names the captures
and commands (notes/fusion-accuracy.md, Session 7).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from importlib import resources
from os import PathLike

import numpy as np
from scipy.signal import find_peaks

from ..errors import InputError
from ..io.json_fields import read_json_object

__all__ = ["CONFIDENCE_FEATURES", "GROSS_ERROR_M", "ConfidenceModel", "choice_features",
           "depth_confidence", "load_confidence_model", "SHIPPED_CONFIDENCE_MODEL"]

FORMAT, VERSION = "metamoran.depth_confidence", 1

SHIPPED_CONFIDENCE_MODEL = resources.files("metamoran").joinpath("data/depth_confidence.json")
"""The model the pipeline uses by default."""

GROSS_ERROR_M = 2.0
"""A depth more than this far from the truth, metres (about half a car's length), is
another reflector's; the confidence is the probability of being within it."""

PEAK_RULES = ("closer peak", "farther peak", "peak behind the occluder",
              "strongest unexplained peak")
"""Rules of :func:`~metamoran.fusion.occlusion.choose_peak` besides "strongest peak"
(the prefix of its reason)."""

_OTHER_LABELS = ("person", "stop sign")
"""Classes with their own feature; ``car`` is the reference."""

CONFIDENCE_FEATURES = (
    ("log_z", "truncated", "abs_log_depth_over_mono", "mono_beyond_passband", "runner_up")
    + tuple(f"rule={r}" for r in PEAK_RULES) + ("rule=other",)
    + tuple(f"label={x}" for x in _OTHER_LABELS))
"""Feature names, in the order of the shipped coefficients."""

_RUNNER_UP_CELLS = 3
"""A runner-up P(d) peak must lie more than this many range cells from d* (the chosen
peak's own range sidelobes stay within about two, ``pipeline``'s ``tail_m``)."""

_RUNNER_UP_CAP = 2.0
"""``runner_up`` is capped here: beyond, how much larger the peak a rule passed over
is says nothing more."""


@dataclass(frozen=True)
class ConfidenceModel:
    """Logistic model ``P = 1 / (1 + exp(-(coef . x + intercept)))`` over
    :data:`CONFIDENCE_FEATURES`."""

    coef: np.ndarray
    intercept: float
    source: str = ""

    def probability(self, features: dict[str, float]) -> float:
        x = np.array([features[name] for name in CONFIDENCE_FEATURES])
        return float(1.0 / (1.0 + math.exp(-(float(self.coef @ x) + self.intercept))))


def choice_features(
    *,
    z: float,
    rule: str,
    truncated: bool,
    depth_m: float,
    monocular_depth_m: float | None,
    passband_range_m: float,
    depths_m: np.ndarray,
    power: np.ndarray,
    label: str,
    range_resolution_m: float,
) -> dict[str, float]:
    """The :data:`CONFIDENCE_FEATURES` of one depth choice.

    Parameters
    ----------
    z : float
        Robust z-score of P(d*) over the search grid.
    rule : str
        The reason :func:`~metamoran.fusion.occlusion.choose_peak` gave.
    truncated : bool
        Mask cut by an instance in front.
    depth_m, monocular_depth_m : float
        d* and the monocular reference depth (None: unknown, no penalty).
    passband_range_m : float
        The configuration's IF pass-band range.
    depths_m, power : ndarray
        The matched filter's grid and raw P(d).
    label : str
        The object's class.
    range_resolution_m : float
        The configuration's range cell.
    """
    if not np.isfinite(z):
        raise ValueError(f"z must be finite, got {z}")
    mono = monocular_depth_m if monocular_depth_m and monocular_depth_m > 0 else None
    chosen = _rule_name(rule)
    values = {
        "log_z": math.log(max(float(z), 1.0)),
        "truncated": float(bool(truncated)),
        "abs_log_depth_over_mono": abs(math.log(depth_m / mono)) if mono else 0.0,
        "mono_beyond_passband": float(mono is not None and mono > passband_range_m),
        "runner_up": min(_runner_up(depths_m, power, depth_m,
                                    _RUNNER_UP_CELLS * range_resolution_m), _RUNNER_UP_CAP),
    }
    values.update({f"rule={r}": float(chosen == r) for r in PEAK_RULES + ("other",)})
    values.update({f"label={x}": float(label == x) for x in _OTHER_LABELS})
    return values


def depth_confidence(features: dict[str, float], model: ConfidenceModel | None, *,
                     z_threshold: float = 6.0) -> float:
    """P(the depth is within :data:`GROSS_ERROR_M` of the object's) under ``model``;
    without one, the logistic of the z-score around the detection threshold that the
    pipeline used before, ``1 / (1 + exp(-(z - z_threshold) / 2))`` (z >= 1 here)."""
    if model is None:
        z = math.exp(features["log_z"])
        return float(1.0 / (1.0 + math.exp(-(z - z_threshold) / 2.0)))
    return model.probability(features)


def load_confidence_model(path: str | PathLike | None = None) -> ConfidenceModel:
    """Read a confidence model; ``None`` reads the shipped one."""
    where = str(SHIPPED_CONFIDENCE_MODEL if path is None else path)
    doc = read_json_object(where, "depth confidence model")
    if doc.get("format") != FORMAT or doc.get("version") != VERSION:
        raise InputError(where, "format/version", expected=f"{FORMAT} v{VERSION}",
                         found=f"{doc.get('format')} v{doc.get('version')}")
    if tuple(doc.get("features", ())) != CONFIDENCE_FEATURES:
        raise InputError(where, "features", expected=", ".join(CONFIDENCE_FEATURES),
                         found=", ".join(map(str, doc.get("features", ()))))
    try:
        coef = np.asarray(doc["coef"], dtype=float)
        intercept = float(doc["intercept"])
    except (KeyError, TypeError, ValueError) as exc:
        raise InputError(where, "coef/intercept", expected="numbers",
                         found=repr(exc)) from None
    if coef.shape != (len(CONFIDENCE_FEATURES),) or not np.all(np.isfinite(coef)):
        raise InputError(where, "coef", expected=f"{len(CONFIDENCE_FEATURES)} finite numbers",
                         found=f"shape {coef.shape}")
    return ConfidenceModel(coef, intercept, str(doc.get("source", "")))


def _rule_name(reason: str) -> str:
    for rule in PEAK_RULES:
        if reason.startswith(rule):
            return rule
    return "strongest peak" if reason.startswith("strongest peak") else "other"


def _runner_up(depths_m: np.ndarray, power: np.ndarray, depth_m: float,
               apart_m: float) -> float:
    """Largest local maximum of ``power`` (the grid's ends included) more than
    ``apart_m`` from ``depth_m``, over ``power`` at ``depth_m``."""
    k = int(np.argmin(np.abs(depths_m - depth_m)))
    if power[k] <= 0:
        return 0.0
    peaks = find_peaks(np.concatenate(([0.0], power, [0.0])))[0] - 1
    far = peaks[np.abs(depths_m[peaks] - depth_m) > apart_m]
    return float(power[far].max() / power[k]) if far.size else 0.0
