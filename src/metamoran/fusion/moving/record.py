"""The record of one moving detection (:class:`MovingDetection`)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .angles import _direction

__all__ = ["MovingDetection"]


@dataclass(frozen=True)
class MovingDetection:
    """One moving reflector found by :func:`detect_moving`.

    Attributes
    ----------
    range_m : float
        Range from the radar origin (sub-bin interpolated, corrected for the
        range-Doppler coupling of the beat frequency).
    azimuth_rad, elevation_rad : float
        Direction in the radar frame (azimuth = atan2(x, y), positive right).
    velocity_mps : float
        Radial velocity after Doppler-ambiguity resolution (positive moving away).
    snr_db : float
        Signal-to-noise ratio after range, Doppler and angle processing (coherent over
        all virtual channels) against the noise of one beam; for a Doppler-integrated
        detection the signal energy summed over its Doppler window.
    doppler_integrated : bool
        Found by the Doppler-integrating detector only (a Doppler-spread target such as
        a walker); its elevation is not estimated (0) and its velocity is that of the
        strongest Doppler bin.
    frames_integrated : int
        Frames whose powers were summed to find it: 1 for the single-frame detectors,
        more for the frame-integrating one (:mod:`metamoran.fusion.moving.frames`;
        aliasing integer and azimuth chosen over the frames together, elevation not
        estimated (0), range at the first frame's time, SNR of the summed frames).
    """

    range_m: float
    azimuth_rad: float
    elevation_rad: float
    velocity_mps: float
    snr_db: float
    doppler_integrated: bool = False
    frames_integrated: int = 1

    @property
    def position_m(self) -> np.ndarray:
        """(3,) position in the radar frame."""
        return _direction(self.azimuth_rad, self.elevation_rad) * self.range_m
