"""Named, seedable scenes mirroring the paper's experiments (Sec. 8-10).

:func:`make_scene` builds one :class:`~metamoran.sim.scene.Scene` of a scenario;
``scene.meta`` records the radar preset it needs (:func:`scene_config`), the site, the
seed and index. The same ``(name, seed, index)`` always gives the same scene.

Scenarios (:data:`SCENARIOS`):

``depth-los`` / ``depth-plos``
    Paper Sec. 10.1: one car, person or stop sign at 3-58 m in line of sight (or partly
    hidden behind shopping carts), any orientation, at one of two clutter-rich sites:
    a parking lot (facades, lamp posts, rows of parked cars, a fence, trees,
    bystanders) and a roadside (a long wall and fence, a parked rail car, poles,
    trees). 4.2 cm bins below ~19 m, 11.6 cm to ~52 m, 30 cm beyond.
``long-range-static``
    Sec. 10.2: a parked car at 60-95 m (:data:`LONG_RANGE_STATIC_DISTANCES_M`, 2.5 m
    steps cycled by index) at a cluttered site (30 cm bins).
``long-range-moving``
    Sec. 10.2: a moving car, person or stop sign at 60-320 m among static clutter about
    20 dB stronger than the target (30 cm bins to ~105 m, 70 cm beyond): class
    ``index % 3`` at distance ``index // 3`` of :data:`LONG_RANGE_MOVING_DISTANCES_M`
    (30 even steps). The grid stops 3 m short of 88 % of ``PRESETS["range-320m"]``'s
    maximum range (~311 m), inside the IF filter's pass band (0.9 fs); farther
    ``distance_m`` overrides are simulated but attenuated by the filter, as on the real
    radar.
``radar-only``
    Sec. 7.2 / 10.4: clutter-free (ground only), 2-20 m, 4.2 cm bins; no camera image.
``reflectivity``
    Sec. 9.1: car, person, sign at 10, 20, 30, 40, 50 m, ground only.
``orientation``
    Sec. 9.2: at 4 m, 7 stop-sign yaws (-45..45 deg) and 8 car yaws (0..315 deg).

The radar stands 1 m above the ground (``ground_z_m = -1``; the paper does not give its
mounting height, 1 m is a tripod's); camera model and extrinsics are sim-camera's
defaults (1224 x 1024, 60 deg, mild distortion, 15 cm above the radar;
CAPTURE_FORMAT.md). Every object on the asphalt, targets and clutter alike, carries its
ground-bounce paths (:func:`~metamoran.sim.objects.with_ground_bounce`, 4-path image
model; ``_GROUND_BOUNCE_VIEW_OPTIONS``).
"""

from __future__ import annotations

import zlib

import numpy as np

from ..radar.config import PRESETS, RadarConfig
from ..types import CameraModel, Extrinsics
from . import objects as obj_builders
from .scene import Scene, SceneObject

__all__ = [
    "SCENARIOS",
    "make_scene",
    "scene_config",
    "scene_camera",
    "preset_for_range",
    "ORIENTATION_SIGN_YAWS_DEG",
    "ORIENTATION_CAR_YAWS_DEG",
    "REFLECTIVITY_DISTANCES_M",
    "LONG_RANGE_STATIC_DISTANCES_M",
    "LONG_RANGE_MOVING_DISTANCES_M",
]

SCENARIOS = (
    "depth-los",
    "depth-plos",
    "long-range-static",
    "long-range-moving",
    "radar-only",
    "reflectivity",
    "orientation",
)
"""Scenario names accepted by :func:`make_scene` and ``metamoran simulate``."""

GROUND_Z_M = -1.0
"""Radar height above the ground: 1 m, so the ground is at z = -1 m (an assumption of this
project, a tripod rig: neither the paper nor REFERENCE.md gives the radar's height)."""

ORIENTATION_SIGN_YAWS_DEG = (-45.0, -30.0, -15.0, 0.0, 15.0, 30.0, 45.0)
"""The 7 stop-sign orientations of the orientation microbenchmark (paper Sec. 9.2)."""

ORIENTATION_CAR_YAWS_DEG = tuple(45.0 * k for k in range(8))
"""The 8 car orientations of the orientation microbenchmark (paper Sec. 9.2)."""

REFLECTIVITY_DISTANCES_M = (10.0, 20.0, 30.0, 40.0, 50.0)
"""Distances of the reflectivity microbenchmark (paper Sec. 9.1)."""

