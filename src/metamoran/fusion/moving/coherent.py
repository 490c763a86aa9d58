"""The cells and peaks of the coherent CFAR test of ``detect_moving``.

The (Doppler, range) cells open to detection (beyond ``min_range_m``, off zero Doppler)
and the rejection of peaks that a stronger peak's range and Doppler sidelobes explain
(the FFTs are untapered).
"""

from __future__ import annotations

import math

import numpy as np

from ...radar.config import RadarConfig


def _allowed_cells(
    shape: tuple[int, int],
    config: RadarConfig,
    *,
    min_range_m: float,
    zero_doppler_guard_bins: int,
) -> np.ndarray:
    """(doppler, range) cells open to detection: beyond ``min_range_m``, off zero Doppler."""
    n_doppler, _ = shape
    allowed = np.ones(shape, dtype=bool)
    allowed[:, : int(math.ceil(min_range_m / config.range_resolution_m))] = False
    centre = n_doppler // 2
    allowed[max(centre - zero_doppler_guard_bins, 0) : centre + zero_doppler_guard_bins + 1] = False
    allowed[centre] = False
    return allowed


def _sidelobe_envelope(offset_bins: float) -> float:
    """Power bound of a rectangular window's sidelobes ``offset_bins`` from the peak.

    ``sinc^2`` sidelobe k peaks near ``k + 0.5`` bins at ``1 / (pi (k + 0.5))^2``; the
    bound ``2 / (pi (|offset| - 0.5))^2`` lies above it with a 3 dB margin (and above
    any tapered window's sidelobes); inside the main lobe (|offset| <= 1) it is 1.
    """
    offset = abs(offset_bins)
    if offset <= 1.0:
        return 1.0
    return min(1.0, 2.0 / (np.pi * (offset - 0.5)) ** 2)


def _reject_sidelobes(peaks: list, n_doppler: int, *, threshold: float = 0.0) -> list:
    """Drop peaks that a stronger peak's range and Doppler sidelobes can explain.

    A peak is kept unless some stronger kept peak ``p`` has
    ``power < power_p * envelope(d_doppler) * envelope(d_range) + threshold``
    (:func:`_sidelobe_envelope`; Doppler offsets wrap around): a sidelobe plus noise
    must not pass for a mover, so next to a strong peak a detection has to clear the
    detection ``threshold`` (same units as the map) on top of the sidelobe bound. Real
    movers weaker than that are lost too: the price of the untapered FFTs.
    """
    kept = []
    for peak in peaks:  # strongest first
        explained = False
        for strong in kept:
            d_doppler = (peak.position[0] - strong.position[0] + n_doppler / 2) % n_doppler
            d_doppler -= n_doppler / 2
            d_range = peak.position[1] - strong.position[1]
            envelope = _sidelobe_envelope(d_doppler) * _sidelobe_envelope(d_range)
            if peak.power < strong.power * envelope + threshold:
                explained = True
                break
        if not explained:
            kept.append(peak)
    return kept
