"""Learn the radar-only classifier's range-dependent thresholds from labelled captures.

``python -m metamoran.fusion.radar_only_fit --train-seeds 0-59 --test-seeds 1000-1039``
simulates the ``radar-only`` scenario for each seed (``metamoran.sim.bundle``), loads
each bundle like any capture, measures the box of the strongest radar-only object and
pairs it with ``truth.json``'s label (``car`` -> ``car``; ``person`` and ``stop sign``
-> ``person/sign``), learns the thresholds on the training seeds, reports accuracy,
confusion matrix and depth error on the DIFFERENT test seeds and writes
``metamoran/data/radar_only_classifier.json`` (atomically) with that provenance.

References
----------
Paper Sec. 7.2: "We use length and width of the bounding box as features and tune
range-specific thresholds that separate car-like and person/stop sign-like objects."
"""

from __future__ import annotations

import argparse
import datetime as _dt
import json
import math
import sys
import tempfile
from collections.abc import Callable, Iterable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from .radar_only import (
    CAR,
    PERSON_OR_SIGN,
    RadarOnlyClassifier,
    RadarOnlyObject,
    radar_only_objects,
    radar_only_objects_from_cube,
)

__all__ = [
    "BoxSample",
    "DEFAULT_RANGE_EDGES_M",
    "class_of_label",
    "fit_radar_only_classifier",
    "evaluate_radar_only_classifier",
    "collect_radar_only_samples",
    "simulate_radar_only_samples",
    "main",
]

DEFAULT_RANGE_EDGES_M = (0.0, 7.0, 14.0, 21.5)
"""Range buckets of the thresholds: thirds of the 0-20 m radar-only span (paper Sec.
7.2), the last reaching the 21.4 m maximum range of ``PRESETS["range-20m"]``."""


@dataclass(frozen=True)
class BoxSample:
    """One labelled box: features, class and the depth error of the object."""

    range_m: float
    length_m: float
    width_m: float
    label: str
    depth_error_m: float = float("nan")
    seed: int = -1


def class_of_label(label: str) -> str:
    """``car`` -> ``car``; ``person``, ``stop sign`` -> ``person/sign``."""
    if label == CAR:
        return CAR
    if label in ("person", "stop sign", PERSON_OR_SIGN):
        return PERSON_OR_SIGN
    raise ValueError(f"no radar-only class for label {label!r}")


def fit_radar_only_classifier(
    samples: Sequence[BoxSample],
    *,
    range_edges_m: Sequence[float] = DEFAULT_RANGE_EDGES_M,
    min_per_class: int = 2,
    provenance: dict | None = None,
) -> RadarOnlyClassifier:
    """Per range bucket, the (length, width) thresholds of best balanced accuracy.

    Parameters
    ----------
    samples : sequence of BoxSample
        Labelled boxes (``label`` ``car`` or ``person/sign``).
    range_edges_m : sequence of float
        Bucket edges.
    min_per_class : int
        A bucket with fewer samples of either class is fitted on all samples instead.
    provenance : dict, optional
        Stored in the classifier (how the samples were made).

    Returns
    -------
    RadarOnlyClassifier

    Notes
    -----
    The rule is "car if length >= L or width >= W". Candidate thresholds are the
    midpoints between consecutive distinct feature values (and "unused"); the search
    over all pairs is exhaustive, so the result is the exact maximiser of the
    balanced accuracy (mean per-class recall) on the bucket's samples; ties go to
    the pair with the largest margin to the nearest sample.
    """
    if not samples:
        raise ValueError("no samples to fit")
    for s in samples:
        if s.label not in (CAR, PERSON_OR_SIGN):
            raise ValueError(f"sample label must be {CAR!r} or {PERSON_OR_SIGN!r}: {s.label!r}")
    edges = tuple(float(e) for e in range_edges_m)
    lengths, widths = [], []
    for low, high in zip(edges, edges[1:], strict=False):
        in_bucket = [s for s in samples if low <= s.range_m < high]
        counts = [sum(s.label == c for s in in_bucket) for c in (CAR, PERSON_OR_SIGN)]
        chosen = in_bucket if min(counts) >= min_per_class else list(samples)
        length_m, width_m = _best_thresholds(chosen)
        lengths.append(length_m)
        widths.append(width_m)
    return RadarOnlyClassifier(edges, tuple(lengths), tuple(widths),
                               provenance=dict(provenance or {}))


