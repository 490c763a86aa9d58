""":func:`estimate_calibration`: TI's estimator (``genCalibrationMatrixCascade``) on a
corner-reflector capture: chirps averaged, TI's Hann window, a zero-padded range FFT and
the peak in TI's search window, per (TX, RX) channel.
"""

from __future__ import annotations

import math
from os import PathLike

import numpy as np

from ...errors import InputError
from ...types import RadarCalibration
from ..config import RadarConfig
from .board import _TI_SPEED_OF_LIGHT_M_PER_S, MMWCAS_N_RX, MMWCAS_N_TX, SEARCH_HALF_WIDTH_M


def ti_hann_window(n_samples: int) -> np.ndarray:
    """TI's ``hann_local`` window divided by its RMS.

    Parameters
    ----------
    n_samples : int
        Window length N.

    Returns
    -------
    ndarray, shape (n_samples,), float64
        ``w[n] = 0.5 - 0.5 cos(2 pi n / (N + 1))`` for n = 1..N, divided by
        ``sqrt(mean(w**2))``.

    Notes
    -----
    This is the "periodic in N + 1" Hann window without its two zero end points, not
    :func:`numpy.hanning` (which is zero at both ends). Inverting the FFTs that TI
    stores in ``calibResult.Rx_fft`` with this window gives ADC averages that are exact
    multiples of 1 / n_loops, which confirms the formula on the real files.

    References
    ----------
    TI ``radar_fft_find_peak.m`` (``hann_local``, ``wind / rms(wind)``); REFERENCE.md §1.
    """
    if n_samples < 1:
        raise ValueError(f"n_samples must be >= 1, got {n_samples}")
    n = np.arange(1, n_samples + 1, dtype=float)
    window = 0.5 - 0.5 * np.cos(2.0 * np.pi * n / (n_samples + 1))
    return window / np.sqrt(np.mean(window**2))


def ti_search_window(
    *,
    n_samples: int,
    slope_hz_per_s: float,
    sample_rate_hz: float,
    target_range_m: float = 5.0,
    interp: int = 5,
) -> tuple[int, int]:
    """0-based inclusive bin range in which TI looks for the corner reflector.

    Parameters
    ----------
    n_samples : int
        ADC samples per chirp N of the calibration capture.
    slope_hz_per_s, sample_rate_hz : float
        Chirp slope and complex sample rate of the calibration capture.
    target_range_m : float
        Nominal reflector range R_t (TI's ``targetRange``, 5 m by default).
    interp : int
        Zero-padding factor (TI's ``calibrationInterp``): the FFT has ``interp * N`` bins.

    Returns
    -------
    (first_bin, last_bin) : tuple of int
        0-based, inclusive: TI's 1-based bounds
        ``round(N interp (R_t -/+ 2) 2 S / (3e8 fs) + 1)`` minus one.

    Notes
    -----
    MATLAB's ``round`` rounds halves away from zero; so does this function (numpy's
    :func:`numpy.round` would round them to even).

    References
    ----------
    TI ``genCalibrationMatrixCascade/dataPath.m``; REFERENCE.md §1.
    """
    _check_search_options(target_range_m=target_range_m, interp=interp)
    n_bins = n_samples * interp
    bins_per_m = n_bins * 2.0 * abs(slope_hz_per_s) / (_TI_SPEED_OF_LIGHT_M_PER_S * sample_rate_hz)
    first_1based = _matlab_round((target_range_m - SEARCH_HALF_WIDTH_M) * bins_per_m + 1)
    last_1based = _matlab_round((target_range_m + SEARCH_HALF_WIDTH_M) * bins_per_m + 1)
    if last_1based > n_bins:
        max_range_m = (n_bins - 1) / bins_per_m
        raise InputError(
            None, "target_range_m + 2 m (search window end)",
            expected=f"<= {max_range_m:.2f} m (the spectrum's last bin)",
            found=f"{target_range_m + SEARCH_HALF_WIDTH_M:.2f} m",
        )
    return first_1based - 1, last_1based - 1


def _check_search_options(*, target_range_m: float, interp: int) -> None:
    """Refuse a reflector range or a zero-padding factor that TI's search cannot use.

    Parameters
    ----------
    target_range_m : float
        Nominal reflector range: finite and at least the search's half width (2 m).
    interp : int
        Zero-padding factor: an integer >= 1.

    Raises
    ------
    InputError
        Naming ``target_range_m`` or ``interp``; callers check before reading any data.
    """
    if not (math.isfinite(target_range_m) and target_range_m >= SEARCH_HALF_WIDTH_M):
        raise InputError(
            None, "target_range_m",
            expected=f"a finite number >= {SEARCH_HALF_WIDTH_M:g} (m; the search is "
                     f"±{SEARCH_HALF_WIDTH_M:g} m)",
            found=target_range_m,
        )
    if isinstance(interp, bool) or not isinstance(interp, int | np.integer) or interp < 1:
        raise InputError(None, "interp", expected="an integer >= 1", found=interp)


def _search_window_of(source: str | PathLike | None, **window) -> tuple[int, int]:
    """:func:`ti_search_window` of ``source``'s chirps; its errors name ``source``
    (a window past the last bin depends on the data, not only on the arguments)."""
    try:
        return ti_search_window(**window)
    except InputError as exc:
        raise InputError(source, exc.what, expected=exc.expected, found=exc.found) from None


