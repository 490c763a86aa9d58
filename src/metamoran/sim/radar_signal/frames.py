""":func:`simulate_frames`: ADC cubes of a set of scatterers, frame by frame.

The TDM slot of each TX (``_slot_of_tx``), the static scatterers' one chirp per virtual
channel broadcast over the loops (``_static_chirps``), the moving scatterers' per-chirp
samples (:mod:`.moving`), then noise and quantisation (:mod:`.receiver`).
"""

from __future__ import annotations

import numpy as np

from ...radar.array import AntennaArray, mmwcas_array
from ...radar.config import RadarConfig
from ..link_budget import DEFAULT_LINK_BUDGET, LinkBudget, noise_std_counts
from ..scatterers import ScattererSet
from .moving import _moving_chirps
from .paths import _channel_tones
from .receiver import ChannelMismatch, _add_noise, _quantize_int16_in_place
from .tones import _sum_tones


def _slot_of_tx(config: RadarConfig, n_tx: int) -> np.ndarray:
    """Chirp slot of each TX in a loop (-1 for TX that do not transmit)."""
    slots = np.full(n_tx, -1, dtype=int)
    for slot, tx in enumerate(config.tx_order):
        if not 0 <= tx < n_tx:
            raise ValueError(f"tx_order names TX index {tx}, the array has {n_tx} TX")
        if slots[tx] < 0:
            slots[tx] = slot
    return slots



def simulate_frames(
    scatterers: ScattererSet,
    *,
    config: RadarConfig,
    array: AntennaArray | None = None,
    n_frames: int = 2,
    rng: np.random.Generator | None = None,
    budget: LinkBudget = DEFAULT_LINK_BUDGET,
    mismatch: ChannelMismatch | None = None,
    noise: bool = True,
    quantize: bool = True,
    empty_leading_loops: tuple[int, ...] | None = None,
    keep_frames: tuple[int, ...] | None = None,
) -> np.ndarray:
    """ADC cubes of ``n_frames`` frames for scatterers seen by a radar at the origin.

    Parameters
    ----------
    scatterers : ScattererSet
        Scattering centres (positions at the start of frame 0, motion, sqrt-RCS).
    config : RadarConfig
        Chirp, timing and TDM order.
    array : AntennaArray, optional
        TX/RX positions; the MMWCAS array by default.
    n_frames : int
        Frames to simulate; frame f starts at ``f * config.frame_period_s``.
    rng : numpy.random.Generator, optional
        Noise source (a fresh default generator if omitted).
    budget : LinkBudget
        TX power, gains, noise figure, ADC scale.
    mismatch : ChannelMismatch, optional
        Per-channel gain/phase/delay errors (none: an ideally calibrated radar).
    noise : bool
        Add thermal noise kT0 F fs per complex sample.
    quantize : bool
        Round to int16 ADC words with clipping.
    empty_leading_loops : tuple of int, optional
        Per frame, how many leading loops the capture lost (left zero, no signal, no
        noise), e.g. ``(n_loops // 2, 0)`` for a TDA2 card's incomplete first frame;
        those chirps are not computed.
    keep_frames : tuple of int, optional
        Compute and return only these frames of the ``n_frames``-frame capture (in this
        order), e.g. ``(1,)`` for the one frame the pipeline processes. Each is
        bit-identical to the same frame of the full simulation: every frame has its
        own noise stream spawned from ``rng`` (see :func:`_add_noise`), so only the
        kept frames' noise is drawn. Default: all frames.

    Returns
    -------
    ndarray of complex64, shape (n_kept_frames, n_loops, n_tx, n_rx, n_samples)
        TX in TX-id order; TX absent from ``config.tx_order`` carry noise only.
        ``n_kept_frames`` is ``n_frames`` unless ``keep_frames`` is given.

    Notes
    -----
    Static scatterers (zero velocity) give the same chirp in every loop and frame, so
    their contribution is computed once per virtual channel and broadcast over loops
    (the loops then differ only by noise): exactly the per-chirp model for v = 0.
    Moving scatterers are evaluated per chirp at their position and velocity at that
    chirp's ADC start (uniform motion plus any sway, :meth:`ScattererSet.positions_at`:
    a walker's limbs accelerate through the capture), with tau(t) = tau + (dtau/dt) t
    inside the chirp: the Doppler term f0 dtau/dt in the beat frequency and the
    range-migration chirp S (dtau/dt) t^2 (0.1 rad over a 40 us chirp at 30 m/s), both
    per channel and chirp; only the S (dtau/dt)^2 t^2 / 2 and S tau dtau/dt terms
    (< 1e-6 rad) and a sway's acceleration within one chirp (a walker's leg, ~7 m/s^2,
    moves 6 nm off the linear path in a 40 us chirp) are dropped (REFERENCE.md IF
    model). The per-chirp sum is computed per rigid group of movers
    (``_moving_chirps``), equal to the literal one to < 1e-6 of the tones
    (tests/test_sim_radar_moving.py).
    Paper Sec. 3; REFERENCE.md §1.
    """
    if n_frames < 1:
        raise ValueError(f"n_frames must be >= 1, got {n_frames}")
    array = array if array is not None else mmwcas_array()
    rng = rng if rng is not None else np.random.default_rng()
    n_tx, n_rx, n_samples, n_loops = array.n_tx, array.n_rx, config.n_samples, config.n_loops
    slots = _slot_of_tx(config, n_tx)
    active = slots >= 0
    gain = np.ones((n_tx, n_rx), complex) if mismatch is None else np.asarray(mismatch.gain)
    delay = np.zeros((n_tx, n_rx)) if mismatch is None else np.asarray(mismatch.delay_s)
    visible = np.abs(scatterers.sqrt_rcs_m) > 0
    moving = visible & scatterers.moves
    static = visible & ~moving

    kept = _kept_frames(keep_frames, n_frames)

    cube = np.zeros((len(kept), n_loops, n_tx, n_rx, n_samples), np.complex64)
    static_chirp = _static_chirps(
        scatterers.select(static), array, config=config, budget=budget, gain=gain, delay=delay
    )
    static_chirp[~active] = 0
    cube += static_chirp[None, None]
    empty = tuple(empty_leading_loops or ()) + (0,) * n_frames
    if moving.any():
        for position, frame in enumerate(kept):
            first = int(empty[frame])
            cube[position, first:] += _moving_chirps(
                scatterers.select(moving), array, config=config, budget=budget,
                gain=gain, delay=delay, frame_start_s=frame * config.frame_period_s,
                slots=slots, first_loop=first,
            )
    if noise:
        _add_noise(cube, rng, noise_std_counts(config.sample_rate_hz, config.rx_gain_db, budget),
                   frames=kept, n_frames=n_frames)
    for position, frame in enumerate(kept):
        cube[position, : int(empty[frame])] = 0
    if quantize:
        _quantize_int16_in_place(cube)
    return cube


