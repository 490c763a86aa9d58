"""Detection range against distance (the paper's Fig. "dop_longrange", Sec. 10.2).

:func:`sweep_detection_range` detects a moving target of each class at each range
over seeds (by default on the simulator's ``long-range-moving`` scenes) and returns
its detection rate, SNR and range error per range (:class:`RangeSweep`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...radar.array import AntennaArray
from ...radar.config import RadarConfig
from .detect import detect_moving
from .record import MovingDetection

__all__ = ["SweepCapture", "RangeSweep", "sweep_detection_range"]


@dataclass(frozen=True)
class SweepCapture:
    """One simulated frame (or run of frames) of a range sweep and the truth of its
    moving target.

    ``cube`` is (loops, tx, rx, samples), or (frames, loops, tx, rx, samples) for the
    frame-integrating detector (:func:`detect_moving`).

    ``truth_range_m`` is the target's depth (its nearest scatterer, the paper's d*),
    ``truth_azimuth_rad`` the azimuth of its centroid and ``truth_azimuth_span_rad``
    the (min, max) azimuth of its scatterers.
    """

    cube: np.ndarray
    config: RadarConfig
    array: AntennaArray
    truth_range_m: float
    truth_azimuth_rad: float
    truth_velocity_mps: float
    truth_azimuth_span_rad: tuple[float, float] | None = None


@dataclass(frozen=True)
class RangeSweep:
    """Detection of one class of target against range, over seeds.

    Arrays are (n_ranges, n_seeds); ``snr_db`` and ``range_error_m`` (detected range
    minus true depth) are NaN where the target was missed.
    """

    label: str
    range_m: np.ndarray
    seeds: tuple[int, ...]
    detected: np.ndarray
    snr_db: np.ndarray
    range_error_m: np.ndarray

    @property
    def detection_rate(self) -> np.ndarray:
        """(n_ranges,) fraction of seeds in which the target was detected."""
        return self.detected.mean(axis=1)

    @property
    def max_detection_range_m(self) -> float:
        """Farthest swept range up to which every swept range has a detection rate of
        at least one half (NaN when the nearest one already fails)."""
        reached = float("nan")
        for range_m, rate in zip(self.range_m, self.detection_rate, strict=True):
            if rate < 0.5:
                break
            reached = float(range_m)
        return reached

    def median_snr_db(self) -> np.ndarray:
        """(n_ranges,) median SNR over the seeds where detected (NaN if none)."""
        return _nan_median(self.snr_db)

    def median_abs_range_error_m(self) -> np.ndarray:
        """(n_ranges,) median |range error| over the seeds where detected."""
        return _nan_median(np.abs(self.range_error_m))

    def to_dict(self) -> dict:
        return {
            "label": self.label,
            "range_m": [float(r) for r in self.range_m],
            "seeds": list(self.seeds),
            "detection_rate": [float(r) for r in self.detection_rate],
            "median_snr_db": [_json_float(v) for v in self.median_snr_db()],
            "median_abs_range_error_m": [_json_float(v) for v in self.median_abs_range_error_m()],
            "max_detection_range_m": _json_float(self.max_detection_range_m),
        }


def _nan_median(values: np.ndarray) -> np.ndarray:
    out = np.full(values.shape[0], np.nan)
    for i, row in enumerate(values):
        finite = row[np.isfinite(row)]
        if finite.size:
            out[i] = float(np.median(finite))
    return out


def _json_float(value: float) -> float | None:
    return round(float(value), 3) if np.isfinite(value) else None


def sweep_detection_range(
    ranges_m: np.ndarray,
    *,
    labels: tuple[str, ...] = ("car", "stop sign", "person"),
    seeds: tuple[int, ...] = (0,),
    simulate=None,
    scenario: str = "long-range-moving",
    match_range_m: float = 3.0,
    match_azimuth_deg: float = 1.5,
    n_frames: int = 1,
    **detect_options: object,
) -> dict[str, RangeSweep]:
    """Detect a moving target of each class at each range: SNR and range error curves.

    Parameters
    ----------
    ranges_m : array-like
        Target distances, ascending.
    labels : tuple of str
        Target classes.
    seeds : tuple of int
        Scene seeds (placement, clutter, heading, speed, scatterer phases, noise).
    simulate : callable, optional
        ``simulate(label, range_m, seed) -> SweepCapture``. Default: the simulator's
        ``scenario`` scene (:func:`metamoran.sim.scenarios.make_scene` with that label
        and distance; its own radar preset, ``PRESETS["range-320m"]`` beyond ~100 m)
        rendered by :func:`metamoran.sim.radar_signal.simulate_scene`.
    scenario : str
        Scenario of the default ``simulate``.
    n_frames : int
        Consecutive frames the default ``simulate`` renders and :func:`detect_moving`
        integrates (1: one frame, standard Doppler processing; the paper does not say
        it integrated more).
    match_range_m, match_azimuth_deg : float
        A detection is the target's when within these of its true depth and of its
        azimuth span (a car's strongest scatterer may lie a few metres behind its
        nearest point).
    **detect_options
        Passed to :func:`detect_moving`.

    Returns
    -------
    dict
        ``{label: RangeSweep}``.

    References
    ----------
    Paper Sec. 10.2 and Fig. "dop_longrange": received signal strength and depth error
    against range for a moving car, person and stop sign to 320 m.
    """
    ranges_m = np.asarray(ranges_m, dtype=float)
    if ranges_m.ndim != 1 or np.any(np.diff(ranges_m) <= 0):
        raise ValueError("ranges_m must be a 1-D ascending sequence")
    if n_frames < 1:
        raise ValueError(f"n_frames must be >= 1, got {n_frames}")
    simulate = _scenario_simulator(scenario, n_frames) if simulate is None else simulate
    sweeps = {}
    for label in labels:
        shape = (len(ranges_m), len(seeds))
        detected = np.zeros(shape, dtype=bool)
        snr_db = np.full(shape, np.nan)
        error_m = np.full(shape, np.nan)
        for i, range_m in enumerate(ranges_m):
            for j, seed in enumerate(seeds):
                frame = simulate(label, float(range_m), int(seed))
                det = _match_target(
                    detect_moving(frame.cube, frame.config, frame.array, **detect_options),
                    frame,
                    match_range_m=match_range_m,
                    match_azimuth_rad=math.radians(match_azimuth_deg),
                )
                if det is not None:
                    detected[i, j] = True
                    snr_db[i, j] = det.snr_db
                    error_m[i, j] = det.range_m - frame.truth_range_m
        sweeps[label] = RangeSweep(label, ranges_m, tuple(seeds), detected, snr_db, error_m)
    return sweeps


def _match_target(
    detections: list[MovingDetection],
    frame: SweepCapture,
    *,
    match_range_m: float,
    match_azimuth_rad: float,
) -> MovingDetection | None:
    low, high = frame.truth_azimuth_span_rad or (frame.truth_azimuth_rad,) * 2
    close = [
        det for det in detections
        if abs(det.range_m - frame.truth_range_m) <= match_range_m
        and low - match_azimuth_rad <= det.azimuth_rad <= high + match_azimuth_rad
    ]
    return max(close, key=lambda det: det.snr_db) if close else None


def _scenario_simulator(scenario: str, n_frames: int = 1):
    """``simulate(label, range_m, seed)`` on the simulator's scenario scenes: ``n_frames``
    consecutive complete frames (one: a 4-D cube)."""
    from ...radar.array import mmwcas_array
    from ...sim.radar_signal import simulate_scene
    from ...sim.scenarios import make_scene, scene_config

    array = mmwcas_array()

    def simulate(label: str, range_m: float, seed: int) -> SweepCapture:
        scene = make_scene(scenario, seed=seed, label=label, distance_m=range_m)
        config = scene_config(scene)
        if n_frames > 1:
            config = config.with_(n_frames=n_frames)
        target = next(o for o in scene.objects if o.instance_id == scene.meta["target_id"])
        positions_m = np.asarray(target.scatterers.positions_m)
        centroid_m = positions_m.mean(axis=0)
        line_of_sight = centroid_m / np.linalg.norm(centroid_m)
        cube = simulate_scene(scene, config=config, array=array, n_frames=n_frames, seed=seed)
        cube = cube[0] if n_frames == 1 else cube
        azimuths = np.arctan2(positions_m[:, 0], positions_m[:, 1])
        return SweepCapture(
            cube=cube,
            config=config,
            array=array,
            truth_range_m=float(np.linalg.norm(positions_m, axis=1).min()),
            truth_azimuth_rad=float(math.atan2(centroid_m[0], centroid_m[1])),
            truth_velocity_mps=float(np.dot(target.velocity_mps, line_of_sight)),
            truth_azimuth_span_rad=(float(azimuths.min()), float(azimuths.max())),
        )

    return simulate
