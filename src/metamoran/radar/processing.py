"""FMCW radar cube processing: range FFT, static clutter removal, Doppler FFT, TDM-MIMO.

All functions are pure functions on arrays. A radar cube is complex64
``(loops, tx, rx, samples)`` with TX in TX-id order (``docs/ARCHITECTURE.md``); the
functions keep single precision (complex64 in, complex64 out) and work on any axis
layout numpy can broadcast.

Conventions (REFERENCE.md §1, CAPTURE_FORMAT.md):

- IF model ``s(t) = A exp(+j 2 pi (f0 tau + S tau t - S tau^2 / 2))``: a point at
  round-trip delay ``tau`` lands at the *positive* range bin ``S tau / fs * n_fft`` of
  ``numpy.fft.fft``; complex baseband sampling makes every bin ``0 .. n_fft - 1`` a
  positive range, up to ``c fs / (2 S)``.
- Radial velocity is positive for a target moving away: its delay grows from loop to
  loop, the phase ``2 pi f0 tau`` grows, and its Doppler bin is positive after
  ``fftshift``.

References
----------
Paper Sec. 3 ("mmWave Radar Primer") and Sec. 5.3 (Doppler processing of moving
objects); TI, "Introduction to mmWave Sensing: FMCW Radars" (the paper's [tifunda]) for
range/Doppler FFTs; TI SWRA553 for the TDM-MIMO loop timing.
"""

from __future__ import annotations

import numpy as np
import scipy.fft
import scipy.signal

from ..constants import SPEED_OF_LIGHT_M_PER_S
from .array import AntennaArray
from .config import RadarConfig

__all__ = [
    "window_weights",
    "range_fft",
    "range_bin_to_m",
    "range_axis_m",
    "remove_static_clutter",
    "doppler_fft",
    "doppler_velocities_mps",
    "tx_slot_delays_s",
    "compensate_tdm_doppler",
    "range_doppler_map",
    "range_azimuth_map",
]

WindowSpec = str | np.ndarray | None
"""A window: a ``scipy.signal.get_window`` name, ``None``/``"boxcar"`` or explicit weights."""


_RECTANGULAR_WINDOWS = ("boxcar", "rect", "none")
"""Window names meaning all-ones weights (no window)."""


def window_weights(window: WindowSpec, n: int) -> np.ndarray:
    """Float32 weights of length ``n`` for a window specification.

    Parameters
    ----------
    window : str or array_like or None
        ``None``, ``"boxcar"`` or ``"rect"``: all ones. Any other string: the
        *symmetric* window of that name from :func:`scipy.signal.get_window`
        (``"hann"``, ``"hamming"``, ``"blackman"``, ``("kaiser", 8.0)``, ...). An array:
        explicit weights of length ``n``.
    n : int
        Window length.

    Returns
    -------
    ndarray, float32, shape (n,)
    """
    if n <= 0:
        raise ValueError(f"window length must be > 0, got {n}")
    if window is None or (isinstance(window, str) and window in _RECTANGULAR_WINDOWS):
        return np.ones(n, dtype=np.float32)
    if isinstance(window, str | tuple):
        return scipy.signal.get_window(window, n, fftbins=False).astype(np.float32)
    weights = np.asarray(window, dtype=np.float32)
    if weights.shape != (n,):
        raise ValueError(f"window weights must have shape ({n},), got {weights.shape}")
    return weights


def _as_complex64(x: np.ndarray) -> np.ndarray:
    x = np.asarray(x)
    if x.dtype == np.complex64:
        return x
    if x.dtype == np.complex128 or np.issubdtype(x.dtype, np.floating):
        return x.astype(np.complex64)
    raise ValueError(f"radar data must be complex (complex64), got dtype {x.dtype}")


def _broadcast_weights(weights: np.ndarray, ndim: int, axis: int) -> np.ndarray:
    shape = [1] * ndim
    shape[axis] = weights.shape[0]
    return weights.reshape(shape)


