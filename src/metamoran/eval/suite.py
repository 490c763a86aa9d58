"""Scene suites: the ``paper`` suite (about 400 scenes), real-capture suites, subsets.

A scene spec is a small JSON dict the Dask runner hashes and ships to a worker:

``{"scenario": "depth-los", "seed": 0, "index": 12, "stratum": "depth-los/car"}``
    a simulated scene (:func:`metamoran.sim.scenarios.make_scene` numbering), or
``{"capture": "/abs/path/bundle", "stratum": "captures/car", ...}``
    a real capture bundle (CAPTURE_FORMAT.md) scored against its ``truth.json`` or
    ``lidar.npy``.

References
----------
Paper Sec. 9 (microbenchmarks: 81 line-of-sight reflectivity settings, 7 stop-sign and
8 car orientations), Sec. 10.1 (146 depth samples at two clutter-rich sites, LOS and
PLOS, car / person / stop sign, 3-58 m), Sec. 10.2 (static cars to 90 m, tried to 95 m;
moving objects to 320 m), Sec. 10.4 (radar-only, 0-20 m).
"""

from __future__ import annotations

import json
import math
from collections import defaultdict
from collections.abc import Sequence
from dataclasses import dataclass
from os import PathLike
from pathlib import Path

from ..errors import InputError
from ..sim.scenarios import (
    ORIENTATION_CAR_YAWS_DEG,
    ORIENTATION_SIGN_YAWS_DEG,
    REFLECTIVITY_DISTANCES_M,
)

__all__ = ["SuitePart", "PAPER_SUITE", "SUITES", "paper_suite", "capture_suite",
           "stratified_subset", "strata_of", "interleave_strata"]

_LABELS = ("car", "person", "stop sign")


@dataclass(frozen=True)
class SuitePart:
    """``n_scenes`` scenes of one simulator scenario (indices ``0 .. n_scenes - 1``)."""

    scenario: str
    n_scenes: int
    source: str


PAPER_SUITE = (
    SuitePart("depth-los", 73, "Sec. 10.1: 146 depth samples, half LOS"),
    SuitePart("depth-plos", 73, "Sec. 10.1: the other half partly occluded by carts"),
    SuitePart("long-range-static", 30, "Sec. 10.2: static cars 60-95 m (paper: to 90 m)"),
    SuitePart("long-range-moving", 90, "Sec. 10.2: moving car / person / sign 60-320 m"),
    SuitePart("radar-only", 36, "Sec. 10.4: camera failure, clutter-free, 0-20 m"),
    SuitePart("reflectivity", 81, "Sec. 9.1: 81 LOS settings, 10-50 m"),
    SuitePart("orientation",
              len(ORIENTATION_SIGN_YAWS_DEG) + len(ORIENTATION_CAR_YAWS_DEG),
              "Sec. 9.2: 7 stop-sign and 8 car angles at 4 m"),
)
"""The ``paper`` suite: 146 depth + 30 + 90 + 36 + 81 + 15 = 398 scenes."""

SUITES = {"paper": PAPER_SUITE}
"""Named suites of :func:`paper_suite` (``metamoran eval --suite``)."""


def _reflectivity_distance_m(index: int) -> float:
    """Distance of reflectivity scene ``index`` (as ``sim.scenarios`` assigns it)."""
    from ..sim.scenarios import REFLECTIVITY_DISTANCES_M

    return float(REFLECTIVITY_DISTANCES_M[index % len(REFLECTIVITY_DISTANCES_M)])


