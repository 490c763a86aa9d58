"""Radar-only mode: depth, sparse image and car vs person/sign when the camera fails.

Paper Sec. 6.2 ("Vision Impediments"): without camera priors Metamoran only works in
clutter-free scenes at short range (0-20 m). Every CFAR peak of the range-azimuth
heatmap is then an object's; the peaks close to the strongest reflector form a
cluster, the tightest range x cross-range box around it gives the object's size, and
range-dependent thresholds on the box's length and width separate car-like objects
from person/stop-sign-like ones (a size feature cannot tell a person from a sign). The
object's depth is the nearest point of its cluster (the paper's d*) and the cluster's
points are its sparse depth image.

:func:`camera_failure_reason` decides when the mode applies (no image; a dark,
washed-out or contrast-free frame; a segmentation with no object of interest).
:func:`radar_only_objects` is the detector-classifier; :func:`run_radar_only` is the
pipeline's hook. The thresholds live in the versioned data file
``metamoran/data/radar_only_classifier.json`` written by
:mod:`metamoran.fusion.radar_only_fit` from labelled simulated captures.

References
----------
Paper Sec. 6.2 and Sec. 8 ("Vision Impediments": clutter-free, 0-20 m, 4.2 cm
resolution, car vs person/sign by bounding-box size).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from importlib import resources
from os import PathLike

import numpy as np
from sklearn.cluster import DBSCAN

from ..errors import InputError
from ..io.json_fields import read_json_object
from ..radar.array import AntennaArray
from ..radar.beamforming.fft import FFTBeamformer
from ..radar.cfar import cfar_2d, find_peaks
from ..radar.config import RadarConfig
from ..radar.processing import range_bin_to_m, range_fft
from ..types import OBJECT_LABELS, Capture, Segmentation

__all__ = [
    "CAR",
    "PERSON_OR_SIGN",
    "RadarOnlyClassifier",
    "RadarOnlyObject",
    "box_size_m",
    "camera_failure_reason",
    "load_radar_only_classifier",
    "radar_only_objects",
    "radar_only_objects_from_cube",
    "radar_only_range_m",
    "run_radar_only",
]

CAR = "car"
PERSON_OR_SIGN = "person/sign"
CLASSIFIER_FORMAT = "metamoran.radar_only_classifier"
CLASSIFIER_VERSION = 1

DARK_MEAN_LUMINANCE = 0.08
"""Mean luminance (0-1) below which a frame is too dark to segment.