_LABELS = ("car", "person", "stop sign")

_USABLE_FRACTION_OF_MAX_RANGE = 0.88
"""Beat frequencies above ~0.9 fs are cut by the AWR2243's IF/decimation filter
(complex 1x: IF bandwidth 0.9 x sampling rate, TI SWRA553), so a preset is used only up
to 88 % of its maximum range (the object's far side must still fall inside)."""

LONG_RANGE_STATIC_DISTANCES_M = tuple(float(d) for d in np.arange(60.0, 95.01, 2.5))
"""Distances of the ``long-range-static`` cars (their centres): 60-95 m in 2.5 m steps,
cycled by scene index. Paper Sec. 10.2: static cars are "no longer detectable beyond
90 m", so the grid must reach past 90 m in *depth* (the car's near side, what the paper
plots against lidar), which sits 1-2.4 m nearer than the centre: a grid ending at a 90 m
centre tried depths only to ~88 m. 15 points (odd), so the two sites (alternating by
index) each see every distance over 30 scenes."""

_LONG_RANGE_MOVING_USABLE_M = (
    _USABLE_FRACTION_OF_MAX_RANGE * PRESETS["range-320m"].max_range_m - 3.0)
"""Farthest drawn moving-target distance: 3 m short of 88 % of ``range-320m``'s maximum
range (~311 m), inside the IF filter's pass band."""

LONG_RANGE_MOVING_DISTANCES_M = tuple(
    float(d) for d in np.linspace(60.0, min(320.0, _LONG_RANGE_MOVING_USABLE_M), 30))
"""Distances of the ``long-range-moving`` targets: 30 evenly spaced from 60 m to ~311 m
(~8.7 m steps; paper Sec. 10.2, detections at 229-305 m). Scene ``index`` has class
``index % 3`` at distance ``index // 3`` (cycled), so 90 scenes put each class at every
distance once: the farthest detection and the SNR-against-range curve of each class are
then measured over the whole span, up to its far end, not over 30 random draws whose
maximum falls short of it."""


def preset_for_range(far_range_m: float) -> str:
    """The paper's range configuration covering an object whose far side is at
    ``far_range_m`` (Sec. 8, 10.1-10.2: 4.2 cm to 20 m, 11.6 cm to 60 m, 30 cm to 120 m, 60 cm to
    320 m), using each up to 88 % of its maximum range (IF filter)."""
    for name in ("range-20m", "range-60m", "range-120m", "range-320m"):
        if far_range_m <= _USABLE_FRACTION_OF_MAX_RANGE * PRESETS[name].max_range_m:
            return name
    return "range-320m"


def scene_config(scene: Scene) -> RadarConfig:
    """The radar configuration a scenario scene was built for (``scene.meta['preset']``)."""
    return PRESETS[scene.meta["preset"]]


def scene_camera(scene: Scene) -> tuple[CameraModel, Extrinsics]:
    """Camera model and camera-to-radar extrinsics of the simulated rig."""
    from .camera import default_camera_model, default_extrinsics

    return default_camera_model(), default_extrinsics()


def _rng_for(name: str, seed: int, index: int) -> np.random.Generator:
    return np.random.default_rng([int(seed), int(index), zlib.crc32(name.encode())])


def _ground_point(x_m: float, y_m: float) -> np.ndarray:
    return np.array([x_m, y_m, GROUND_Z_M])


def _target(
    label: str, instance_id: int, position: np.ndarray, *, yaw_rad: float,
    velocity_mps: np.ndarray | None, lam: float, rng: np.random.Generator,
) -> SceneObject:
    builder = {"car": obj_builders.make_car, "person": obj_builders.make_person,
               "stop sign": obj_builders.make_stop_sign}[label]
    return _build(builder, instance_id, position, lam=lam, rng=rng, yaw_rad=yaw_rad,
                  velocity_mps=velocity_mps, of_interest=True)