def _candidates(values: np.ndarray) -> np.ndarray:
    distinct = np.unique(values)
    return np.concatenate([(distinct[:-1] + distinct[1:]) / 2, [distinct[0] / 2], [math.inf]])


def _best_thresholds(samples: Sequence[BoxSample]) -> tuple[float, float]:
    length = np.array([s.length_m for s in samples])
    width = np.array([s.width_m for s in samples])
    is_car = np.array([s.label == CAR for s in samples])
    best_key, best = None, (math.inf, math.inf)
    for length_t in _candidates(length):
        for width_t in _candidates(width):
            predicted = (length >= length_t) | (width >= width_t)
            recalls = [np.mean(predicted[is_car]) if is_car.any() else 1.0,
                       np.mean(~predicted[~is_car]) if (~is_car).any() else 1.0]
            margin = min(_margin(length, length_t), _margin(width, width_t))
            key = (float(np.mean(recalls)), margin)
            if best_key is None or key > best_key:
                best_key, best = key, (float(length_t), float(width_t))
    return best


def _margin(values: np.ndarray, threshold: float) -> float:
    if not np.isfinite(threshold):
        return float(np.ptp(values)) if len(values) else 0.0
    return float(np.min(np.abs(values - threshold)))


def evaluate_radar_only_classifier(
    classifier: RadarOnlyClassifier, samples: Sequence[BoxSample]
) -> dict:
    """Accuracy and confusion matrix ``{true: {predicted: count}}`` on labelled boxes."""
    classes = (CAR, PERSON_OR_SIGN)
    confusion = {t: {p: 0 for p in classes} for t in classes}
    for s in samples:
        confusion[s.label][classifier.classify(s.range_m, s.length_m, s.width_m)] += 1
    n = len(samples)
    correct = sum(confusion[c][c] for c in classes)
    errors = np.array([s.depth_error_m for s in samples], dtype=float)
    errors = errors[np.isfinite(errors)]
    return {
        "n": n,
        "accuracy": correct / n if n else float("nan"),
        "confusion": confusion,
        "median_abs_depth_error_m": float(np.median(np.abs(errors))) if errors.size else None,
    }


# --- labelled samples from simulated captures ---------------------------------------------


def _truth_match(objects: list[RadarOnlyObject], truth) -> RadarOnlyObject | None:
    """The object whose azimuth span is nearest the truth's (overlap first)."""
    if not objects:
        return None
    low, high = (math.radians(a) for a in truth.azimuth_deg)

    def gap(obj: RadarOnlyObject) -> float:
        a, b = obj.azimuth_span_rad
        return max(a - high, low - b, 0.0) + abs(obj.depth_m - truth.depth_m) / 100.0

    return min(objects, key=gap)


def samples_from_capture(capture, *, seed: int = -1, **options: object) -> list[BoxSample]:
    """Boxes of a loaded capture's objects paired with its ``truth`` labels."""
    if not capture.truth:
        raise ValueError(f"{capture.root}: capture has no truth.json")
    objects = radar_only_objects(capture, classifier=None, **options)
    samples = []
    for truth in capture.truth:
        obj = _truth_match(objects, truth)
        if obj is None:
            continue
        samples.append(
            BoxSample(
                range_m=obj.range_m,
                length_m=obj.length_m,
                width_m=obj.width_m,
                label=class_of_label(truth.label),
                depth_error_m=obj.depth_m - truth.depth_m,
                seed=seed,
            )
        )
    return samples


def collect_radar_only_samples(
    seeds: Iterable[int],
    *,
    scenario: str = "radar-only",
    work_dir: str | Path | None = None,
    simulate: Callable | None = None,
    load: Callable | None = None,
    **options: object,
) -> list[BoxSample]:
    """Simulate one ``scenario`` capture per seed and return its labelled boxes.

    ``simulate(scenario, out_dir, seed=seed, index=seed, lidar=False)`` defaults to
    :func:`metamoran.sim.bundle.simulate_capture` (scene ``index = seed``, so the
    scenario's classes cycle with the seed) and ``load(path)`` to
    :func:`metamoran.io.capture.load_capture`.
    """
    if simulate is None:
        from ..sim.bundle import simulate_capture as simulate
    if load is None:
        from ..io.capture import load_capture as load
    samples = []
    with tempfile.TemporaryDirectory(dir=work_dir) as tmp:
        for seed in seeds:
            out_dir = Path(tmp) / f"{scenario}-{seed}"
            simulate(scenario, out_dir, seed=seed, index=seed, lidar=False)
            samples += samples_from_capture(load(out_dir), seed=seed, **options)
    return samples


