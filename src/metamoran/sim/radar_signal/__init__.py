"""Closed-form FMCW IF samples of the MMWCAS cascade for a set of point scatterers.

:func:`simulate_frames` turns a :class:`~metamoran.sim.scatterers.ScattererSet` into
radar cubes (frames, loops, tx, rx, samples), complex64, TX in TX-id order (as
:class:`metamoran.types.FrameSource` returns them), in ADC counts:

- the IF tone of every scatterer on every virtual channel from the EXACT bistatic path
  tau = (|p - tx| + |p - rx|) / c: s(t) = A exp(+j 2 pi (f0 tau + S tau t - S tau^2 / 2)),
  t from the ADC start, f0 = ``config.adc_start_freq_hz`` (REFERENCE.md §1);
- TDM timing: TX i's chirp of loop l starts at ``(l * n_slots + slot_of_tx[i]) *
  chirp_period_s`` after the frame start; moving scatterers are placed at their
  position at each chirp's ADC start and their range rate adds the Doppler shift
  f0 dtau/dt to the beat frequency within the chirp;
- amplitude from the radar equation per path (:mod:`metamoran.sim.link_budget`: TX
  power, element pattern towards the scatterer for the TX and the RX, lambda, RCS,
  1/(R_t R_r)), thermal noise kT0 F fs, receiver gain to counts, int16 quantisation
  with clipping;
- optional per-channel gain/phase/delay mismatch (what TI's calibration removes).

:func:`simulate_scene` adds the scene-level steps: gathering every object's scatterers
and attenuating those hidden behind another surface (radar occlusion).

Modules
-------
One file per step; this package re-exports the public names, the private step helpers
stay in their modules.

============  =========================================================================
``scene``     :func:`simulate_scene` (a scene's scatterers, radar occlusion, frames),
              :func:`scene_scatterers`, :func:`radar_occlusion_factor`,
              :data:`OCCLUSION_LOSS_DB_BY_LABEL`
``frames``    :func:`simulate_frames`: TDM slots, static chirps once per channel, moving
              chirps per frame, noise, quantisation
``moving``    per-chirp samples of moving and swaying scatterers, by rigid group
``paths``     TX -> scatterer -> RX geometry, radar-equation amplitude, static tones
``tones``     the tone sums (finufft for static tones, series for drifting ones)
``receiver``  :class:`ChannelMismatch`, :func:`random_channel_mismatch`,
              :func:`if_filter_gain`, thermal noise, :func:`quantize_int16`
============  =========================================================================

References
----------
REFERENCE.md §1 (IF convention, TDM order, channel calibration); paper Sec. 3 (FMCW
primer), Sec. 10.2 (long range with Doppler).
"""

from .frames import simulate_frames
from .receiver import (
    IF_STOPBAND_ATTENUATION_DB,
    ChannelMismatch,
    if_filter_gain,
    quantize_int16,
    random_channel_mismatch,
)
from .scene import (
    OCCLUSION_LOSS_DB_BY_LABEL,
    radar_occlusion_factor,
    scene_scatterers,
    simulate_scene,
)

__all__ = [
    "ChannelMismatch",
    "random_channel_mismatch",
    "simulate_frames",
    "simulate_scene",
    "radar_occlusion_factor",
    "scene_scatterers",
    "quantize_int16",
    "OCCLUSION_LOSS_DB_BY_LABEL",
    "if_filter_gain",
    "IF_STOPBAND_ATTENUATION_DB",
]