def _label_of(scenario: str, index: int) -> str:
    """The target class a scenario gives scene ``index`` (sim.scenarios' cycling)."""
    if scenario == "long-range-static":
        return "car"
    if scenario == "reflectivity":
        return _LABELS[(index // len(REFLECTIVITY_DISTANCES_M)) % 3]
    if scenario == "orientation":
        n_sign = len(ORIENTATION_SIGN_YAWS_DEG)
        return "stop sign" if index % (n_sign + len(ORIENTATION_CAR_YAWS_DEG)) < n_sign else "car"
    return _LABELS[index % 3]


def paper_suite(*, seed: int = 0, suite: str = "paper") -> list[dict]:
    """Every scene spec of a named suite, in a fixed order.

    Parameters
    ----------
    seed : int
        Seed of every scene (the scene's own randomness comes from ``(scenario, seed,
        index)``, so specs are reproducible).
    suite : str
        A key of :data:`SUITES`.

    Returns
    -------
    list of dict
        ``{"scenario", "seed", "index", "stratum"}`` with stratum ``scenario/label``
        (``reflectivity/label/<distance>m`` for the reflectivity microbenchmark).
    """
    if suite not in SUITES:
        raise ValueError(f"unknown suite {suite!r}; expected one of {', '.join(SUITES)}")
    specs = []
    for part in SUITES[suite]:
        for index in range(part.n_scenes):
            label = _label_of(part.scenario, index)
            stratum = f"{part.scenario}/{label}"
            if part.scenario == "reflectivity":
                # the 10 -> 50 m ratio needs every distance in any subset
                stratum += f"/{_reflectivity_distance_m(index):g}m"
            specs.append({"scenario": part.scenario, "seed": int(seed), "index": index,
                          "stratum": stratum})
    return specs


def capture_suite(captures_dir: str | PathLike) -> list[dict]:
    """One spec per capture bundle (a folder holding ``capture.json``) under a folder.

    The stratum is ``captures/<label>`` of the bundle's first truth object (``truth.json``)
    or ``captures/unlabelled``.

    Raises
    ------
    InputError
        When the folder does not exist or holds no bundle.
    """
    root = Path(captures_dir)
    if not root.is_dir():
        raise InputError(root, "captures folder", expected="a directory", found="missing")
    bundles = sorted({p.parent.resolve() for p in root.rglob("capture.json")})
    if not bundles:
        raise InputError(root, "captures folder", expected="bundles with capture.json",
                         found="none")
    return [{"capture": str(b), "stratum": f"captures/{_first_truth_label(b)}"}
            for b in bundles]


def _first_truth_label(bundle: Path) -> str:
    try:
        manifest = json.loads((bundle / "capture.json").read_text())
        truth = json.loads((bundle / manifest.get("truth", "truth.json")).read_text())
        return str(truth["objects"][0]["label"])
    except (OSError, ValueError, KeyError, IndexError, TypeError):
        return "unlabelled"


def strata_of(specs: Sequence[dict]) -> dict[str, list[int]]:
    """Indices of ``specs`` grouped by ``stratum``, in first-seen order."""
    groups: dict[str, list[int]] = defaultdict(list)
    for i, spec in enumerate(specs):
        groups[spec.get("stratum", "all")].append(i)
    return dict(groups)


def interleave_strata(specs: Sequence[dict]) -> list[dict]:
    """The same specs reordered round-robin over strata (first of each stratum, then the
    second of each, ...): a run cut short still holds every stratum."""
    groups = list(strata_of(specs).values())
    order = []
    for rank in range(max((len(g) for g in groups), default=0)):
        order += [g[rank] for g in groups if rank < len(g)]
    return [specs[i] for i in order]


def stratified_subset(specs: Sequence[dict], n_scenes: int) -> list[dict]:
    """A subset of ``n_scenes`` specs in which every stratum is represented.

    Parameters
    ----------
    specs : sequence of dict
        The full suite (each with a ``stratum``).
    n_scenes : int
        Wanted size (the whole suite when larger).

    Returns
    -------
    list of dict
        In the suite's order. Every stratum gets one scene; the rest are shared in
        proportion to stratum size (largest remainders), and within a stratum the
        scenes are spread evenly over its indices, each the middle member of its share
        (so distances and angles that cycle with the index are covered). With fewer
        scenes than strata, the middle scene of each of the first ``n_scenes`` strata
        taken round-robin over scenarios (the part of the stratum before ``/``), so as
        many scenarios as possible are represented.

    Notes
    -----
    Middle members, not first ones: a stratum's first scene is its nearest distance or
    first angle, and its cost is not the stratum's. Projected from the 398 scene times
    of one full run (session 8, ``notes/eval.md`` session 9), the first members of a
    16-scene subset gave 477 s for a suite whose own records give 308 s; the middle
    members give 367 s.

    Raises
    ------
    ValueError
        When ``n_scenes`` is not positive.
    """
    n_scenes = int(n_scenes)
    if n_scenes <= 0:
        raise ValueError(f"n_scenes must be positive, got {n_scenes}")
    if n_scenes >= len(specs):
        return list(specs)
    groups = strata_of(specs)
    if n_scenes < len(groups):
        picked = _round_robin_strata(list(groups))[:n_scenes]
        return [specs[i] for i in sorted(_spread(groups[name], 1)[0] for name in picked)]
    quota = _allocate(n_scenes, {k: len(v) for k, v in groups.items()})
    chosen = []
    for name, members in groups.items():
        chosen += _spread(members, quota[name])
    return [specs[i] for i in sorted(chosen)]


def _round_robin_strata(names: list[str]) -> list[str]:
    """Strata interleaved over their scenario prefix: first stratum of each scenario,
    then the second of each, ..."""
    by_scenario: dict[str, list[str]] = defaultdict(list)
    for name in names:
        by_scenario[name.split("/", 1)[0]].append(name)
    order = []
    for rank in range(max(len(v) for v in by_scenario.values())):
        order += [v[rank] for v in by_scenario.values() if rank < len(v)]
    return order


def _allocate(total: int, sizes: dict[str, int]) -> dict[str, int]:
    """One per stratum, then the rest by largest remainder of the proportional share."""
    quota = dict.fromkeys(sizes, 1)
    rest = total - len(sizes)
    population = sum(sizes.values())
    share = {k: rest * n / population for k, n in sizes.items()}
    for k in sizes:
        quota[k] += min(math.floor(share[k]), sizes[k] - 1)
    left = total - sum(quota.values())
    order = sorted(sizes, key=lambda k: (-(share[k] - math.floor(share[k])), k))
    while left > 0:
        progressed = False
        for k in order:
            if left and quota[k] < sizes[k]:
                quota[k] += 1
                left -= 1
                progressed = True
        if not progressed:
            break
    return quota


def _spread(members: list[int], count: int) -> list[int]:
    """``count`` members evenly spaced over the list: the list cut into ``count`` equal
    shares, the middle member of each."""
    if count >= len(members):
        return list(members)
    step = len(members) / count
    return [members[int((k + 0.5) * step)] for k in range(count)]