def simulate_radar_only_samples(
    seeds: Iterable[int], *, scenario: str = "radar-only", **options: object
) -> list[BoxSample]:
    """Like :func:`collect_radar_only_samples`, in memory: the same scene, radar signal
    (int16-quantised, thermal noise) and truth as a written capture, without the
    file round trip (scene ``index = seed``; noise seeded by ``seed``)."""
    from ..radar.array import mmwcas_array
    from ..sim.bundle import object_truth
    from ..sim.radar_signal import simulate_scene
    from ..sim.scenarios import make_scene, scene_config

    array = mmwcas_array()
    samples = []
    for seed in seeds:
        scene = make_scene(scenario, seed=seed, index=seed)
        config = scene_config(scene)
        cube = simulate_scene(scene, config=config, array=array, n_frames=1, seed=seed)[0]
        objects = radar_only_objects_from_cube(cube, config, array, classifier=None,
                                               **options)
        for obj in scene.objects:
            if not obj.of_interest:
                continue
            truth = object_truth(scene, obj)
            match = _truth_match(objects, truth)
            if match is not None:
                samples.append(BoxSample(match.range_m, match.length_m, match.width_m,
                                         class_of_label(truth.label),
                                         match.depth_m - truth.depth_m, seed))
    return samples


def _seed_range(text: str) -> list[int]:
    seeds = []
    for part in text.split(","):
        if "-" in part:
            low, high = part.split("-")
            seeds += list(range(int(low), int(high) + 1))
        else:
            seeds.append(int(part))
    return seeds


def main(argv: list[str] | None = None) -> int:
    """Learn the thresholds on training seeds, report on test seeds, write the file."""
    parser = argparse.ArgumentParser(prog="python -m metamoran.fusion.radar_only_fit")
    parser.add_argument("--train-seeds", default="0-59")
    parser.add_argument("--test-seeds", default="1000-1039")
    parser.add_argument("--scenario", default="radar-only")
    parser.add_argument("--out", default=None, help="classifier JSON (default: packaged)")
    parser.add_argument("--samples-out", default=None, help="also write the samples (JSON)")
    parser.add_argument("--source", choices=("capture", "scene"), default="capture",
                        help="capture: write and load bundles; scene: in memory")
    args = parser.parse_args(argv)
    train_seeds, test_seeds = _seed_range(args.train_seeds), _seed_range(args.test_seeds)
    if set(train_seeds) & set(test_seeds):
        parser.error("training and test seeds must differ")
    collect = (collect_radar_only_samples if args.source == "capture"
               else simulate_radar_only_samples)
    train = collect(train_seeds, scenario=args.scenario)
    test = collect(test_seeds, scenario=args.scenario)
    provenance = {
        "scenario": args.scenario,
        "source": args.source,
        "train_seeds": args.train_seeds,
        "n_train": len(train),
        "test_seeds": args.test_seeds,
        "made_by": "python -m metamoran.fusion.radar_only_fit "
                   + " ".join(argv if argv is not None else sys.argv[1:]),
        "date_utc": _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%dT%H:%M:%SZ"),
        "features": "length_m, width_m of the strongest cluster's range x cross-range box "
                    "(metamoran.fusion.radar_only.box_size_m)",
    }
    classifier = fit_radar_only_classifier(train, provenance=provenance)
    train_report = evaluate_radar_only_classifier(classifier, train)
    test_report = evaluate_radar_only_classifier(classifier, test)
    classifier = RadarOnlyClassifier(
        classifier.range_edges_m, classifier.length_threshold_m, classifier.width_threshold_m,
        provenance={**provenance, "train": train_report, "test": test_report},
    )
    from importlib import resources

    from ..io.atomic import atomic_write_json

    out = Path(args.out) if args.out else Path(
        str(resources.files("metamoran").joinpath("data/radar_only_classifier.json"))
    )
    atomic_write_json(out, classifier.to_dict())
    if args.samples_out:
        atomic_write_json(Path(args.samples_out), {"train": [asdict(s) for s in train],
                                                   "test": [asdict(s) for s in test]})
    print(json.dumps({"out": str(out), "train": train_report, "test": test_report}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