def range_fft(
    cube: np.ndarray,
    *,
    window: WindowSpec = "hann",
    n_fft: int | None = None,
    workers: int | None = None,
) -> np.ndarray:
    """Range spectrum: windowed FFT over the ADC samples (last axis).

    Parameters
    ----------
    cube : ndarray, complex, shape (..., n_samples)
        IF samples, e.g. a cube ``(loops, tx, rx, samples)``.
    window : str or array_like or None, optional
        Window over the samples (see :func:`window_weights`); default Hann. The window
        is not normalised: a tone of amplitude ``A`` peaks at ``A * sum(window)``.
    n_fft : int, optional
        FFT length (zero padding when larger than ``n_samples``); default
        ``n_samples``.
    workers : int, optional
        Threads for :func:`scipy.fft.fft` (``-1`` = all cores).

    Returns
    -------
    ndarray, complex64, shape (..., n_fft)
        Bin ``k`` is at range :func:`range_bin_to_m` ``(k)``.

    Notes
    -----
    The range bin of a point at round-trip delay ``tau`` is ``S tau / fs * n_fft``
    (REFERENCE.md §1); bins are not fftshifted (all are positive ranges).

    References
    ----------
    Paper Sec. 3: range resolution ``c / (2 B)``; Eq. (1), the per-point beat tone.
    """
    given = np.asarray(cube)
    cube = _as_complex64(given)
    n_samples = cube.shape[-1]
    n_fft = n_samples if n_fft is None else int(n_fft)
    if n_fft < n_samples:
        raise ValueError(f"n_fft ({n_fft}) must be >= n_samples ({n_samples})")
    if window is None or (isinstance(window, str) and window in _RECTANGULAR_WINDOWS):
        # all-ones weights: multiplying by them is exact, so skip that pass (and only
        # let the FFT overwrite its input when the cast above made a private copy)
        return scipy.fft.fft(cube, n=n_fft, axis=-1, overwrite_x=cube is not given,
                             workers=workers)
    weights = window_weights(window, n_samples)
    windowed = cube * weights  # complex64 * float32 -> complex64, one pass
    return scipy.fft.fft(windowed, n=n_fft, axis=-1, overwrite_x=True, workers=workers)


def range_bin_to_m(bins: np.ndarray | float, config: RadarConfig, n_fft: int) -> np.ndarray:
    """Range in metres of (fractional) range-FFT bins.

    Parameters
    ----------
    bins : float or array_like
        Bin indices (may be fractional, from sub-bin interpolation).
    config : RadarConfig
        Chirp slope and sample rate.
    n_fft : int
        Length of the range FFT that produced the bins.

    Returns
    -------
    ndarray or float
        ``bins * c * fs / (2 |S| n_fft)``: bin ``k`` holds beat frequency
        ``k fs / n_fft`` = ``S tau``, and range is ``c tau / 2``.
    """
    metres_per_bin = SPEED_OF_LIGHT_M_PER_S * config.sample_rate_hz / (
        2.0 * abs(config.slope_hz_per_s) * n_fft
    )
    return np.asarray(bins, dtype=float) * metres_per_bin


def range_axis_m(config: RadarConfig, n_fft: int | None = None) -> np.ndarray:
    """Ranges of all bins of a range FFT of length ``n_fft`` (default ``n_samples``)."""
    n_fft = config.n_samples if n_fft is None else int(n_fft)
    return range_bin_to_m(np.arange(n_fft), config, n_fft)


def remove_static_clutter(cube: np.ndarray, *, axis: int = 0) -> np.ndarray:
    """Subtract the mean over loops: removes everything that does not move.

    Parameters
    ----------
    cube : ndarray, complex
        Raw cube or range spectrum (the operation is linear, so before or after the
        range FFT gives the same result).
    axis : int, optional
        The loop (slow-time) axis; default 0.

    Returns
    -------
    ndarray, complex64
        ``cube - cube.mean(axis)``: the zero-Doppler component is removed exactly.

    References
    ----------
    Paper Sec. 5.3: Doppler processing/background subtraction separates moving objects
    from static clutter.
    """
    cube = _as_complex64(cube)
    return cube - cube.mean(axis=axis, keepdims=True, dtype=np.complex64)