def _matlab_round(value: float) -> int:
    """MATLAB ``round``: halves away from zero."""
    return int(np.sign(value) * np.floor(abs(value) + 0.5))


def _range_spectrum(chirps: np.ndarray, *, interp: int) -> np.ndarray:
    """Windowed, ``interp``-times zero-padded FFT along the last axis (TI's ``Rx_fft``)."""
    window = ti_hann_window(chirps.shape[-1])
    return np.fft.fft(chirps * window, n=interp * chirps.shape[-1], axis=-1)


def _find_peaks(spectrum: np.ndarray, first_bin: int, last_bin: int):
    """Bin (absolute, 0-based) and complex value of max |spectrum| in [first, last]."""
    window = np.abs(spectrum[..., first_bin : last_bin + 1])
    range_bin = np.argmax(window, axis=-1) + first_bin
    peak_value = np.take_along_axis(spectrum, range_bin[..., None], axis=-1)[..., 0]
    return range_bin.astype(np.int64), peak_value.astype(np.complex128)


def _check_peaks(peak_value: np.ndarray, source: str | PathLike | None) -> None:
    """Refuse zero or non-finite peaks: their phase offsets would be NaN."""
    bad = ~np.isfinite(peak_value) | (peak_value == 0)
    if np.any(bad):
        tx, rx = np.argwhere(bad)[0]
        raise InputError(
            source, "corner reflector peaks (max |range FFT| within target range ± 2 m)",
            expected="a finite, non-zero peak in every TX/RX channel",
            found=f"{int(bad.sum())} of {bad.size} channels zero or not finite "
                  f"(first TX{tx + 1}/RX{rx + 1})",
        )


def _check_cube(cube: np.ndarray, *, n_samples: int | None = None) -> np.ndarray:
    cube = np.asarray(cube)
    if cube.ndim != 4 or cube.shape[1:3] != (MMWCAS_N_TX, MMWCAS_N_RX):
        raise InputError(
            None, "radar cube shape",
            expected=f"(loops, {MMWCAS_N_TX}, {MMWCAS_N_RX}, samples)", found=cube.shape,
        )
    if n_samples is not None and cube.shape[3] != n_samples:
        raise InputError(
            None, "radar cube samples per chirp", expected=n_samples, found=cube.shape[3]
        )
    if not np.iscomplexobj(cube):
        raise InputError(None, "radar cube dtype", expected="complex", found=cube.dtype)
    return cube


def estimate_calibration(
    cube: np.ndarray,
    config: RadarConfig,
    *,
    target_range_m: float = 5.0,
    interp: int = 5,
    source: str | PathLike | None = None,
) -> RadarCalibration:
    """Channel calibration from one frame of a corner reflector (TI's procedure).

    Parameters
    ----------
    cube : ndarray, complex, shape (loops, 12, 16, samples)
        One frame, TX in TX-id order, RX in device order (ARCHITECTURE.md).
    config : RadarConfig
        The calibration capture's chirp configuration (slope, sample rate, TX order).
    target_range_m : float
        Nominal range of the corner reflector; its peak is searched within ± 2 m.
    interp : int
        Zero-padding factor of the range FFT (TI's ``calibrationInterp``).
    source : path-like, optional
        The capture the frame comes from, named in errors.

    Returns
    -------
    RadarCalibration
        ``range_bin`` (12, 16) 0-based peak bins of the ``interp * N`` FFT, ``peak_value``
        (12, 16) complex peaks; reference channel (first TX of ``config.tx_order``, RX1).

    Raises
    ------
    InputError
        ``target_range_m`` or ``interp`` out of range (checked first; the message names
        no file); a search window past the spectrum's last bin (naming ``source``); a
        channel whose peak is zero or not finite (an all-zero or corrupt frame): its
        phase offset would be NaN.

    Notes
    -----
    Per channel: average the chirps of the frame, multiply by :func:`ti_hann_window`,
    FFT of length ``interp * N``, take the maximum of ``|FFT|`` in
    :func:`ti_search_window`. One vectorised FFT over all 192 channels replaces TI's
    double loop over TX and RX; the arithmetic per channel is the same.

    References
    ----------
    TI ``genCalibrationMatrixCascade`` (``dataPath.m``, ``radar_fft_find_peak.m``);
    REFERENCE.md §1; paper Sec. 8 ("Calibration").
    """
    _check_search_options(target_range_m=target_range_m, interp=interp)
    cube = _check_cube(cube, n_samples=config.n_samples)
    n_samples = cube.shape[3]
    first_bin, last_bin = _search_window_of(
        source, n_samples=n_samples, slope_hz_per_s=config.slope_hz_per_s,
        sample_rate_hz=config.sample_rate_hz, target_range_m=target_range_m, interp=interp,
    )
    mean_chirp = cube.astype(np.complex128).mean(axis=0)  # (12, 16, N)
    spectrum = _range_spectrum(mean_chirp, interp=interp)
    range_bin, peak_value = _find_peaks(spectrum, first_bin, last_bin)
    _check_peaks(peak_value, source)
    return RadarCalibration(
        slope_hz_per_s=float(config.slope_hz_per_s),
        sample_rate_hz=float(config.sample_rate_hz),
        target_range_m=float(target_range_m),
        interp=int(interp),
        reference=(int(config.tx_order[0]), 0),
        range_bin=range_bin,
        peak_value=peak_value,
        n_samples=int(n_samples),
    )
