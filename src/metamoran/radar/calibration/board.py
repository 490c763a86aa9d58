"""The cascade board's channel counts and TI's defaults and constants (REFERENCE.md §1).
"""

from __future__ import annotations

MMWCAS_N_TX = 12
"""TX channels of the cascade board (3 per AWR2243, 4 chips; REFERENCE.md §1)."""

MMWCAS_N_RX = 16
"""RX channels of the cascade board (4 per AWR2243, device order RX1..RX16)."""

TI_DEFAULT_TX_ORDER = tuple(range(MMWCAS_N_TX - 1, -1, -1))
"""TI's ``TxToEnable = [12 11 ... 1]`` minus one: chirp slot k is sent by TX 12 - k."""

TI_DEFAULT_SAMPLE_RATE_HZ = 8e6
"""8 Msps: the ADC rate of TI's default cascade profile (``Cascade_Configuration_MIMO.lua``,
REFERENCE.md §1). Used for TI ``.mat`` files that do not store ``Sampling_Rate_sps``."""

_TI_SPEED_OF_LIGHT_M_PER_S = 3e8
"""TI's ``genCalibrationMatrixCascade/dataPath.m`` writes c as 3e8 in the search-window
formula; keeping it reproduces TI's bins exactly (REFERENCE.md §1)."""

SEARCH_HALF_WIDTH_M = 2.0
"""TI searches the reflector's peak within target range ± 2 m (``dataPath.m``)."""