_GROUND_BOUNCE_VIEW_OPTIONS = {
    obj_builders.make_car: {}, obj_builders.make_person: {},
    obj_builders.make_stop_sign: {}, obj_builders.make_lamp_post: {},
    obj_builders.make_cart: {},
    obj_builders.make_facade: {"diffuse_spacing_m": 1.8},  # direct grids: 0.9, 0.6, 0.6, 0.4
    obj_builders.make_wall: {"diffuse_spacing_m": 1.2},
    obj_builders.make_train: {"diffuse_spacing_m": 1.2},
    obj_builders.make_fence: {"diffuse_spacing_m": 0.8},
    obj_builders.make_tree: {"diffuse_spacing_m": 0.8},
}
"""Every object standing on the asphalt gets its ground-bounce (4-path) scatterers,
targets and clutter alike (a bounce on some objects only would change their contrast).
The bounce views of clutter sample their diffuse floor on a grid twice as coarse as the
direct view (same mean power, fewer speckle samples per cell; parked cars 0.8 m instead
of 0.4 m), which keeps the synthesis cost of a depth scene about twice, not three times,
the direct one. Targets keep the direct grid in every view."""

_CLUTTER_CAR_VIEW_DIFFUSE_SPACING_M = 0.8
"""Diffuse grid of a parked (clutter) car's bounce views: twice its direct 0.4 m."""


def _build(builder, instance_id: int, *points: np.ndarray, lam: float,
           rng: np.random.Generator, **kwargs) -> SceneObject:
    """``builder``'s object at ``points``, with its ground bounce where it has one."""
    if builder in _GROUND_BOUNCE_VIEW_OPTIONS:
        view_options = dict(_GROUND_BOUNCE_VIEW_OPTIONS[builder])
        if builder is obj_builders.make_car and not kwargs.get("of_interest", True):
            view_options["diffuse_spacing_m"] = _CLUTTER_CAR_VIEW_DIFFUSE_SPACING_M
        return obj_builders.with_ground_bounce(
            builder, instance_id, *points, ground_z_m=GROUND_Z_M, wavelength_m=lam, rng=rng,
            view_options=view_options, **kwargs)
    return builder(instance_id, *points, wavelength_m=lam, rng=rng, **kwargs)


def _target_extent_m(label: str) -> float:
    """Half the largest horizontal size: how far an object's far side lies beyond its
    centre."""
    return {"car": 2.4, "person": 0.3, "stop sign": 0.4}[label]


def _blocks_line(position_xy: np.ndarray, radius_m: float, target_xy: np.ndarray,
                 clearance_m: float) -> bool:
    """True if a clutter footprint (centre, radius) touches the LOS corridor to the target
    or the target's surroundings."""
    t = np.clip(position_xy @ target_xy / (target_xy @ target_xy), 0.0, 1.2)
    distance = np.linalg.norm(position_xy - t * target_xy)
    near_target = np.linalg.norm(position_xy - target_xy) < radius_m + clearance_m + 2.5
    return bool(distance < radius_m + clearance_m or near_target)


def _distance_to_polygon_m(point_xy: np.ndarray, corners_m: np.ndarray) -> float:
    """Distance from a point to a convex polygon (corners in order), 0 inside it."""
    edges = np.roll(corners_m, -1, axis=0) - corners_m
    offsets = point_xy - corners_m
    cross = edges[:, 0] * offsets[:, 1] - edges[:, 1] * offsets[:, 0]
    if np.all(cross >= 0) or np.all(cross <= 0):
        return 0.0
    t = np.clip(np.sum(offsets * edges, axis=1) / np.sum(edges * edges, axis=1), 0.0, 1.0)
    return float(np.min(np.linalg.norm(offsets - t[:, None] * edges, axis=1)))