def _kept_frames(keep_frames: tuple[int, ...] | None, n_frames: int) -> tuple[int, ...]:
    """The frame numbers :func:`simulate_frames` computes, checked."""
    if keep_frames is None:
        return tuple(range(n_frames))
    kept = tuple(int(f) for f in keep_frames)
    if not kept or len(set(kept)) != len(kept) or not all(0 <= f < n_frames for f in kept):
        raise ValueError(f"keep_frames must be distinct frames of 0..{n_frames - 1}, "
                         f"got {keep_frames}")
    return kept


def _static_chirps(
    scatterers: ScattererSet, array: AntennaArray, *, config: RadarConfig,
    budget: LinkBudget, gain: np.ndarray, delay: np.ndarray,
) -> np.ndarray:
    """One chirp per virtual channel (n_tx, n_rx, n_samples) for static scatterers."""
    n_tx, n_rx = array.n_tx, array.n_rx
    if len(scatterers) == 0:
        return np.zeros((n_tx, n_rx, config.n_samples), np.complex64)
    amplitude, omega, _ = _channel_tones(
        scatterers.positions_m, scatterers.velocities_mps, scatterers.sqrt_rcs_m,
        array.tx_positions_m, array.rx_positions_m,
        config=config, budget=budget, delay_offset_s=delay, gain=gain,
    )
    k = len(scatterers)
    chirps = _sum_tones(amplitude.reshape(k, -1), omega.reshape(k, -1), config.n_samples)
    return chirps.reshape(n_tx, n_rx, config.n_samples)