Chosen for 8-bit frames: 0.08 is about 20/255, a night-time or lens-covered frame;
an exposed outdoor frame has a mean of 0.2-0.6 (the paper's Sec. 6.2 "poor lighting").
"""

BRIGHT_MEAN_LUMINANCE = 0.92
"""Mean luminance (0-1) above which a frame is washed out (glare, fog, overexposure)."""

MIN_RMS_CONTRAST = 0.03
"""RMS contrast (std of luminance, 0-1) below which a frame has no usable structure.

Segmentation fails "if there is no contrast between the object and the background"
(paper Sec. 6.2); 0.03 is about 8 grey levels of 8 bits, below the texture of any
lit outdoor scene.
"""


# --- when the mode applies -----------------------------------------------------------------


def camera_failure_reason(
    image: np.ndarray | None,
    segmentation: Segmentation | None = None,
    *,
    dark_mean: float = DARK_MEAN_LUMINANCE,
    bright_mean: float = BRIGHT_MEAN_LUMINANCE,
    min_contrast: float = MIN_RMS_CONTRAST,
    labels: tuple[str, ...] = OBJECT_LABELS,
    check_segmentation: bool = True,
) -> str | None:
    """Why the camera cannot guide the radar, or ``None`` when it can.

    Parameters
    ----------
    image : ndarray (H, W, 3) or (H, W), uint8 or float in [0, 1], or None
        The camera frame; ``None`` means no image (camera failure).
    segmentation : Segmentation, optional
        The instance segmentation of the frame.
    dark_mean, bright_mean : float
        Bounds on the mean luminance (Rec. 601 luma, 0-1).
    min_contrast : float
        Minimum RMS contrast (standard deviation of luminance, 0-1).
    labels : tuple of str
        Labels of objects of interest.
    check_segmentation : bool
        Also fail when ``segmentation`` is missing or holds no non-empty instance with
        a label in ``labels``.

    Returns
    -------
    str or None
        A short reason (``"no image"``, ``"dark frame (mean 0.03)"``, ...), or ``None``.

    References
    ----------
    Paper Sec. 6.2: camera failure from lighting, weather, or no contrast.
    """
    if image is None:
        return "no image"
    luminance = _luminance(np.asarray(image))
    mean, contrast = float(luminance.mean()), float(luminance.std())
    if mean < dark_mean:
        return f"dark frame (mean luminance {mean:.3f} < {dark_mean})"
    if mean > bright_mean:
        return f"washed-out frame (mean luminance {mean:.3f} > {bright_mean})"
    if contrast < min_contrast:
        return f"no contrast (RMS contrast {contrast:.3f} < {min_contrast})"
    if check_segmentation:
        if segmentation is None:
            return "no segmentation"
        usable = [
            inst for inst in segmentation.instances
            if inst.label in labels and np.any(inst.mask)
        ]
        if not usable:
            return "segmentation found no object of interest"
    return None


def _luminance(image: np.ndarray) -> np.ndarray:
    values = image.astype(np.float64)
    if np.issubdtype(image.dtype, np.integer):
        values = values / float(np.iinfo(image.dtype).max)
    if values.ndim == 3:
        values = values[..., :3] @ np.array([0.299, 0.587, 0.114])
    return values


# --- classifier -------------------------------------------------------------------------


@dataclass(frozen=True)
class RadarOnlyClassifier:
    """Range-dependent box-size thresholds: car if length or width reaches its threshold.

    ``range_edges_m`` (n + 1,) bound n range buckets; bucket ``i`` has thresholds
    ``length_threshold_m[i]`` and ``width_threshold_m[i]`` (``inf`` = feature unused).
    ``provenance`` records how the thresholds were learned.
    """

    range_edges_m: tuple[float, ...]
    length_threshold_m: tuple[float, ...]
    width_threshold_m: tuple[float, ...]
    version: int = CLASSIFIER_VERSION
    provenance: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        n = len(self.range_edges_m) - 1
        if n < 1 or len(self.length_threshold_m) != n or len(self.width_threshold_m) != n:
            raise ValueError("need n + 1 range edges and n thresholds of each kind")
        if any(b <= a for a, b in zip(self.range_edges_m, self.range_edges_m[1:], strict=False)):
            raise ValueError(f"range_edges_m must increase, got {self.range_edges_m}")

    def bucket(self, range_m: float) -> int:
        """Index of the range bucket of ``range_m`` (clamped to the first/last)."""
        index = int(np.searchsorted(self.range_edges_m, range_m, side="right")) - 1
        return min(max(index, 0), len(self.length_threshold_m) - 1)

    def margin(self, range_m: float, length_m: float, width_m: float) -> float:
        """``max(length / L_t, width / W_t)``: >= 1 means car."""
        i = self.bucket(range_m)
        return max(_ratio(length_m, self.length_threshold_m[i]),
                   _ratio(width_m, self.width_threshold_m[i]))

    def classify(self, range_m: float, length_m: float, width_m: float) -> str:
        """``"car"`` or ``"person/sign"``."""
        return CAR if self.margin(range_m, length_m, width_m) >= 1.0 else PERSON_OR_SIGN

    def to_dict(self) -> dict:
        return {
            "format": CLASSIFIER_FORMAT,
            "version": self.version,
            "rule": "car if box length_m >= length_threshold_m or box width_m >= "
                    "width_threshold_m of the range bucket (null = feature unused)",
            "buckets": [
                {
                    "range_min_m": self.range_edges_m[i],
                    "range_max_m": self.range_edges_m[i + 1],
                    "length_threshold_m": _finite_or_none(self.length_threshold_m[i]),
                    "width_threshold_m": _finite_or_none(self.width_threshold_m[i]),
                }
                for i in range(len(self.length_threshold_m))
            ],
            "provenance": self.provenance,
        }

    @classmethod
    def from_dict(cls, doc: dict, *, path: str | PathLike | None = None) -> RadarOnlyClassifier:
        if not isinstance(doc, dict) or doc.get("format") != CLASSIFIER_FORMAT:
            raise InputError(path, "format", expected=CLASSIFIER_FORMAT,
                             found=doc.get("format") if isinstance(doc, dict) else type(doc))
        if doc.get("version") != CLASSIFIER_VERSION:
            raise InputError(path, "version", expected=CLASSIFIER_VERSION, found=doc.get("version"))
        buckets = doc.get("buckets")
        if not isinstance(buckets, list) or not buckets:
            raise InputError(path, "buckets", expected="non-empty list", found=buckets)
        try:
            edges = [float(buckets[0]["range_min_m"])] + [float(b["range_max_m"]) for b in buckets]
            length = [_none_to_inf(b["length_threshold_m"]) for b in buckets]
            width = [_none_to_inf(b["width_threshold_m"]) for b in buckets]
        except (KeyError, TypeError, ValueError) as exc:
            raise InputError(path, "bucket entry", expected="range_min_m, range_max_m, "
                             "length_threshold_m, width_threshold_m", found=repr(exc)) from None
        try:
            return cls(tuple(edges), tuple(length), tuple(width),
                       version=CLASSIFIER_VERSION, provenance=dict(doc.get("provenance", {})))
        except ValueError as exc:
            raise InputError(
                path, "buckets", expected="consistent buckets", found=str(exc)
            ) from None


def _ratio(value: float, threshold: float) -> float:
    if not np.isfinite(threshold):
        return 0.0
    return value / threshold if threshold > 0 else math.inf


def _finite_or_none(value: float) -> float | None:
    return round(float(value), 4) if np.isfinite(value) else None


def _none_to_inf(value: object) -> float:
    return math.inf if value is None else float(value)


def load_radar_only_classifier(path: str | PathLike | None = None) -> RadarOnlyClassifier:
    """Read a classifier file; default the packaged ``data/radar_only_classifier.json``."""
    if path is None:
        path = resources.files("metamoran").joinpath("data/radar_only_classifier.json")
        if not path.is_file():
            raise InputError(path, "radar-only classifier", expected="a file",
                             found="missing (run python -m metamoran.fusion.radar_only_fit)")
    where = str(path)
    doc = read_json_object(where, "radar-only classifier")
    return RadarOnlyClassifier.from_dict(doc, path=where)


# --- detection, clustering, box -------------------------------------------------------------


@dataclass(frozen=True)
class RadarOnlyObject:
    """One object found without the camera.

    Attributes
    ----------
    label : str
        ``"car"`` or ``"person/sign"`` (``""`` when no classifier was given).
    depth_m : float
        Range of the nearest point of the cluster (the paper's d*).
    azimuth_span_rad : (float, float)
        Azimuth interval of the cluster's points.
    length_m, width_m : float
        Range and cross-range extent of the tightest box around the points, in the
        frame of the cluster's mean bearing.
    points_m : ndarray (n, 3)
        The cluster's peaks in the radar frame: the sparse depth image.
    peak_power_db : float
        Power of the strongest peak of the cluster, dB (arbitrary reference).
    confidence : float
        0.5 at the classifier's threshold, towards 1 far from it.
    """

    label: str
    depth_m: float
    azimuth_span_rad: tuple[float, float]
    length_m: float
    width_m: float
    points_m: np.ndarray
    peak_power_db: float
    confidence: float

    @property
    def range_m(self) -> float:
        """Range of the box centre along the mean bearing (the classifier's range)."""
        return float(np.median(np.linalg.norm(self.points_m[:, :2], axis=1)))


def radar_only_objects(
    capture: Capture,
    *,
    cube: np.ndarray | None = None,
    classifier: RadarOnlyClassifier | None | str = "default",
    **options: object,
) -> list[RadarOnlyObject]:
    """Objects of a capture found and classified from the radar alone.

    Parameters
    ----------
    capture : Capture
        Its radar configuration and array are used.
    cube : ndarray, optional
        The (calibrated) frame; ``capture.radar_cube()`` when absent.
    classifier : RadarOnlyClassifier or None or "default"
        ``"default"`` loads the packaged thresholds; ``None`` leaves labels empty
        (used when learning the thresholds).
    **options
        Passed to :func:`radar_only_objects_from_cube`. Without ``max_range_m``, a
        classifier bounds the range to the one it was learned over
        (:func:`radar_only_range_m`).

    Returns
    -------
    list of RadarOnlyObject
        Strongest first.
    """
    cube = capture.radar_cube() if cube is None else cube
    if isinstance(classifier, str):
        classifier = load_radar_only_classifier()
    if classifier is not None:
        options.setdefault("max_range_m", radar_only_range_m(classifier))
    return radar_only_objects_from_cube(
        cube, capture.config, capture.array, classifier=classifier, **options
    )


def radar_only_objects_from_cube(
    cube: np.ndarray,
    config: RadarConfig,
    array: AntennaArray,
    *,
    classifier: RadarOnlyClassifier | None = None,
    pfa: float = 1e-6,
    guard_cells: tuple[int, int] | None = None,
    training_cells: tuple[int, int] | None = None,
    dynamic_range_db: float = 40.0,
    object_threshold_db: float = 15.0,
    cluster_eps_m: float = 3.0,
    min_range_m: float = 0.5,
    max_range_m: float | None = None,
    n_azimuth_fft: int = 512,
    azimuth_window: str | None = "hann",
    max_objects: int | None = None,
    clutter_floor: bool = True,
    clutter_margin_sigmas: float = 3.0,
    min_clutter_points: int = 40,
) -> list[RadarOnlyObject]:
    """CFAR peaks, DBSCAN clusters, boxes, depth and class of each object.

    Parameters
    ----------
    cube : ndarray, complex, shape (loops, tx, rx, samples)
    config, array : RadarConfig, AntennaArray
    classifier : RadarOnlyClassifier, optional
        Labels the objects; ``None`` leaves ``label`` empty.
    pfa, guard_cells, training_cells : CA-CFAR design on the (range, azimuth) power
        map (:func:`metamoran.radar.cfar.cfar_2d`). By default the guard covers the
        Hann main lobes: 3 range bins, and ``2 n_azimuth_fft / n_ula + 1`` azimuth bins
        (the zero-padded azimuth FFT oversamples the 86-element beam); the training
        band is 8 range bins and twice the azimuth guard.
    dynamic_range_db : float
        Peaks more than this below the strongest peak of their cluster are dropped.
        Sidelobes of strong peaks are removed before clustering
        (:func:`_reject_sidelobes`), so this only bounds what a box may include.
    object_threshold_db : float
        Clusters whose strongest peak is more than this below the scene's strongest are
        not reported as objects (in a clutter-free scene they are multipath or
        sidelobe residue).
    cluster_eps_m : float
        DBSCAN neighbourhood radius on (x, y), metres (``min_samples = 1``, so every
        peak belongs to a cluster). 3 m joins the few strong scatterers along one
        car's body (wheels, panels, corners; a 2.7 m wheelbase apart) and keeps
        objects more than 3 m apart separate. On the simulator's ``radar-only``
        scenes 2 m split a car into its strong points (held-out accuracy 85 %
        against 97.5 % with 3 m, same thresholds learning).
    min_range_m, max_range_m : float
        Range window of the peaks (DC leakage below ``min_range_m``).
    n_azimuth_fft : int
        Azimuth FFT length of the 86-element ULA.
    azimuth_window : str or None
        Taper across the ULA (default Hann: sidelobes 31 dB down).
    max_objects : int, optional
        At most this many objects.
    clutter_floor : bool
        Drop peaks that do not rise above the distributed ground return
        (:func:`_above_clutter_floor`): "clutter-free" scenes still have a ground,
        whose patches near the radar are as strong as a person at 10 m.
    clutter_margin_sigmas : float
        Margin of the floor in robust standard deviations of the peaks about it.
    min_clutter_points : int
        With fewer CFAR peaks than this there is no ground field to model and no peak
        is dropped.

    Returns
    -------
    list of RadarOnlyObject
        Strongest first.

    Notes
    -----
    The scene is static, so the loops are averaged coherently before beamforming
    (:class:`~metamoran.radar.beamforming.fft.FFTBeamformer` on one snapshot; equal to
    averaging the loops' beams, with the full coherent gain). Each peak's sub-bin
    (range, azimuth) position comes from :func:`metamoran.radar.cfar.find_peaks`; its
    point is ``(r sin az, r cos az, 0)`` (the elevation aperture of the MMWCAS is too
    small to place points in height). The box is axis-aligned in the frame of the
    cluster's mean bearing: length along the bearing (range extent), width across
    it (cross-range extent).

    References
    ----------
    Paper Sec. 6.2 (clustering around the strongest reflector, tightest box, range-
    specific thresholds on length and width) and Sec. 8 ("Vision Impediments").
    """
    power, range_m, azimuth_rad = _range_azimuth_power(
        cube, config, array, n_azimuth_fft=n_azimuth_fft, azimuth_window=azimuth_window
    )
    azimuth_guard = int(math.ceil(2 * n_azimuth_fft / len(array.azimuth_ula()[0]))) + 1
    guard_cells = (3, azimuth_guard) if guard_cells is None else guard_cells
    training_cells = (8, 2 * azimuth_guard) if training_cells is None else training_cells
    points, powers = _cfar_points(
        power, range_m, azimuth_rad, config,
        pfa=pfa, guard_cells=guard_cells, training_cells=training_cells,
        min_range_m=min_range_m, max_range_m=max_range_m,
    )
    keep = _reject_sidelobes(points, powers, config, array)
    points, powers = points[keep], powers[keep]
    if clutter_floor:
        keep = _above_clutter_floor(points, powers, margin_sigmas=clutter_margin_sigmas,
                                    min_points=min_clutter_points)
        points, powers = points[keep], powers[keep]
    if len(points) == 0:
        return []
    clusters = _clusters(points, powers, eps_m=cluster_eps_m)
    strongest_db = 10.0 * np.log10(powers.max())
    objects = []
    for members in clusters:
        cluster_db = 10.0 * np.log10(powers[members])
        if cluster_db.max() < strongest_db - object_threshold_db:
            continue
        members = members[cluster_db >= cluster_db.max() - dynamic_range_db]
        objects.append(_make_object(points[members], float(10 * np.log10(powers[members].max())),
                                    classifier))
    objects.sort(key=lambda obj: -obj.peak_power_db)
    return objects if max_objects is None else objects[:max_objects]


def _range_azimuth_power(
    cube: np.ndarray,
    config: RadarConfig,
    array: AntennaArray,
    *,
    n_azimuth_fft: int,
    azimuth_window: str | None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(range, azimuth) power of the loop-averaged (static) frame."""
    cube = np.asarray(cube)
    if cube.ndim != 4 or cube.shape[1:] != (array.n_tx, array.n_rx, config.n_samples):
        raise ValueError(
            "radar cube shape: expected (loops, "
            f"{array.n_tx}, {array.n_rx}, {config.n_samples}), found {cube.shape}"
        )
    static = range_fft(cube.mean(axis=0, keepdims=True))
    range_m = range_bin_to_m(np.arange(static.shape[-1]), config, static.shape[-1])
    static = static * _fresnel_focus(array, range_m, config.wavelength_m)[None]
    beamformer = FFTBeamformer(n_fft=n_azimuth_fft, window=azimuth_window)
    power, azimuth_rad = beamformer.azimuth_power(static, config, array)
    return power, range_m, azimuth_rad


def _fresnel_focus(array: AntennaArray, range_m: np.ndarray, wavelength_m: float) -> np.ndarray:
    """(tx, rx, range) phase factors focusing the far-field beamformer at each range.

    The two-way path to a point at range R and azimuth az is, to second order in the
    element offsets, ``2R - (x_t + x_r) sin(az) + (x_t^2 + x_r^2) cos^2(az) / (2R)``.
    The far-field FFT beamformer models only the linear term; at 5 m the quadratic
    one reaches about 1 rad across the 0.17 m MMWCAS aperture (far field begins at
    2 D^2 / lambda ~ 15 m) and raises sidelobes that look like extra scatterers at
    the same range. Multiplying by ``exp(-j 2 pi (x_t^2 + x_r^2) / (2 R lambda))``
    removes it at boresight (the ``cos^2`` factor is left out: 25 % of it remains at
    30 deg). Bins below 0.1 m are left unfocused.
    """
    x_tx = array.tx_positions_m[:, 0]
    x_rx = array.rx_positions_m[:, 0]
    square_m2 = x_tx[:, None] ** 2 + x_rx[None, :] ** 2
    inverse_range = np.where(range_m > 0.1, 1.0 / np.maximum(range_m, 0.1), 0.0)
    phase = -np.pi * square_m2[..., None] * inverse_range[None, None, :] / wavelength_m
    return np.exp(1j * phase).astype(np.complex64)


def _cfar_points(
    power: np.ndarray,
    range_m: np.ndarray,
    azimuth_rad: np.ndarray,
    config: RadarConfig,
    *,
    pfa: float,
    guard_cells: tuple[int, int],
    training_cells: tuple[int, int],
    min_range_m: float,
    max_range_m: float | None,
) -> tuple[np.ndarray, np.ndarray]:
    """Sub-bin CFAR peaks as (n, 3) radar-frame points and their powers."""
    cfar = cfar_2d(power, method="ca", guard_cells=guard_cells, training_cells=training_cells,
                   pfa=pfa, boundary=("reflect", "reflect"))
    peaks = find_peaks(power, cfar, boundary=("reflect", "reflect"))
    if not peaks:
        return np.zeros((0, 3)), np.zeros(0)
    position = np.array([p.position for p in peaks])
    ranges = np.interp(position[:, 0], np.arange(len(range_m)), range_m)
    azimuths = np.interp(position[:, 1], np.arange(len(azimuth_rad)), azimuth_rad)
    upper = config.max_range_m if max_range_m is None else max_range_m
    keep = (ranges >= min_range_m) & (ranges <= upper)
    ranges, azimuths = ranges[keep], azimuths[keep]
    points = np.stack(
        [ranges * np.sin(azimuths), ranges * np.cos(azimuths), np.zeros_like(ranges)], axis=1
    )
    return points, np.array([p.power for p in peaks])[keep]


HANN_FIRST_SIDELOBE_DB = -31.5
"""Peak level of a Hann window's first sidelobe (F. J. Harris, "On the use of windows
for harmonic analysis with the DFT", Proc. IEEE 66(1), 1978, Table I), at 2.5 bins;
the sidelobes then fall 18 dB per octave."""


def _hann_sidelobe_envelope(offset_bins: np.ndarray) -> np.ndarray:
    """Power bound of Hann sidelobes ``offset_bins`` (natural bins) from a peak, +6 dB.

    1 inside the main lobe (|offset| <= 2), else ``4 * 10^(-3.15) * (2.5 / |offset|)^6``.
    """
    offset = np.abs(offset_bins)
    level = 4.0 * 10.0 ** (HANN_FIRST_SIDELOBE_DB / 10.0) * (2.5 / np.maximum(offset, 2.5)) ** 6
    return np.where(offset <= 2.0, 1.0, np.minimum(level, 1.0))


def _reject_sidelobes(
    points_m: np.ndarray, powers: np.ndarray, config: RadarConfig, array: AntennaArray
) -> np.ndarray:
    """Mask of peaks that no stronger peak's range or azimuth sidelobes explain.

    Offsets are measured in natural bins: range bins (``range_resolution_m``) and
    ULA beams (``delta sin(az) * n_ula * spacing / lambda``); the bound is the product
    of :func:`_hann_sidelobe_envelope` along both (separable windows).
    """
    ranges = np.linalg.norm(points_m, axis=1)
    sines = points_m[:, 0] / np.maximum(ranges, 1e-9)
    n_ula = len(array.azimuth_ula()[0])
    beam_scale = n_ula * array.element_spacing_m / config.wavelength_m
    order = np.argsort(-powers)
    keep = np.zeros(len(powers), dtype=bool)
    kept: list[int] = []
    for i in order:
        if kept:
            k = np.array(kept)
            bound = powers[k] * _hann_sidelobe_envelope(
                (ranges[i] - ranges[k]) / config.range_resolution_m
            ) * _hann_sidelobe_envelope((sines[i] - sines[k]) * beam_scale)
            if np.any(powers[i] < bound):
                continue
        keep[i] = True
        kept.append(i)
    return keep


def _above_clutter_floor(
    points_m: np.ndarray, powers: np.ndarray, *, margin_sigmas: float, min_points: int
) -> np.ndarray:
    """Peaks above the ground-clutter floor fitted to all peaks against log-range.

    A constant-gamma ground (sigma0 = gamma sin(psi)) gives peaks whose power falls
    as a power law of range; objects are a few peaks far above it. The floor is the
    Theil-Sen line of peak power (dB) against log10(range) over all peaks (robust to
    the object's peaks, a minority) plus ``margin_sigmas`` robust standard deviations
    (1.4826 MAD) of the residuals. Returns a boolean mask of the peaks above it.
    """
    from scipy.stats import theilslopes

    if len(powers) < min_points:
        return np.ones(len(powers), dtype=bool)
    log_range = np.log10(np.linalg.norm(points_m, axis=1))
    power_db = 10.0 * np.log10(powers)
    slope, intercept, _, _ = theilslopes(power_db, log_range)
    residual = power_db - (intercept + slope * log_range)
    centre = np.median(residual)
    sigma = 1.4826 * np.median(np.abs(residual - centre))
    return residual > centre + margin_sigmas * sigma


def _clusters(points_m: np.ndarray, powers: np.ndarray, *, eps_m: float) -> list[np.ndarray]:
    """DBSCAN clusters on (x, y), each as member indices, strongest cluster first."""
    labels = DBSCAN(eps=eps_m, min_samples=1).fit_predict(points_m[:, :2])
    clusters = [np.flatnonzero(labels == k) for k in np.unique(labels)]
    return sorted(clusters, key=lambda members: -powers[members].max())


def box_size_m(points_m: np.ndarray) -> tuple[float, float]:
    """(length, width): range and cross-range extent in the frame of the mean bearing."""
    xy = points_m[:, :2]
    bearing = np.arctan2(xy[:, 0].mean(), xy[:, 1].mean())
    along = np.array([math.sin(bearing), math.cos(bearing)])
    across = np.array([math.cos(bearing), -math.sin(bearing)])
    return float(np.ptp(xy @ along)), float(np.ptp(xy @ across))


def _make_object(
    points_m: np.ndarray, peak_power_db: float, classifier: RadarOnlyClassifier | None
) -> RadarOnlyObject:
    ranges = np.linalg.norm(points_m, axis=1)
    azimuths = np.arctan2(points_m[:, 0], points_m[:, 1])
    length_m, width_m = box_size_m(points_m)
    label, confidence = "", 0.0
    if classifier is not None:
        centre_range_m = float(np.median(ranges))
        margin = classifier.margin(centre_range_m, length_m, width_m)
        label = CAR if margin >= 1.0 else PERSON_OR_SIGN
        confidence = 1.0 if margin == 0.0 or not np.isfinite(margin) else float(
            np.clip(0.5 + 0.5 * abs(math.log2(margin)), 0.5, 1.0)
        )
    return RadarOnlyObject(
        label=label,
        depth_m=float(ranges.min()),
        azimuth_span_rad=(float(azimuths.min()), float(azimuths.max())),
        length_m=length_m,
        width_m=width_m,
        points_m=points_m,
        peak_power_db=peak_power_db,
        confidence=confidence,
    )


# --- pipeline hook ------------------------------------------------------------------------


def radar_only_range_m(classifier: RadarOnlyClassifier) -> float:
    """The farthest range the classifier's thresholds were learned for, metres (its last
    bucket's edge; the paper's radar-only mode is for clutter-free scenes at 0-20 m,
    Sec. 6.2). Beyond it a box of clutter would be labelled by extrapolated thresholds:
    facades and poles at 90 m became "person/sign" objects on ``long-range-moving``
    scenes whose far target the segmentation missed."""
    return float(classifier.range_edges_m[-1])


def run_radar_only(
    capture: Capture,
    *,
    cube: np.ndarray | None = None,
    classifier: RadarOnlyClassifier | None | str = "default",
    first_id: int = 1,
    **options: object,
) -> list:
    """Pipeline hook: radar-only objects as ``ObjectResult`` records, ids from ``first_id``.

    Each object has status ``ok``, ``label`` ``car`` or ``person/sign``, ``depth_m`` =
    d*, its azimuth span in degrees, the cluster as depth image and a note with the
    box size. Ids number the objects strongest first (the pipeline may renumber).
    """
    from .result import ObjectResult

    objects = radar_only_objects(capture, cube=cube, classifier=classifier, **options)
    results = []
    for k, obj in enumerate(objects):
        results.append(
            ObjectResult(
                id=first_id + k,
                label=obj.label,
                status="ok",
                depth_m=obj.depth_m,
                azimuth_deg=tuple(math.degrees(a) for a in obj.azimuth_span_rad),
                confidence=obj.confidence,
                points_m=obj.points_m,
                notes=[f"radar-only: box {obj.length_m:.2f} m (range) x {obj.width_m:.2f} m "
                       f"(cross-range), {len(obj.points_m)} peaks"],
            )
        )
    return results