class _SceneBuilder:
    """Collects objects with unique ids and keeps clutter out of the targets' LOS.

    ``target_xy``: the ground position (x, y) of the target, or an (N, 2) array of
    several (a scene file's objects of interest), or None (nothing to keep clear).
    ``footprints_m``: ground footprints, (4, 2) corner arrays, of objects placed by hand
    (a scene file's) that the site's clutter must not stand on.
    """

    def __init__(self, lam: float, rng: np.random.Generator, target_xy: np.ndarray | None,
                 *, footprints_m: tuple[np.ndarray, ...] = ()):
        self.lam, self.rng, self.target_xy = lam, rng, target_xy
        self.footprints_m = tuple(np.asarray(f, float) for f in footprints_m)
        self.objects: list[SceneObject] = []
        self.next_id = 1

    def _targets_xy(self) -> np.ndarray:
        """(N, 2) ground positions kept clear (N = 0 without a target)."""
        if self.target_xy is None:
            return np.zeros((0, 2))
        return np.atleast_2d(np.asarray(self.target_xy, float))

    def take_id(self) -> int:
        self.next_id += 1
        return self.next_id - 1

    def add(self, obj: SceneObject) -> None:
        self.objects.append(obj)

    def clear_of_target(self, xy: np.ndarray, radius_m: float) -> bool:
        """True if a footprint (centre, radius) is off every target's line of sight and
        off every placed footprint."""
        xy = np.asarray(xy, float)
        if any(_distance_to_polygon_m(xy, f) < radius_m for f in self.footprints_m):
            return False
        return not any(_blocks_line(xy, radius_m, target_xy, 0.8)
                       for target_xy in self._targets_xy())

    def lateral_beyond_target(self, x_m: float, *, margin_m: float = 3.0) -> float:
        """``x_m`` pushed sideways beyond every target (and placed footprint) on its side,
        so a long wall or fence parallel to the line of sight never stands between radar
        and a target, nor on a placed object."""
        sides = [t[0] for t in self._targets_xy()]
        sides += [x for f in self.footprints_m for x in f[:, 0]]
        same_side = [abs(x) for x in sides if np.sign(x_m) == np.sign(x)]
        if not same_side:
            return float(x_m)
        return float(np.sign(x_m) * max(abs(x_m), max(same_side) + margin_m))

    def clutter(self, builder, xy, radius_m: float, **kwargs) -> None:
        if not self.clear_of_target(xy, radius_m):
            return
        self.add(_build(builder, self.take_id(), _ground_point(*xy), lam=self.lam,
                        rng=self.rng, **kwargs))


# --- sites ---------------------------------------------------------------------------


def _parking_lot(b: _SceneBuilder, *, max_range_m: float) -> None:
    """Facades behind, rows of parked cars, lamp posts, a fence, trees, bystanders."""
    rng = b.rng
    far = min(max_range_m * 0.85, 70.0)
    for _ in range(3):
        y = rng.uniform(0.55, 0.95) * far + 8.0
        x = rng.uniform(-30, 30)
        yaw = rng.uniform(-0.5, 0.5)
        if b.clear_of_target((x, y), 12.0):
            b.add(_build(
                obj_builders.make_facade, b.take_id(), _ground_point(x, y),
                width_m=rng.uniform(15, 30), height_m=rng.uniform(6, 12), depth_m=8.0,
                yaw_rad=yaw, lam=b.lam, rng=rng))
    for row_y in (rng.uniform(8, 14), rng.uniform(22, 30)):
        for x in np.arange(-16.0, 17.0, 2.8):
            if rng.uniform() < 0.45:
                b.clutter(obj_builders.make_car, (x + rng.normal(0, 0.2), row_y), 2.4,
                          yaw_rad=rng.choice([0.0, np.pi]) + rng.normal(0, 0.05),
                          of_interest=False, color_rgb=tuple(rng.uniform(0.1, 0.8, 3)))
    for y in np.arange(12.0, far, 15.0):
        for x in (-10.0, 10.0):
            b.clutter(obj_builders.make_lamp_post, (x + rng.normal(0, 0.5), y), 0.5,
                      yaw_rad=0.0 if x < 0 else np.pi)
    fence_x = b.lateral_beyond_target(rng.choice([-1.0, 1.0]) * rng.uniform(14, 20))
    b.add(_build(obj_builders.make_fence, b.take_id(), _ground_point(fence_x, 6.0),
                 _ground_point(fence_x, 6.0 + 25.0), lam=b.lam, rng=rng))
    for _ in range(3):
        b.clutter(obj_builders.make_tree, (rng.uniform(-25, 25), rng.uniform(15, far)), 2.0)
    for _ in range(int(rng.integers(0, 3))):
        b.clutter(obj_builders.make_person, (rng.uniform(-12, 12), rng.uniform(6, 40)), 0.6,
                  yaw_rad=rng.uniform(0, 2 * np.pi), of_interest=False)


