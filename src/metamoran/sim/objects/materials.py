"""Materials of the scene objects: the reflectivities (|Gamma|) of their specular
surfaces and the diffuse sigma0 of their rough ones, each with its source.
"""

from __future__ import annotations

METAL_REFLECTIVITY = 1.0
"""|Gamma| of painted sheet metal / aluminium: a perfect conductor at 77 GHz."""
GLASS_REFLECTIVITY = 0.5
"""|Gamma| of ~5 mm laminated automotive glass at 77 GHz (eps_r ~ 6.5; slab reflection
-6 dB; Kong, *Electromagnetic Wave Theory*, slab formula)."""
SKIN_REFLECTIVITY = 0.6
"""|Gamma| of human skin at 77 GHz (power reflectivity ~0.35, Alekseev & Ziskin,
Bioelectromagnetics 2007); clothing is nearly transparent at mm-waves."""
CONCRETE_REFLECTIVITY = 0.45
"""|Gamma| of concrete/brick at normal incidence, 60-80 GHz (eps_r ~ 5-6; Langen et al.,
"Reflection and transmission behaviour of building materials at 60 GHz", PIMRC 1994)."""
WOOD_REFLECTIVITY = 0.3
"""|Gamma| of moist wood / tree bark at 77 GHz (eps_r ~ 2.5-4)."""

_PAINTED_METAL_SIGMA0 = 10 ** (-15 / 10)
"""Diffuse sigma0 of car bodywork (panel gaps, trim, seams): -15 dB, an assumption at the
level of the diffuse floor in Buhren & Yang's measured car patterns."""
_CLOTHING_SIGMA0 = 10 ** (-20 / 10)
"""Diffuse sigma0 of a clothed body (folds, buttons): -20 dB (assumption; keeps the
person's total near -4 dBsm, within the -10..0 dBsm of REFERENCE.md §1)."""
_BUILDING_SIGMA0 = 10 ** (-10 / 10)
"""Diffuse sigma0 of brick/concrete facades near normal incidence at 77 GHz, -10 dB
(Ulaby & Dobson-class values for rough man-made surfaces at mm-waves)."""
_FOLIAGE_SIGMA0 = 10 ** (-10 / 10)
"""Diffuse sigma0 of tree crowns at 77 GHz, about -10 dB (Ulaby & Dobson, trees)."""
_MESH_SIGMA0 = 10 ** (-8 / 10)
"""Diffuse sigma0 of wire mesh (fences, cart baskets), -8 dB: wires of a few mm at
~5 cm pitch scatter strongly at lambda = 3.9 mm (assumption)."""
_ASPHALT_GAMMA = 10 ** (-15 / 10)
"""Constant-gamma parameter of asphalt at 77 GHz, -15 dB: sigma0 = gamma sin(psi) gives
-25 dB at 6 deg and -33 dB at 1 deg grazing, as measured by Sarabandi et al.,
"Millimeter-wave radar phenomenology of asphalt and concrete", IEEE TGRS 1997."""
