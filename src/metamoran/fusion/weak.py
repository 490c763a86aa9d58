"""Per-class received-strength upper bounds vs distance (weak reflections, Sec. 5.3).

A bound is ``magnitude_db(d) = intercept_db - slope_db_per_decade * log10(d / 1 m)``
in the units of :func:`metamoran.fusion.heatmap.range_azimuth_heatmap` (dB of the
windowed, gain-normalised beamformed peak, i.e. per-sample IF amplitude). It is fitted
from labelled captures: least squares in log-log for the slope, then the intercept is
raised to the ``quantile`` of the residuals plus ``margin_db``
(or a fixed slope, the default). Reflectors inside an
object's span stronger than its bound are not the object and are cancelled as clutter
(:mod:`metamoran.fusion.clutter`), so weak object peaks can be found.

The shipped table ``metamoran/data/weak_reflection_bounds.json`` (versioned) records
how it was made (source, number of samples, quantile, margin). Bounds are specific to
the capture chain's amplitude scale (ADC counts, gains): fit them again for a real rig
(:func:`fit_bounds`, :func:`write_bounds`).

References
----------
Paper Sec. 5.3 ("from historic data, we can determine a received-signal-strength upper
bound based on the object type and each distance") and Sec. 9.1 (peak value vs
distance, 81 LOS settings).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from importlib import resources
from os import PathLike
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..io.json_fields import read_json_object

__all__ = ["ClassBound", "WeakBounds", "fit_bounds", "load_bounds", "write_bounds"]

FORMAT = "metamoran.weak_reflection_bounds"
VERSION = 1


@dataclass(frozen=True)
class ClassBound:
    """Upper bound of one class: ``intercept_db - slope_db_per_decade log10(d)``."""

    intercept_db: float
    slope_db_per_decade: float
    n_samples: int = 0

    def magnitude(self, range_m: np.ndarray) -> np.ndarray:
        """Bound as a linear heatmap magnitude at ``range_m``."""
        range_m = np.maximum(np.asarray(range_m, dtype=float), 0.5)
        return 10 ** ((self.intercept_db - self.slope_db_per_decade * np.log10(range_m)) / 20)


@dataclass(frozen=True)
class WeakBounds:
    """Bounds per class label, with the provenance of the fit."""

    classes: dict[str, ClassBound]
    quantile: float
    margin_db: float
    source: str

    def for_label(self, label: str) -> ClassBound | None:
        return self.classes.get(label)


def fit_bounds(
    samples: Iterable[tuple[str, float, float]],
    *,
    quantile: float = 0.99,
    margin_db: float = 6.0,
    source: str = "",
    min_samples: int = 3,
    slope_db_per_decade: float | None = 40.0,
) -> WeakBounds:
    """Fit per-class upper bounds from labelled (label, range_m, peak magnitude) samples.

    Parameters
    ----------
    samples : iterable of (str, float, float)
        Class label, true range (m) and measured heatmap peak magnitude (linear) of an
        object in a labelled capture.
    quantile : float, optional
        Quantile of the log-log residuals the bound passes through.
    margin_db : float, optional
        Added above that quantile.
    source : str, optional
        How the samples were made (recorded in the file).
    min_samples : int, optional
        Classes with fewer samples get no bound.
    slope_db_per_decade : float or None, optional
        Fixed fall-off of the bound; ``None`` fits it by least squares. The default 40
        dB per decade is the radar equation's 1/R^2 amplitude of a fixed RCS
        (REFERENCE.md §1); a fitted slope needs many samples per class, because
        orientation alone moves a car's return by up to 21x (paper Sec. 9.2), which
        a handful of captures turns into a meaningless slope.

    Returns
    -------
    WeakBounds
    """
    by_label: dict[str, list[tuple[float, float]]] = {}
    for label, range_m, magnitude in samples:
        if range_m > 0 and magnitude > 0:
            by_label.setdefault(label, []).append((float(range_m), float(magnitude)))
    classes = {}
    for label, values in sorted(by_label.items()):
        if len(values) < min_samples:
            continue
        log_range = np.log10([v[0] for v in values])
        level_db = 20 * np.log10([v[1] for v in values])
        if slope_db_per_decade is None:
            design = np.column_stack([np.ones_like(log_range), -log_range])
            (intercept, slope), *_ = np.linalg.lstsq(design, level_db, rcond=None)
        else:
            slope = float(slope_db_per_decade)
            intercept = float(np.mean(level_db + slope * log_range))
        residual = level_db - (intercept - slope * log_range)
        intercept += float(np.quantile(residual, quantile)) + margin_db
        classes[label] = ClassBound(float(intercept), float(slope), len(values))
    return WeakBounds(classes, quantile, margin_db, source)


def write_bounds(path: str | PathLike, bounds: WeakBounds) -> Path:
    """Write the bounds table (JSON, atomically)."""
    from ..io.atomic import atomic_write_json

    doc = {
        "format": FORMAT,
        "version": VERSION,
        "units": "dB of the gain-normalised Hann-windowed range-azimuth heatmap peak "
        "(per-sample IF amplitude), metamoran.fusion.heatmap",
        "model": "bound_db(d) = intercept_db - slope_db_per_decade * log10(d / 1 m)",
        "quantile": bounds.quantile,
        "margin_db": bounds.margin_db,
        "source": bounds.source,
        "classes": {
            label: {
                "intercept_db": b.intercept_db,
                "slope_db_per_decade": b.slope_db_per_decade,
                "n_samples": b.n_samples,
            }
            for label, b in bounds.classes.items()
        },
    }
    return atomic_write_json(path, doc)


def load_bounds(path: str | PathLike | None = None) -> WeakBounds:
    """Read a bounds table; ``None`` reads the shipped one."""
    if path is None:
        path = resources.files("metamoran").joinpath("data/weak_reflection_bounds.json")
    where = str(path)
    doc = read_json_object(where, "weak-reflection bounds")
    if doc.get("format") != FORMAT or doc.get("version") != VERSION:
        raise InputError(where, "format/version", expected=f"{FORMAT} v{VERSION}",
                         found=f"{doc.get('format')} v{doc.get('version')}")
    try:
        classes = {
            label: ClassBound(float(v["intercept_db"]), float(v["slope_db_per_decade"]),
                              int(v.get("n_samples", 0)))
            for label, v in doc["classes"].items()
        }
    except (KeyError, TypeError, ValueError) as exc:
        raise InputError(where, "classes", expected="intercept_db and slope_db_per_decade",
                         found=repr(exc)) from None
    return WeakBounds(classes, float(doc.get("quantile", 0)), float(doc.get("margin_db", 0)),
                      str(doc.get("source", "")))
