"""FMCW chirp and frame configuration, read from mmWave Studio or given explicitly.

:class:`RadarConfig` holds what the ADC samples depend on; every derived quantity
(range resolution, maximum range, chirp and loop periods, velocity resolution,
maximum unambiguous velocity, wavelength) is a property with its unit in its name.

Modules
-------
- ``radar_config``: :class:`RadarConfig`.
- ``presets``: :data:`PRESETS`, :func:`preset`.
- ``studio_json``: :func:`read_mmwave_json` and the MMWCAS chip counts.

References
----------
TI, "Programming Chirp Parameters in TI Radar Devices" (SWRA553), Sec. 2-3: range
resolution c / (2 B) with B the *sampled* bandwidth, complex-baseband maximum range
c fs / (2 S), velocity resolution lambda / (2 N T_loop) and maximum velocity
lambda / (4 T_loop) for a TDM-MIMO loop of period T_loop.
Paper Sec. 8 ("Implementation and Evaluation") and Sec. 10.1-10.2:
the four range configurations of the evaluation.
"""

from __future__ import annotations

from .presets import PRESETS, preset
from .radar_config import IF_PASSBAND_FRACTION, RadarConfig
from .studio_json import MMWCAS_N_CHIPS, MMWCAS_RX_PER_CHIP, MMWCAS_TX_PER_CHIP, read_mmwave_json

__all__ = [
    "RadarConfig",
    "PRESETS",
    "preset",
    "read_mmwave_json",
    "IF_PASSBAND_FRACTION",
    "MMWCAS_N_CHIPS",
    "MMWCAS_TX_PER_CHIP",
    "MMWCAS_RX_PER_CHIP",
]
