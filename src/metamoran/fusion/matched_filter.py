"""Matched filter P(d) of a contour template over depth shifts d (Algorithm 1).

Two implementations with the same P(d) (up to 16x-padded FFT interpolation):

* :func:`matched_filter_literal` does what Algorithm 1 says: for every shift d it
  synthesises the full IF template of the shifted contour (Eq. 1, exact per channel)
  and correlates it with the received samples. Cost ~ D * P * C * N complex exponentials.
* :func:`matched_filter` uses the identity

  ``<T_d, h> = sum_i sum_c conj(alpha_i) exp(-j phi(tau_ic)) H_c(tau_ic)``,
  ``H_c(tau) = sum_n h[c, n] exp(-j 2 pi S tau n / fs)``,

  i.e. correlating with a shifted template is the same as reading each channel's range
  spectrum at the shifted point's exact delay and removing its carrier phase
  (back-projection). All H_c come from one zero-padded FFT per channel, computed once
  for every shift; the cost drops to ~ D * P * C (N times less).

Coherent P(d) = |sum_i z_i(d)|^2 trusts the relative phases between contour points;
non-coherent P(d) = sum_i |z_i(d)| (a magnitude template in the range-azimuth domain:
each z_i is the near-field beamformer output at the shifted contour point) does not.
Monocular relative depth is far coarser than lambda = 3.9 mm, so the inner phases of a
monocular template are random; the pipeline's default is chosen by measured accuracy
(``notes/fusion.md``).

References
----------
Paper Sec. 5.1, Algorithm 1 and Eq. 1.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..radar.config import RadarConfig
from .contour import Contour
from .template import (
    ChannelSet,
    carrier_phase_turns,
    range_spectrum,
    round_trip_delays_s,
    synthesize_template,
)

__all__ = ["MatchedFilterResult", "depth_grid", "matched_filter", "matched_filter_literal"]


@dataclass(frozen=True)
class MatchedFilterResult:
    """P(d) on a grid of reference depths and its argmax d*."""

    depths_m: np.ndarray
    power: np.ndarray
    coherent: bool

    @property
    def best_index(self) -> int:
        return int(np.argmax(self.power))

    @property
    def best_depth_m(self) -> float:
        return float(self.depths_m[self.best_index])


MAX_DEPTH_FRACTION = 0.98
"""Default far end of a depth search, as a fraction of the configuration's maximum range
``c fs / (2 S)`` (:attr:`~metamoran.radar.config.RadarConfig.max_range_m`): a 2 % margin
below the range where the circular range FFT wraps to zero range. A margin chosen when
the matched filter was first written, not derived from a measurement."""


def depth_grid(
    config: RadarConfig,
    *,
    min_depth_m: float = 0.5,
    max_depth_m: float | None = None,
    step_m: float | None = None,
) -> np.ndarray:
    """Reference depths to test: ``min..max`` in steps of a quarter range bin by default
    (``max`` by default :data:`MAX_DEPTH_FRACTION` of the configuration's maximum range)."""
    max_depth_m = MAX_DEPTH_FRACTION * config.max_range_m if max_depth_m is None else max_depth_m
    step_m = config.range_resolution_m / 4 if step_m is None else step_m
    if not (0 < min_depth_m < max_depth_m) or step_m <= 0:
        raise ValueError(f"bad depth grid {min_depth_m}..{max_depth_m} step {step_m}")
    return np.arange(min_depth_m, max_depth_m + 0.5 * step_m, step_m)


_CHUNK_ELEMENTS = 262_144
"""Default (shift, point, channel) triples per chunk of :func:`matched_filter`: CPU time
of the 6 P(d) computations of a depth-plos scene (seed 1) was 1.39 s with 2 M triples
per chunk, 1.08 s with 500 k, 1.05 s with 200 k, 1.36 s with 100 k (the shared machine,
one process); P(d) identical to the bit for all."""


def matched_filter(
    samples: np.ndarray,
    contour: Contour,
    config: RadarConfig,
    channels: ChannelSet,
    *,
    depths_m: np.ndarray,
    coherent: bool = False,
    pad: int = 16,
    chunk_elements: int = _CHUNK_ELEMENTS,
) -> MatchedFilterResult:
    """Fast matched filter of the contour template at every depth shift.

    Parameters
    ----------
    samples : ndarray, shape (n_channels, n_samples)
        Received (loop-averaged, possibly decluttered) IF samples h.
    contour : Contour
        Its inlier points are shifted radially to each reference depth.
    config : RadarConfig
    channels : ChannelSet
    depths_m : ndarray, shape (D,)
        Reference depths d.
    coherent : bool, optional
        Coherent (phase-trusting) or non-coherent combination across contour points.
    pad : int, optional
        Zero-padding factor of the range FFT the template is read from.
    chunk_elements : int, optional
        Shifts are processed in chunks of about this many (shift, point, channel)
        triples (:data:`_CHUNK_ELEMENTS`: the chunk's ~12 temporaries then stay in
        cache). Chunks hold whole shifts and every shift's triples are computed and
        summed alike in any chunk, so P(d) does not depend on it
        (``test_matched_filter_independent_of_chunk``).

    Returns
    -------
    MatchedFilterResult

    Notes
    -----
    Equivalent to :func:`matched_filter_literal` (same P(d) up to the interpolation of
    the padded FFT, hence the same d*); see the module docstring for the identity.
    """
    spectrum = range_spectrum(samples, config, pad=pad)
    depths_m = np.asarray(depths_m, dtype=np.float64)
    n_points = int(np.count_nonzero(contour.inlier))
    per_depth = max(1, n_points * channels.n_channels)
    step = max(1, chunk_elements // per_depth)
    power = np.empty(depths_m.size)
    for start in range(0, depths_m.size, step):
        block = depths_m[start : start + step]
        points = contour.shifted_to(block)  # (d, P, 3)
        delays = round_trip_delays_s(points, channels)  # (d, P, C)
        values = spectrum.at_delay(delays)
        values *= _unit_phasor_turns(-carrier_phase_turns(delays, config))
        per_point = values.sum(axis=-1)  # (d, P): beamformer output at each point
        power[start : start + step] = _combine(per_point, coherent)
    return MatchedFilterResult(depths_m, _normalise(power, n_points, channels), coherent)


def matched_filter_literal(
    samples: np.ndarray,
    contour: Contour,
    config: RadarConfig,
    channels: ChannelSet,
    *,
    depths_m: np.ndarray,
    coherent: bool = False,
) -> MatchedFilterResult:
    """Algorithm 1 as written: synthesise every shifted template and correlate.

    Parameters and returns as :func:`matched_filter`. For the non-coherent variant the
    template of each contour point is synthesised and correlated separately.
    """
    depths_m = np.asarray(depths_m, dtype=np.float64)
    n_points = int(np.count_nonzero(contour.inlier))
    power = np.empty(depths_m.size)
    for k, depth in enumerate(depths_m):
        points = contour.shifted_to(depth)
        if coherent:
            template = synthesize_template(points, config, channels)
            power[k] = np.abs(np.vdot(template, samples)) ** 2
        else:
            power[k] = sum(
                np.abs(np.vdot(synthesize_template(p[None], config, channels), samples))
                for p in points
            )
    return MatchedFilterResult(depths_m, _normalise(power, n_points, channels), coherent)


def _unit_phasor(phase_rad: np.ndarray) -> np.ndarray:
    """``exp(j phase)``, reduced modulo 2 pi in float64 then evaluated in float32."""
    return _unit_phasor_turns(phase_rad * (1 / (2 * np.pi)))


def _unit_phasor_turns(turns: np.ndarray) -> np.ndarray:
    """``exp(j 2 pi turns)``, reduced modulo one turn in float64, evaluated in float32.

    ``turns`` is overwritten. Equal to ``_unit_phasor(2 pi turns)`` (the carrier phase
    is computed in turns directly, :func:`~metamoran.fusion.template.carrier_phase_turns`,
    saving the multiply by 2 pi and back).
    """
    turns -= np.floor(turns)
    turns *= 2 * np.pi
    angle = turns.astype(np.float32)
    out = np.empty(angle.shape, np.complex64)
    np.cos(angle, out=out.real)
    np.sin(angle, out=out.imag)
    return out


def _combine(per_point: np.ndarray, coherent: bool) -> np.ndarray:
    if coherent:
        return np.abs(per_point.sum(axis=-1)) ** 2
    return np.abs(per_point).sum(axis=-1)


def _normalise(power: np.ndarray, n_points: int, channels: ChannelSet) -> np.ndarray:
    """Per point and channel, so that values compare across contours of any size."""
    return power / max(1, n_points) / channels.n_channels
