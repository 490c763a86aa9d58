"""The stop sign (:func:`make_stop_sign`): a 0.762 m octagon of PO facets on both faces,
strong only near normal incidence of its face, on a PO pole.
"""

from __future__ import annotations

import numpy as np

from .. import geometry
from ..scatterers import cylinder_scatterers, facet_scatterers, lobe_scatterers
from ..scene import SceneObject
from .assembly import _EDGE_FACET_M, _UP, _assemble, _po_spacing_m, _velocity
from .materials import METAL_REFLECTIVITY


def make_stop_sign(
    instance_id: int,
    base_m: object,
    *,
    yaw_rad: float = 0.0,
    velocity_mps: object = None,
    wavelength_m: float,
    rng: np.random.Generator,
    of_interest: bool = True,
    color_rgb: tuple[float, float, float] = (0.8, 0.05, 0.05),
) -> SceneObject:
    """A stop sign: 0.762 m aluminium octagon (PO facets, both faces) on a steel pole.

    Parameters
    ----------
    instance_id : int
        Scene id.
    base_m : array_like, shape (3,)
        Foot of the pole on the ground.
    yaw_rad : float
        0 turns the face towards the radar (sim-camera's convention).
    velocity_mps : array_like, optional
        A carried or wheeled sign (paper Sec. 10.2); zero by default.
    wavelength_m : float
        Radar wavelength.
    rng : numpy.random.Generator
        Phases of the bracket scatterers.
    of_interest : bool
        Normally True.
    color_rgb : tuple
        Face colour.

    Notes
    -----
    The face is 3 cm PO facets (below a third of the Fresnel zone at 4 m, and fine
    enough, ~8 lambda, that the staircase outline of the octagon reproduces its edge
    diffraction: 1.5 cm facets change the 10-to-50 m fall-off by 13 %, 10 cm ones by
    2x), so the coherent sum is the plate's PO integral at any range: very strong within a fraction
    of a degree of normal incidence (near field: a mirror, amplitude ~1/R), edge
    diffraction otherwise. The face's centre is 2.48 m above the ground (MUTCD 2.1 m
    bottom edge), so a radar 1 m above the ground sees it 20 deg off normal in elevation
    at 4 m and 1.7 deg at 50 m. Retro-reflective sheeting is optical only. The pole is
    PO cylinder segments (radius 0.03 m); the bracket two -15 dBsm lobes.
    """
    base = np.asarray(base_m, float)
    velocity = _velocity(velocity_mps)
    primitives = geometry.stop_sign_surfaces(base, yaw_rad)
    plate, pole = primitives
    samples = geometry.surface_points(
        (plate,), _po_spacing_m(plate.center_m, wavelength_m, largest_m=_EDGE_FACET_M))
    parts = []
    for side in (1.0, -1.0):
        parts.append(facet_scatterers(
            samples.points_m + side * plate.normal * 1e-3, side * samples.normals,
            samples.area_m2, wavelength_m=wavelength_m, reflectivity=METAL_REFLECTIVITY,
            roughness_rms_m=2e-4,
        ))
    parts.append(cylinder_scatterers(
        pole.base_center_m, radius_m=pole.radius_m, height_m=pole.height_m,
        wavelength_m=wavelength_m, reflectivity=METAL_REFLECTIVITY,
        segment_m=_po_spacing_m(pole.base_center_m, wavelength_m, largest_m=0.1),
    ))
    bracket = plate.center_m - plate.normal * 0.02
    parts.append(lobe_scatterers(
        np.array([bracket + _UP * 0.25, bracket - _UP * 0.25]), np.zeros((2, 3)),
        peak_rcs_m2=10 ** (-15 / 10), exponent=0.0, phase_rad=rng.uniform(0, 2 * np.pi, 2),
    ))
    return _assemble(instance_id, "stop sign", primitives, parts, color_rgb=color_rgb,
                     velocity_mps=velocity, of_interest=of_interest)
