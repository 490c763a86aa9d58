"""TI channel calibration of the MMWCAS cascade: estimate, read TI's ``.mat``, apply.

The four AWR2243 chips of the cascade board have different LO/trace delays and phase
offsets per TX/RX. TI's procedure records a corner reflector at about 5 m with all 12
TX, finds the reflector's peak in a zero-padded range spectrum of every (TX, RX)
channel, and then corrects every capture in the time domain: a frequency shift that
aligns each channel's peak bin to the reference channel's, and a complex gain that
aligns its phase (and optionally its amplitude).

Modules
-------
- ``board``: the cascade's channel counts, TI's TX order and default ADC rate, and the
  constants of TI's search window (:data:`SEARCH_HALF_WIDTH_M`).
- ``estimate``: :func:`estimate_calibration` from a reflector capture, with TI's
  :func:`ti_hann_window` and :func:`ti_search_window`.
- ``ti_mat``: :func:`calibration_from_ti_mat` (TI's ``calibrateResults*.mat``).
- ``apply``: :func:`apply_calibration`, :func:`calibration_correction`.
- ``checks``: :func:`channels_off_the_reflector`, the channels of a calibration that
  did not see the reflector, and :func:`off_reflector_warning`, the sentence saying so.

References
----------
TI mmWave Studio ``4chip_cascade_MIMO_example``: ``genCalibrationMatrixCascade``
(``dataPath.m``, ``radar_fft_find_peak.m``) and ``calibrationCascade`` (``datapath.m``);
REFERENCE.md §1 ("Channel calibration"). Paper Sec. 8, "Calibration": the radar is
calibrated with a corner reflector at 5 m as described in TI's cascade user guide.
"""

from __future__ import annotations

from .apply import apply_calibration, calibration_correction
from .board import (
    MMWCAS_N_RX,
    MMWCAS_N_TX,
    SEARCH_HALF_WIDTH_M,
    TI_DEFAULT_SAMPLE_RATE_HZ,
    TI_DEFAULT_TX_ORDER,
)
from .checks import (
    CHANNEL_PEAK_OFFSET_M,
    channels_off_the_reflector,
    off_reflector_warning,
)
from .estimate import estimate_calibration, ti_hann_window, ti_search_window
from .ti_mat import calibration_from_ti_mat

__all__ = [
    "estimate_calibration",
    "calibration_from_ti_mat",
    "apply_calibration",
    "calibration_correction",
    "ti_search_window",
    "ti_hann_window",
    "channels_off_the_reflector",
    "off_reflector_warning",
    "CHANNEL_PEAK_OFFSET_M",
    "MMWCAS_N_TX",
    "MMWCAS_N_RX",
    "TI_DEFAULT_TX_ORDER",
    "TI_DEFAULT_SAMPLE_RATE_HZ",
    "SEARCH_HALF_WIDTH_M",
]