def doppler_fft(
    spectrum: np.ndarray,
    *,
    window: WindowSpec = "hann",
    axis: int = 0,
    n_fft: int | None = None,
    workers: int | None = None,
) -> np.ndarray:
    """Doppler spectrum: windowed FFT over loops, fftshifted (zero velocity in the middle).

    Parameters
    ----------
    spectrum : ndarray, complex
        Range spectrum with the loop axis at ``axis``.
    window : str or array_like or None, optional
        Window over loops (see :func:`window_weights`); default Hann.
    axis : int, optional
        Loop axis; default 0.
    n_fft : int, optional
        Number of Doppler bins (zero padding); default the number of loops.
    workers : int, optional
        Threads for :func:`scipy.fft.fft`.

    Returns
    -------
    ndarray, complex64
        Bin ``i`` along ``axis`` is at velocity ``doppler_velocities_mps(config, n)[i]``;
        positive = moving away (CAPTURE_FORMAT.md).

    References
    ----------
    Paper Sec. 5.3 and Sec. 10.2 (moving objects detected by Doppler to ~300 m).
    """
    spectrum = _as_complex64(spectrum)
    axis = axis % spectrum.ndim
    n_loops = spectrum.shape[axis]
    weights = window_weights(window, n_loops)
    windowed = spectrum * _broadcast_weights(weights, spectrum.ndim, axis)
    out = scipy.fft.fft(windowed, n=n_fft, axis=axis, overwrite_x=True, workers=workers)
    return scipy.fft.fftshift(out, axes=axis)


