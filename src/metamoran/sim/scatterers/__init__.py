"""Radar scattering centres with aspect-dependent RCS (physical and geometrical optics).

A :class:`ScattererSet` is what the radar model sees of an object: point scattering
centres in the radar frame, each with a complex square-root RCS (sqrt(m^2); its modulus
squared is the RCS towards the radar, its phase the scattering phase) and a motion (a
velocity, and for a walker's limbs a periodic sway about it).
The radar sits at the origin of the radar frame in every scene, so the aspect-dependent
RCS is evaluated once, when an object is built, for the direction towards the origin
(the 0.2 m baseline between TX and RX elements changes the aspect by < 0.1 deg at 1 m).

The builders here turn surfaces into scatterers with four standard models:

- :func:`facet_scatterers` - small flat patches, physical optics (PO): each patch of
  area A = a^2 returns sqrt(4 pi) A / lambda cos(theta) sinc(k a u) sinc(k a v). Summed
  coherently with exact path phases they reproduce a flat plate's PO integral, including
  its near-field behaviour (used for the stop-sign face and licence plates).
- :func:`curved_panel_scatterer` - a smooth doubly-curved metal/glass panel (car body,
  wall) in geometrical optics (GO): one specular point where the surface normal points
  at the radar, with the finite-range GO RCS of a surface with principal radii R1, R2.
- :func:`cylinder_scatterers` - vertical poles/trunks as short cylinder segments, each
  with the PO pattern of a finite cylinder; coherent sums give the near-field line.
- :func:`lobe_scatterers` - compact features (wheels, corners, window reflectors) with a
  peak RCS and a cos^q lobe; :func:`diffuse_scatterers` - rough-surface backscatter
  sigma0 A cos^2(theta) with a random phase per patch (speckle).

Ground multipath: :func:`ground_reflection_coefficient` (Fresnel x Ament roughness) and
:func:`ground_bounce_scatterers` (the 4-path model over a flat ground as extra entries:
image points for the double bounce, merged points for the two mixed paths).

Modules
-------
- ``scatterer_set``: :class:`ScattererSet`, :func:`concat_scatterers`.
- ``aspect``: direction to the radar, facet axes, sinc, roughness loss (shared helpers).
- ``facets``, ``diffuse``, ``panels``, ``cylinders``, ``lobes``: one scattering model each.
- ``ground``: :func:`ground_reflection_coefficient`, :func:`ground_bounce_scatterers`.

References
----------
E. Knott, J. Shaeffer, M. Tuley, *Radar Cross Section*, 2nd ed., ch. 5-6 (PO flat plate
sigma = 4 pi A^2 / lambda^2 sinc^2, cylinder 2 pi a L^2 / lambda, GO specular
pi R1 R2, roughness (Ruze) loss exp(-(4 pi h cos(theta) / lambda)^2)).
F. Ulaby, M. C. Dobson, *Handbook of Radar Scattering Statistics for Terrain* (sigma0).
Paper Sec. 5.1 (objects as sets of reflectors on their surfaces) and Sec. 9.1-9.2
(reflectivity and orientation microbenchmarks the models are checked against).
"""

from __future__ import annotations

from .cylinders import cylinder_scatterers
from .diffuse import diffuse_scatterers
from .facets import facet_scatterers
from .ground import (
    ASPHALT_PERMITTIVITY,
    ASPHALT_ROUGHNESS_RMS_M,
    ground_bounce_scatterers,
    ground_reflection_coefficient,
)
from .lobes import lobe_scatterers
from .panels import curved_panel_scatterer
from .scatterer_set import ScattererSet, concat_scatterers

__all__ = [
    "ScattererSet",
    "concat_scatterers",
    "facet_scatterers",
    "diffuse_scatterers",
    "curved_panel_scatterer",
    "cylinder_scatterers",
    "lobe_scatterers",
    "ground_reflection_coefficient",
    "ground_bounce_scatterers",
    "ASPHALT_PERMITTIVITY",
    "ASPHALT_ROUGHNESS_RMS_M",
]
