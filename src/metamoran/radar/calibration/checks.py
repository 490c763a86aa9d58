""":func:`channels_off_the_reflector`: the channels of a calibration whose peak is not the
reflector's (their range offset from the reference is more than the board's routing);
:func:`off_reflector_warning`, the sentence that tells the user.
"""

from __future__ import annotations

import numpy as np

from ...types import RadarCalibration
from .board import _TI_SPEED_OF_LIGHT_M_PER_S

CHANNEL_PEAK_OFFSET_M = 0.10
"""Largest range offset (m) expected between a channel's reflector peak and the
reference channel's in a good calibration capture. The cascade's channels differ in
path length by centimetres (one board's LO and antenna routing; across the array a
reflector on boresight at 5 m adds under a millimetre): in TI's TxBF calibration
(``ti_txbf_calibrateResults_high.mat``, ../shared/data) every peak lies within one
zero-padded bin (3.7 cm) of the reference. A channel farther off peaked on something
else than the reflector; TI's MIMO example file has 117 of 192 such channels, up to
2.7 m off."""


def channels_off_the_reflector(
    calibration: RadarCalibration, *, max_offset_m: float = CHANNEL_PEAK_OFFSET_M
) -> np.ndarray | None:
    """Channels whose reflector peak lies more than ``max_offset_m`` from the reference's.

    Parameters
    ----------
    calibration : RadarCalibration
        An estimated or imported calibration.
    max_offset_m : float
        Range offset tolerated (default :data:`CHANNEL_PEAK_OFFSET_M`).

    Returns
    -------
    ndarray of bool, shape (12, 16), or None
        True for a channel that did not see the reflector as its peak (record again);
        None when the calibration does not record its ADC sample count, so that its bins
        have no length in metres.

    Notes
    -----
    One bin of the ``interp``-times zero-padded FFT is ``c fs / (2 S interp N)`` of range
    (TI ``dataPath.m``'s bin-to-range conversion, with its c = 3e8).
    """
    if calibration.n_samples is None:
        return None
    metres_per_bin = _TI_SPEED_OF_LIGHT_M_PER_S * calibration.sample_rate_hz / (
        2.0 * abs(calibration.slope_hz_per_s) * calibration.interp * calibration.n_samples)
    reference_bin = calibration.range_bin[tuple(calibration.reference)]
    offset_m = np.abs(np.asarray(calibration.range_bin) - reference_bin) * metres_per_bin
    return offset_m > max_offset_m


def off_reflector_warning(calibration: RadarCalibration) -> str | None:
    """The warning for a calibration some of whose channels peaked away from the
    reflector (:func:`channels_off_the_reflector`), naming up to three; None when there
    are none or the calibration cannot tell."""
    off = channels_off_the_reflector(calibration)
    if off is None or not off.any():
        return None
    worst = [f"TX{t + 1}/RX{r + 1}" for t, r in np.argwhere(off)[:3]]
    return (f"{int(off.sum())} of {off.size} channels peak more than "
            f"{CHANNEL_PEAK_OFFSET_M:.2f} m from the reference ({', '.join(worst)}"
            f"{', ...' if off.sum() > 3 else ''}): they did not see the reflector as their "
            "strongest return; record again (docs/calibration.md)")
