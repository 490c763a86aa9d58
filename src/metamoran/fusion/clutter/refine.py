"""Each picked peak refined below a range bin and a tenth of a degree on the raw samples:
the cycle's (banded) range spectrum, then successive parabolic steps in range and
sin(azimuth), all peaks at once.
"""

from __future__ import annotations

import numpy as np

from ...constants import SPEED_OF_LIGHT_M_PER_S
from ...radar.config import RadarConfig
from ..template import (
    BandedRangeSpectrum,
    ChannelSet,
    RangeSpectrum,
    bands_of_spectrum,
    carrier_phase_rad,
    range_spectrum,
    range_spectrum_band_bins,
    range_spectrum_bands,
    round_trip_delays_s,
)
from .components import _SPECTRUM_PAD, point_on_plane

_BANDED_MAX_BINS_PER_SAMPLE = 1.0
"""Up to this many distinct band bins per sample (512 bins of the 16384 on the range-60m
configuration), computing the refinement's bands costs less than the full FFT
(measured, CPU time on the shared machine, 144 channels: one 70-bin band 4.9 ms, 16
bands of 1120 distinct bins 55 ms, the 144 x 16384 FFT 31 ms)."""


def _cycle_spectrum(
    residual: np.ndarray, config: RadarConfig, channels: ChannelSet,
    start_range_m: np.ndarray, start_sin: np.ndarray, range_step_m: float, sin_step: float,
    *, twiddle: np.ndarray | None = None,
) -> RangeSpectrum | BandedRangeSpectrum:
    """The bins of the 32x padded range spectrum the cycle's refinements can reach, one
    band per peak: computed directly when they are few distinct bins, else cut out of
    the full FFT (channel-major, no transposed copy; the look-ups then stay within a
    few kB). Both read the same DFT values as the full spectrum.

    ``twiddle``: the :func:`range_twiddles` table of the padded length, which a CLEAN
    call computes once for all its cycles (None: computed here)."""
    centre_delay_s = round_trip_delays_s(point_on_plane(start_range_m, start_sin), channels)
    half_width_bins = _refinement_reach_bins(config, channels, range_step_m, sin_step)
    n_samples = residual.shape[-1]
    _, bins = range_spectrum_band_bins(centre_delay_s, config, n_samples=n_samples,
                                       half_width_bins=half_width_bins, pad=_SPECTRUM_PAD)
    if np.unique(bins).size > _BANDED_MAX_BINS_PER_SAMPLE * n_samples:
        full = range_spectrum(residual, config, pad=_SPECTRUM_PAD, bin_major=False)
        return bands_of_spectrum(full, residual, centre_delay_s=centre_delay_s,
                                 half_width_bins=half_width_bins)
    return range_spectrum_bands(residual, config, pad=_SPECTRUM_PAD,
                                centre_delay_s=centre_delay_s,
                                half_width_bins=half_width_bins, twiddle=twiddle)


_REFINE_STEP_SHRINK = 0.4
"""Factor by which the 3 x 3 step of the peak refinement shrinks each round."""


def _refinement_reach_bins(
    config: RadarConfig, channels: ChannelSet, range_step_m: float, sin_step: float,
    *, max_sin_azimuth: float = 0.97, pad: int = _SPECTRUM_PAD,
) -> int:
    """Padded range bins a refinement can read either side of its start, per channel.

    The refinement's points stay within ``step / (1 - 0.4)`` of the start in range and
    in sin(azimuth) (geometric steps, vertex clipped to one step). A point at range r,
    azimuth u has bistatic path ``|p - tx| + |p - rx|``: it moves by at most 2 per metre
    of range and by at most ``(|tx| + |rx|) / sqrt(1 - u^2)`` per unit of u (the point
    moves ``r / sqrt(1 - u^2)`` along its arc, seen from antennas ``|a|`` off the
    origin). Delays beyond the band are still exact (computed directly), only slower.
    """
    reach = 1.0 / (1.0 - _REFINE_STEP_SHRINK)
    antenna_m = (np.linalg.norm(channels.tx_positions_m, axis=1).max()
                 + np.linalg.norm(channels.rx_positions_m, axis=1).max())
    path_m = (2.0 * abs(range_step_m) * reach
              + antenna_m * abs(sin_step) * reach / np.sqrt(1.0 - max_sin_azimuth**2))
    bins_per_s = abs(config.slope_hz_per_s) / config.sample_rate_hz * pad * config.n_samples
    return int(np.ceil(path_m / SPEED_OF_LIGHT_M_PER_S * bins_per_s)) + 2


def _refine_peaks(
    spectrum: RangeSpectrum | BandedRangeSpectrum,
    config: RadarConfig,
    channels: ChannelSet,
    *,
    range_m: np.ndarray,
    sin_azimuth: np.ndarray,
    range_step_m: float,
    sin_step: float,
    coarse_rounds: int = 6,
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`_refine_peak` (coarse rounds) of many peaks at once.

    Every peak takes the same successive parabolic steps on the same spectrum as in
    :func:`_refine_peak`, with the same arithmetic per peak; only the loop over peaks
    is vectorised (one delay computation and one spectrum look-up per round for all).
    ``spectrum`` is the full :class:`RangeSpectrum` or, read identically, a
    :class:`BandedRangeSpectrum` with one band per peak (group ``p`` for peak ``p``).

    Returns
    -------
    range_m, sin_azimuth : ndarray, shape (P,)

    Notes
    -----
    The grid points are built by one :func:`point_on_plane` call on the (P, 3, 3) grids
    (no flattening and reshaping) and the range and azimuth parabolas of all peaks go
    through one :func:`_parabola_vertices` call (elementwise, so the same values):
    per-call overhead only, the arithmetic of every point is unchanged (the same
    components to the bit on 12 seed-1 depth scenes).
    """
    r = np.array(range_m, dtype=np.float64)
    u = np.array(sin_azimuth, dtype=np.float64)
    dr, du = float(range_step_m), float(sin_step)
    offsets = np.array([-1.0, 0.0, 1.0])
    n_peaks = r.size
    for _ in range(coarse_rounds):
        rr = np.broadcast_to((r[:, None] + offsets * dr)[:, :, None], (n_peaks, 3, 3))
        uu = np.broadcast_to(np.clip(u[:, None] + offsets * du, -0.999, 0.999)[:, None, :],
                             (n_peaks, 3, 3))
        delays = round_trip_delays_s(point_on_plane(rr, uu), channels).reshape(
            n_peaks, 9, -1)  # (P, 9, C)
        values = spectrum.at_delay(delays) * np.exp(-1j * carrier_phase_rad(delays, config))
        score = np.abs(values.sum(axis=-1)).reshape(n_peaks, 3, 3)
        # both parabolas of every peak in one call: range rows, then azimuth rows
        vertex = _parabola_vertices(np.concatenate([score[:, :, 1], score[:, 1, :]]))
        r += dr * vertex[:n_peaks]
        u += du * vertex[n_peaks:]
        dr *= _REFINE_STEP_SHRINK
        du *= _REFINE_STEP_SHRINK
    return r, np.clip(u, -0.999, 0.999)


def _parabola_vertices(values: np.ndarray) -> np.ndarray:
    """:func:`_parabola_vertex` of each row of ``values`` (P, 3)."""
    left, centre, right = values.T
    curvature = left - 2 * centre + right
    with np.errstate(divide="ignore", invalid="ignore"):
        vertex = np.clip(0.5 * (left - right) / curvature, -1.0, 1.0)
    return np.where(curvature >= 0, np.sign(right - left), vertex)