def doppler_velocities_mps(config: RadarConfig, n_bins: int | None = None) -> np.ndarray:
    """Radial velocity of each fftshifted Doppler bin.

    Parameters
    ----------
    config : RadarConfig
        Loop period ``T_loop`` (one chirp per TX per loop) and wavelength.
    n_bins : int, optional
        Doppler FFT length; default ``config.n_loops``.

    Returns
    -------
    ndarray, shape (n_bins,)
        ``(i - n_bins // 2) * lambda / (2 n_bins T_loop)``, ascending; positive = away.

    Notes
    -----
    A target at radial velocity ``v`` advances the IF phase by
    ``2 pi * 2 v T_loop / lambda`` per loop; with ``numpy.fft.fft`` and the ``+j`` IF
    convention that is a positive frequency. The wavelength is taken at the centre of
    the sampled sweep (:attr:`RadarConfig.wavelength_m`), the average carrier that the
    loop-to-loop phase sees over the ADC window.
    """
    n_bins = config.n_loops if n_bins is None else int(n_bins)
    step_mps = config.wavelength_m / (2.0 * n_bins * config.loop_period_s)
    return (np.arange(n_bins) - n_bins // 2) * step_mps


def tx_slot_delays_s(
    config: RadarConfig, n_tx: int, *, silent_tx_delay_s: float | None = None
) -> np.ndarray:
    """Start time of each TX's chirp within a loop, TX-id order.

    Parameters
    ----------
    config : RadarConfig
        ``tx_order[k]`` is the TX that sends chirp slot ``k``.
    n_tx : int
        Number of TX in the cube (TX-id order).
    silent_tx_delay_s : float, optional
        Delay to give a TX that sends no chirp (its channels hold no data); by default
        such a TX is an error.

    Returns
    -------
    ndarray, shape (n_tx,)
        ``slot_of_tx[i] * chirp_period_s``; a TX sending several slots uses its first.

    Raises
    ------
    ValueError
        If a TX of the cube sends no chirp in ``config.tx_order`` and
        ``silent_tx_delay_s`` is None.
    """
    slot_of_tx = np.full(n_tx, -1)
    for slot, tx in enumerate(config.tx_order):
        if 0 <= tx < n_tx and slot_of_tx[tx] < 0:
            slot_of_tx[tx] = slot
    missing = np.flatnonzero(slot_of_tx < 0)
    if missing.size and silent_tx_delay_s is not None:
        delays_s = slot_of_tx * config.chirp_period_s
        delays_s[missing] = silent_tx_delay_s
        return delays_s
    if missing.size:
        raise ValueError(
            f"TX {[int(t) + 1 for t in missing]} of the cube send no chirp in "
            f"config.tx_order {config.tx_order}"
        )
    return slot_of_tx * config.chirp_period_s


def compensate_tdm_doppler(
    x: np.ndarray,
    config: RadarConfig,
    velocity_mps: float | np.ndarray,
    *,
    tx_axis: int = 1,
) -> np.ndarray:
    """Remove the TDM-MIMO phase that motion adds during the TX slot delay.

    In a TDM loop TX ``i`` fires ``slot_of_tx[i] * chirp_period_s`` after the loop start;
    a target at radial velocity ``v`` has moved by ``v * delay`` meanwhile, which adds
    ``exp(+j 4 pi v delay / lambda)`` to every channel of that TX and corrupts angle
    estimation. This multiplies by the conjugate.

    Parameters
    ----------
    x : ndarray, complex
        Data with TX (TX-id order) at ``tx_axis``, e.g. a Doppler spectrum
        ``(doppler, tx, rx, range)`` or the channel vectors ``(cells, tx, rx)``.
    config : RadarConfig
        ``tx_order``, chirp period and wavelength.
    velocity_mps : float or ndarray
        Radial velocity to compensate: a scalar, or an array broadcastable to
        ``x.shape[:tx_axis]`` (one velocity per Doppler bin: pass
        :func:`doppler_velocities_mps` for a whole Doppler spectrum).
    tx_axis : int, optional
        Axis of ``x`` that indexes TX; default 1.

    Returns
    -------
    ndarray, complex64
        ``x * exp(-j 4 pi v slot_delay_tx / lambda)``.

    Notes
    -----
    Applied after the Doppler FFT this is exact for a target inside the Doppler bin's
    unambiguous interval: the per-TX slot delay only shifts that TX's slow-time samples.
    Velocities aliased beyond ``+/- config.max_velocity_mps`` get a wrong correction
    (the aliasing ambiguity of TDM-MIMO).

    References
    ----------
    Paper Sec. 5.3 (Doppler processing, used before angle processing for moving
    objects); REFERENCE.md §1 (TDM chirp order ``TxToEnable``).
    """
    x = _as_complex64(x)
    tx_axis = tx_axis % x.ndim
    # A TX outside tx_order sent nothing (its channels are empty): any phase will do.
    delays_s = tx_slot_delays_s(config, x.shape[tx_axis], silent_tx_delay_s=0.0)
    velocity = np.asarray(velocity_mps, dtype=float)
    if velocity.ndim > tx_axis:
        raise ValueError(
            f"velocity_mps has {velocity.ndim} dims; it must broadcast to the "
            f"{tx_axis} axes before the TX axis"
        )
    phase_rad = (-4.0 * np.pi / config.wavelength_m) * velocity[..., None] * delays_s
    phase_rad = phase_rad.reshape(phase_rad.shape + (1,) * (x.ndim - tx_axis - 1))
    return x * np.exp(1j * phase_rad).astype(np.complex64)


def range_doppler_map(
    cube: np.ndarray,
    config: RadarConfig,
    *,
    range_window: WindowSpec = "hann",
    doppler_window: WindowSpec = "hann",
    n_range_fft: int | None = None,
    remove_static: bool = False,
    workers: int | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Range-Doppler power, summed non-coherently over all virtual channels.

    Parameters
    ----------
    cube : ndarray, complex64, shape (loops, tx, rx, samples)
        One frame.
    config : RadarConfig
        Chirp and loop timing.
    range_window, doppler_window : str or array_like or None, optional
        Windows over samples and loops; default Hann for both.
    n_range_fft : int, optional
        Range FFT length; default ``n_samples``.
    remove_static : bool, optional
        Subtract the mean over loops first (:func:`remove_static_clutter`).
    workers : int, optional
        FFT threads.

    Returns
    -------
    power : ndarray, float32, shape (n_loops, n_range_fft)
        ``sum_{tx, rx} |X|^2``; rows are Doppler bins (fftshifted), columns range bins.
    velocity_mps : ndarray, shape (n_loops,)
        Velocity of each row (:func:`doppler_velocities_mps`).
    range_m : ndarray, shape (n_range_fft,)
        Range of each column.

    References
    ----------
    Paper Sec. 5.3 and Sec. 10.2 (Doppler detection of moving objects).
    """
    cube = _check_cube(cube)
    spectrum = range_fft(cube, window=range_window, n_fft=n_range_fft, workers=workers)
    if remove_static:
        spectrum = remove_static_clutter(spectrum, axis=0)
    doppler = doppler_fft(spectrum, window=doppler_window, axis=0, workers=workers)
    power = np.sum(doppler.real**2 + doppler.imag**2, axis=(1, 2), dtype=np.float32)
    n_fft = spectrum.shape[-1]
    return power, doppler_velocities_mps(config, cube.shape[0]), range_axis_m(config, n_fft)


def range_azimuth_map(
    cube: np.ndarray,
    config: RadarConfig,
    array: AntennaArray,
    *,
    method: str = "fft",
    beamformer_options: dict | None = None,
    range_window: WindowSpec = "hann",
    n_range_fft: int | None = None,
    remove_static: bool = False,
    workers: int | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Range-azimuth power: range FFT, then an angle estimator per range bin.

    Parameters
    ----------
    cube : ndarray, complex64, shape (loops, tx, rx, samples)
        One frame (TX in TX-id order).
    config : RadarConfig
        Chirp parameters and wavelength.
    array : AntennaArray
        Virtual channel positions.
    method : {"fft", "bartlett", "capon"}, optional
        Beamformer name in :data:`metamoran.radar.beamforming.REGISTRY`; default FFT.
    beamformer_options : dict, optional
        Options of the beamformer (e.g. ``{"n_fft": 512}``, ``{"loading": 0.1}``,
        ``{"azimuth_rad": grid}``).
    range_window : str or array_like or None, optional
        Window over samples; default Hann.
    n_range_fft : int, optional
        Range FFT length; default ``n_samples``.
    remove_static : bool, optional
        Subtract the mean over loops first (keeps only moving reflectors).
    workers : int, optional
        FFT threads.

    Returns
    -------
    power : ndarray, float32, shape (n_range_fft, n_azimuth)
        Beamformed power averaged over loops (the loops are the snapshots).
    range_m : ndarray, shape (n_range_fft,)
    azimuth_rad : ndarray, shape (n_azimuth,)
        Ascending azimuth, positive right.

    Notes
    -----
    No TDM Doppler compensation is applied (the map is meant for the static scene; a
    moving target's TX-slot phase slightly defocuses it).

    References
    ----------
    Paper Sec. 5 ("the radar heatmap", segmented by the camera's angles) and Sec. 8
    (standard beamforming of the baselines).
    """
    from .beamforming import make_beamformer  # beamforming imports this module

    cube = _check_cube(cube)
    spectrum = range_fft(cube, window=range_window, n_fft=n_range_fft, workers=workers)
    if remove_static:
        spectrum = remove_static_clutter(spectrum, axis=0)
    beamformer = make_beamformer(method, **(beamformer_options or {}))
    power, azimuth_rad = beamformer.azimuth_power(spectrum, config, array)
    return power, range_axis_m(config, spectrum.shape[-1]), azimuth_rad


def _check_cube(cube: np.ndarray) -> np.ndarray:
    cube = _as_complex64(cube)
    if cube.ndim != 4:
        raise ValueError(f"cube must have shape (loops, tx, rx, samples), got {cube.shape}")
    return cube