def _roadside(b: _SceneBuilder, *, max_range_m: float) -> None:
    """A long wall and fence along the road, a parked rail car, poles and trees."""
    rng = b.rng
    far = min(max_range_m * 0.9, 90.0)
    side = rng.choice([-1.0, 1.0])
    wall_x = b.lateral_beyond_target(side * rng.uniform(7, 11))
    b.add(_build(obj_builders.make_wall, b.take_id(), _ground_point(wall_x, 4.0),
                 _ground_point(wall_x + side * 3.0, far), lam=b.lam, rng=rng))
    fence_x = b.lateral_beyond_target(-side * rng.uniform(6, 9))
    b.add(_build(obj_builders.make_fence, b.take_id(), _ground_point(fence_x, 3.0),
                 _ground_point(fence_x, min(far, 45.0)), lam=b.lam, rng=rng))
    train_x = -side * rng.uniform(14, 20)
    train_y = rng.uniform(25, 45)
    if b.clear_of_target((train_x, train_y), 13.0):
        b.add(_build(obj_builders.make_train, b.take_id(), _ground_point(train_x, train_y),
                     yaw_rad=rng.normal(0, 0.03), lam=b.lam, rng=rng))
    for y in np.arange(8.0, far, 18.0):
        b.clutter(obj_builders.make_lamp_post, (wall_x - side * 1.0, y), 0.5,
                  yaw_rad=-side * np.pi / 2)
    for _ in range(3):
        b.clutter(obj_builders.make_tree,
                  (fence_x - side * rng.uniform(1.5, 4), rng.uniform(10, far)), 2.0)


# --- scenarios --------------------------------------------------------------------------


def make_scene(
    name: str,
    *,
    seed: int,
    index: int = 0,
    label: str | None = None,
    distance_m: float | None = None,
    yaw_rad: float | None = None,
) -> Scene:
    """Build scene ``index`` of scenario ``name``.

    Parameters
    ----------
    name : str
        One of :data:`SCENARIOS`.
    seed : int
        Seed of every random choice (placement, clutter, scatterer phases).
    index : int
        Scene number within the scenario (cycles objects, distances and angles).
    label, distance_m, yaw_rad : optional
        Override the target's class, radar distance and yaw (for microbenchmarks and
        sweeps); ``None`` keeps the scenario's own draw.

    Returns
    -------
    Scene
        ``meta`` holds ``scenario``, ``seed``, ``index``, ``site``, ``preset`` (radar
        configuration, see :func:`scene_config`) and ``target_id``.

    Raises
    ------
    ValueError
        For an unknown scenario or label.

    References
    ----------
    Paper Sec. 8 (test sites, range configurations), Sec. 9 (microbenchmarks), Sec. 10.
    """
    if name not in SCENARIOS:
        raise ValueError(f"unknown scenario {name!r}; expected one of {', '.join(SCENARIOS)}")
    if label is not None and label not in _LABELS:
        raise ValueError(f"label must be one of {_LABELS}, got {label!r}")
    rng = _rng_for(name, seed, index)
    return _SCENARIO_BUILDERS[name](rng, index=index, label=label, distance_m=distance_m,
                                    yaw_rad=yaw_rad, meta={"scenario": name,
                                                           "seed": int(seed),
                                                           "index": int(index)})


def _finish(objects: list[SceneObject], rng: np.random.Generator, *, preset: str, meta: dict,
            target_id: int, site: str) -> Scene:
    config = PRESETS[preset]
    ground = obj_builders.make_ground(
        max(o.instance_id for o in objects) + 1, ground_z_m=GROUND_Z_M,
        max_range_m=config.max_range_m, rng=rng,
    )
    meta = dict(meta, preset=preset, target_id=target_id, site=site)
    return Scene(objects=tuple(objects) + (ground,), ground_z_m=GROUND_Z_M,
                 name=meta["scenario"], meta=meta)


def _default_yaw(label: str, rng: np.random.Generator) -> float:
    if label == "stop sign":  # signs face the road, seen within +-60 deg of face-on
        return float(rng.uniform(-np.pi / 3, np.pi / 3))
    return float(rng.uniform(0, 2 * np.pi))


def _static_target(rng, *, label: str, distance_m: float, max_azimuth_deg: float,
                   yaw_rad: float | None):
    """A scene builder holding the static target at ``distance_m``, at a random azimuth
    within +-``max_azimuth_deg`` (and a random yaw unless given), on the preset that
    covers it. Returns ``(builder, target_id, target_xy, preset)``."""
    azimuth = rng.uniform(-np.deg2rad(max_azimuth_deg), np.deg2rad(max_azimuth_deg))
    xy = distance_m * np.array([np.sin(azimuth), np.cos(azimuth)])
    preset = preset_for_range(distance_m + _target_extent_m(label))
    lam = PRESETS[preset].wavelength_m
    yaw = _default_yaw(label, rng) if yaw_rad is None else float(yaw_rad)
    b = _SceneBuilder(lam, rng, xy)
    target_id = b.take_id()
    b.add(_target(label, target_id, _ground_point(*xy), yaw_rad=yaw, velocity_mps=None,
                  lam=lam, rng=rng))
    return b, target_id, xy, preset


