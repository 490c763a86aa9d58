""":func:`simulate_scene`: the radar cubes of a whole scene.

Every object's scatterers gathered (:func:`scene_scatterers`), those hidden behind another
surface attenuated by what they pass through (:func:`radar_occlusion_factor`,
:data:`OCCLUSION_LOSS_DB_BY_LABEL`), then :func:`~.frames.simulate_frames`.
"""

from __future__ import annotations

import numpy as np

from ...radar.array import AntennaArray, mmwcas_array
from ...radar.config import RadarConfig
from ..link_budget import DEFAULT_LINK_BUDGET, LinkBudget
from ..scatterers import ScattererSet, concat_scatterers
from .frames import simulate_frames
from .receiver import ChannelMismatch

OCCLUSION_LOSS_DB_BY_LABEL = {"cart": 8.0, "tree": 15.0, "fence": 10.0}
"""Two-way power loss (dB) through partly transparent occluders, by label; any other
surface uses ``occlusion_loss_db``. A shopping cart's wire basket (wires of a few mm at
2-5 cm pitch, several wavelengths) passes most of a 77 GHz wave: ~4 dB per pass; wire
mesh fences ~5 dB per pass; a tree crown ~7 dB per pass (foliage ~1-2 dB/m at W band,
Schwering et al., IEEE TAP 1988). Solid bodies (cars, walls, people) block all but the
diffracted field, 20 dB (knife-edge diffraction a few Fresnel zones into the shadow)."""


def radar_occlusion_factor(
    scene: object,
    positions_m: np.ndarray,
    *,
    array: AntennaArray,
    occlusion_loss_db: float = 20.0,
    tolerance_m: float = 0.03,
) -> np.ndarray:
    """Amplitude factor (N,) per scatterer: 1 in line of sight, less behind a surface.

    A ray is cast from the TX-array centre and from the RX-array centre to each
    scatterer over every object's primitives; a leg that hits a surface more than
    ``tolerance_m`` before the scatterer loses half the two-way loss of what it hit
    (``OCCLUSION_LOSS_DB_BY_LABEL``, else ``occlusion_loss_db``), so a scatterer hidden
    on both legs is that loss down in power. Hidden scatterers are attenuated, not
    deleted: mmWaves diffract around edges and pass thin mesh/foliage (paper Sec. 7.1
    relies on the residual return of partly occluded objects).
    """
    from ..geometry import cast_rays

    positions_m = np.asarray(positions_m, float).reshape(-1, 3)
    primitives = [tuple(obj.primitives) for obj in scene.objects]
    factor = np.ones(len(positions_m))
    if not len(positions_m) or not any(primitives):
        return factor
    leg_loss_db = np.array([
        OCCLUSION_LOSS_DB_BY_LABEL.get(obj.label, occlusion_loss_db) / 2.0
        for obj in scene.objects
    ])
    for origin in (array.tx_positions_m.mean(axis=0), array.rx_positions_m.mean(axis=0)):
        offset = positions_m - origin
        distance = np.linalg.norm(offset, axis=1)
        directions = offset / np.maximum(distance, 1e-9)[:, None]
        t_m, hit = cast_rays(primitives, origin, directions)
        blocked = (t_m < distance - tolerance_m) & (hit >= 0)
        factor[blocked] *= 10.0 ** (-leg_loss_db[hit[blocked]] / 20.0)
    return factor


def scene_scatterers(scene: object) -> ScattererSet:
    """All objects' scatterers of ``scene`` (moving with their object's velocity)."""
    sets = []
    for obj in scene.objects:
        if obj.scatterers is None or not len(obj.scatterers):
            continue
        sets.append(obj.scatterers)
    return concat_scatterers(sets)


def simulate_scene(
    scene: object,
    *,
    config: RadarConfig,
    array: AntennaArray | None = None,
    n_frames: int = 2,
    seed: int = 0,
    budget: LinkBudget = DEFAULT_LINK_BUDGET,
    mismatch: ChannelMismatch | None = None,
    occlusion_loss_db: float = 20.0,
    noise: bool = True,
    quantize: bool = True,
    empty_leading_loops: tuple[int, ...] | None = None,
    keep_frames: tuple[int, ...] | None = None,
) -> np.ndarray:
    """Radar cubes of a :class:`metamoran.sim.scene.Scene` (frames, loops, tx, rx, samples).

    Parameters
    ----------
    scene : Scene
        Objects with ``scatterers`` (ScattererSet) and ``primitives`` (for occlusion).
    config, array, n_frames, budget, mismatch, noise, quantize, empty_leading_loops
    keep_frames
        As in :func:`simulate_frames`.
    seed : int
        Seed of the thermal noise.
    occlusion_loss_db : float
        Two-way power loss of a scatterer hidden behind another surface
        (:func:`radar_occlusion_factor`).

    Returns
    -------
    ndarray of complex64
        ADC counts, TX-id order.
    """
    array = array if array is not None else mmwcas_array()
    scatterers = scene_scatterers(scene)
    scatterers = scatterers.select(np.abs(scatterers.sqrt_rcs_m) > 0)
    if occlusion_loss_db > 0 and len(scatterers):
        scatterers = scatterers.scaled(radar_occlusion_factor(
            scene, scatterers.positions_m, array=array, occlusion_loss_db=occlusion_loss_db
        ))
    return simulate_frames(
        scatterers, config=config, array=array, n_frames=n_frames,
        rng=np.random.default_rng([seed, 0x5EED]), budget=budget, mismatch=mismatch,
        noise=noise, quantize=quantize, empty_leading_loops=empty_leading_loops,
        keep_frames=keep_frames,
    )