def _depth(rng, *, index, label, distance_m, yaw_rad, meta, partial: bool) -> Scene:
    label = label or _LABELS[index % 3]
    distance = float(distance_m if distance_m is not None else rng.uniform(3.0, 58.0))
    b, target_id, xy, preset = _static_target(rng, label=label, distance_m=distance,
                                              max_azimuth_deg=22.0, yaw_rad=yaw_rad)
    site = ("parking-lot", "roadside")[(index // 3) % 2]
    b.target_xy = xy
    if partial:
        _add_carts(b, xy, label)
    (_parking_lot if site == "parking-lot" else _roadside)(
        b, max_range_m=PRESETS[preset].max_range_m)
    return _finish(b.objects, rng, preset=preset, meta=meta, target_id=target_id, site=site)


def _add_carts(b: _SceneBuilder, target_xy: np.ndarray, label: str) -> None:
    """One or two carts between radar and target, offset to hide part of it (PLOS)."""
    rng = b.rng
    distance = float(np.linalg.norm(target_xy))
    unit = target_xy / distance
    lateral = np.array([unit[1], -unit[0]])
    half_width = {"car": 1.6, "person": 0.25, "stop sign": 0.35}[label]
    for _ in range(1 if label != "car" else 2):
        gap = rng.uniform(1.0, min(4.0, max(1.2, distance - 1.5)))
        along = max(1.2, distance - _target_extent_m(label) - gap)
        offset = rng.uniform(-half_width, half_width)
        xy = unit * along + lateral * offset
        b.add(_build(obj_builders.make_cart, b.take_id(), _ground_point(*xy), lam=b.lam,
                     rng=rng, yaw_rad=float(np.arctan2(lateral[0], lateral[1]))))


def _depth_los(rng, **kw) -> Scene:
    return _depth(rng, partial=False, **kw)


def _depth_plos(rng, **kw) -> Scene:
    return _depth(rng, partial=True, **kw)


def _long_range_static(rng, *, index, label, distance_m, yaw_rad, meta) -> Scene:
    label = label or "car"
    distance = float(distance_m if distance_m is not None else
                     LONG_RANGE_STATIC_DISTANCES_M[index % len(LONG_RANGE_STATIC_DISTANCES_M)])
    b, target_id, _, preset = _static_target(rng, label=label, distance_m=distance,
                                             max_azimuth_deg=15.0, yaw_rad=yaw_rad)
    site = ("parking-lot", "roadside")[index % 2]
    (_parking_lot if site == "parking-lot" else _roadside)(
        b, max_range_m=PRESETS[preset].max_range_m)
    return _finish(b.objects, rng, preset=preset, meta=meta, target_id=target_id, site=site)


_MOVING_SPEED_MPS = {"car": (5.0, 15.0), "person": (1.0, 1.8), "stop sign": (1.0, 1.8)}
"""Speeds of the moving targets: a car driving 18-54 km/h, a walker, and a sign carried
at walking pace (paper Sec. 10.2)."""


def _long_range_moving(rng, *, index, label, distance_m, yaw_rad, meta) -> Scene:
    label = label or _LABELS[index % 3]
    grid = LONG_RANGE_MOVING_DISTANCES_M
    distance = float(distance_m if distance_m is not None else grid[(index // 3) % len(grid)])
    azimuth = rng.uniform(-np.deg2rad(10), np.deg2rad(10))
    xy = distance * np.array([np.sin(azimuth), np.cos(azimuth)])
    preset = preset_for_range(distance + _target_extent_m(label) + 1.0)
    config = PRESETS[preset]
    lam = config.wavelength_m
    speed = rng.uniform(*_MOVING_SPEED_MPS[label])
    # moving towards or away along a heading within 30 deg of the line of sight
    heading = np.arctan2(xy[0], xy[1]) + rng.choice([0.0, np.pi]) + rng.uniform(-0.5, 0.5)
    yaw = heading if yaw_rad is None else float(yaw_rad)
    velocity = speed * np.array([np.sin(heading), np.cos(heading), 0.0])
    b = _SceneBuilder(lam, rng, xy)
    target_id = b.take_id()
    b.add(_target(label, target_id, _ground_point(*xy), yaw_rad=yaw, velocity_mps=velocity,
                  lam=lam, rng=rng))
    # strong static clutter around the target's range: buildings, a rail car, poles
    facade_depth_m = 8.0  # make_facade's default
    for _ in range(3):
        cx = rng.uniform(-0.3, 0.3) * distance
        cy = distance + rng.uniform(-20, 30)
        width_m = rng.uniform(20, 40)
        # the whole footprint (half its diagonal), not a fixed radius, must clear the line
        # of sight: a 40 m facade beside the corridor otherwise hides the target
        footprint_radius_m = float(np.hypot(width_m / 2, facade_depth_m / 2))
        if b.clear_of_target((cx, cy), footprint_radius_m) and cy < 0.95 * config.max_range_m:
            b.add(_build(obj_builders.make_facade, b.take_id(), _ground_point(cx, cy),
                         width_m=width_m, height_m=10.0, depth_m=facade_depth_m,
                         yaw_rad=rng.uniform(-0.3, 0.3), lam=lam, rng=rng))
    for k in range(6):
        b.clutter(obj_builders.make_lamp_post,
                  (rng.choice([-1, 1]) * rng.uniform(4, 12), distance * (k + 1) / 7), 0.5)
    b.clutter(obj_builders.make_train, (rng.choice([-1, 1]) * rng.uniform(15, 30),
                                        distance * rng.uniform(0.5, 0.9)), 13.0,
              yaw_rad=rng.normal(0, 0.05))
    return _finish(b.objects, rng, preset=preset, meta=meta, target_id=target_id,
                   site="long-range")


def _radar_only(rng, *, index, label, distance_m, yaw_rad, meta) -> Scene:
    label = label or _LABELS[index % 3]
    distance = float(distance_m if distance_m is not None else rng.uniform(2.0, 17.0))
    azimuth = rng.uniform(-np.deg2rad(30), np.deg2rad(30))
    xy = distance * np.array([np.sin(azimuth), np.cos(azimuth)])
    preset = preset_for_range(distance + _target_extent_m(label))
    lam = PRESETS[preset].wavelength_m
    yaw = _default_yaw(label, rng) if yaw_rad is None else float(yaw_rad)
    target = _target(label, 1, _ground_point(*xy), yaw_rad=yaw, velocity_mps=None, lam=lam,
                     rng=rng)
    return _finish([target], rng, preset=preset, meta=meta, target_id=1, site="open")


def _reflectivity(rng, *, index, label, distance_m, yaw_rad, meta) -> Scene:
    label = label or _LABELS[(index // len(REFLECTIVITY_DISTANCES_M)) % 3]
    distance = float(distance_m if distance_m is not None
                     else REFLECTIVITY_DISTANCES_M[index % len(REFLECTIVITY_DISTANCES_M)])
    preset = preset_for_range(distance + _target_extent_m(label))
    lam = PRESETS[preset].wavelength_m
    yaw = _default_yaw(label, rng) if yaw_rad is None else float(yaw_rad)
    target = _target(label, 1, _ground_point(0.0, distance), yaw_rad=yaw, velocity_mps=None,
                     lam=lam, rng=rng)
    return _finish([target], rng, preset=preset, meta=meta, target_id=1, site="open")


def _orientation(rng, *, index, label, distance_m, yaw_rad, meta) -> Scene:
    n_sign = len(ORIENTATION_SIGN_YAWS_DEG)
    slot = index % (n_sign + len(ORIENTATION_CAR_YAWS_DEG))
    if label is None:
        label = "stop sign" if slot < n_sign else "car"
    if yaw_rad is None:
        yaw_rad = np.deg2rad(ORIENTATION_SIGN_YAWS_DEG[slot] if slot < n_sign
                             else ORIENTATION_CAR_YAWS_DEG[slot - n_sign])
    distance = 4.0 if distance_m is None else float(distance_m)
    preset = preset_for_range(distance + _target_extent_m(label))
    lam = PRESETS[preset].wavelength_m
    target = _target(label, 1, _ground_point(0.0, distance), yaw_rad=float(yaw_rad),
                     velocity_mps=None, lam=lam, rng=rng)
    return _finish([target], rng, preset=preset, meta=meta, target_id=1, site="open")


_SCENARIO_BUILDERS = {
    "depth-los": _depth_los,
    "depth-plos": _depth_plos,
    "long-range-static": _long_range_static,
    "long-range-moving": _long_range_moving,
    "radar-only": _radar_only,
    "reflectivity": _reflectivity,
    "orientation": _orientation,
}
