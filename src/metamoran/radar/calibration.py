"""TI channel calibration of the MMWCAS cascade: estimate, read TI's ``.mat``, apply.

The four AWR2243 chips of the cascade board have different LO/trace delays and phase
offsets per TX/RX. TI's procedure records a corner reflector at about 5 m with all 12
TX, finds the reflector's peak in a zero-padded range spectrum of every (TX, RX)
channel, and then corrects every capture in the time domain: a frequency shift that
aligns each channel's peak bin to the reference channel's, and a complex gain that
aligns its phase (and optionally its amplitude).

References
----------
TI mmWave Studio ``4chip_cascade_MIMO_example``: ``genCalibrationMatrixCascade``
(``dataPath.m``, ``radar_fft_find_peak.m``) and ``calibrationCascade`` (``datapath.m``);
REFERENCE.md §1 ("Channel calibration"). Paper Sec. 7, "Calibration": the radar is
calibrated with a corner reflector at 5 m as described in TI's cascade user guide.
"""

from __future__ import annotations

from os import PathLike
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..types import RadarCalibration
from .config import RadarConfig

__all__ = [
    "estimate_calibration",
    "calibration_from_ti_mat",
    "apply_calibration",
    "calibration_correction",
    "ti_search_window",
    "ti_hann_window",
    "channels_off_the_reflector",
    "CHANNEL_PEAK_OFFSET_M",
    "MMWCAS_N_TX",
    "MMWCAS_N_RX",
    "TI_DEFAULT_TX_ORDER",
    "TI_DEFAULT_SAMPLE_RATE_HZ",
]

MMWCAS_N_TX = 12
"""TX channels of the cascade board (3 per AWR2243, 4 chips; REFERENCE.md §1)."""

MMWCAS_N_RX = 16
"""RX channels of the cascade board (4 per AWR2243, device order RX1..RX16)."""

TI_DEFAULT_TX_ORDER = tuple(range(MMWCAS_N_TX - 1, -1, -1))
"""TI's ``TxToEnable = [12 11 ... 1]`` minus one: chirp slot k is sent by TX 12 - k."""

TI_DEFAULT_SAMPLE_RATE_HZ = 8e6
"""8 Msps: the ADC rate of TI's default cascade profile (``Cascade_Configuration_MIMO.lua``,
REFERENCE.md §1). Used for TI ``.mat`` files that do not store ``Sampling_Rate_sps``."""

_TI_SPEED_OF_LIGHT_M_PER_S = 3e8
"""TI's ``genCalibrationMatrixCascade/dataPath.m`` writes c as 3e8 in the search-window
formula; keeping it reproduces TI's bins exactly (REFERENCE.md §1)."""

_SEARCH_HALF_WIDTH_M = 2.0
"""TI searches the reflector's peak within target range ± 2 m (``dataPath.m``)."""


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


# --- the pieces of TI's estimator ------------------------------------------------------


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
    if target_range_m < _SEARCH_HALF_WIDTH_M:
        raise InputError(
            None, "target_range_m", expected=f">= {_SEARCH_HALF_WIDTH_M} m (search ±2 m)",
            found=target_range_m,
        )
    if interp < 1:
        raise InputError(None, "interp", expected=">= 1", found=interp)
    n_bins = n_samples * interp
    bins_per_m = n_bins * 2.0 * abs(slope_hz_per_s) / (_TI_SPEED_OF_LIGHT_M_PER_S * sample_rate_hz)
    first_1based = _matlab_round((target_range_m - _SEARCH_HALF_WIDTH_M) * bins_per_m + 1)
    last_1based = _matlab_round((target_range_m + _SEARCH_HALF_WIDTH_M) * bins_per_m + 1)
    if last_1based > n_bins:
        max_range_m = (n_bins - 1) / bins_per_m
        raise InputError(
            None, "target_range_m + 2 m (search window end)",
            expected=f"<= {max_range_m:.2f} m (the spectrum's last bin)",
            found=f"{target_range_m + _SEARCH_HALF_WIDTH_M:.2f} m",
        )
    return first_1based - 1, last_1based - 1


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


# --- public API -------------------------------------------------------------------------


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
        A channel whose peak is zero or not finite (an all-zero or corrupt frame): its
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
    REFERENCE.md §1; paper Sec. 7 ("Calibration").
    """
    cube = _check_cube(cube, n_samples=config.n_samples)
    n_samples = cube.shape[3]
    first_bin, last_bin = ti_search_window(
        n_samples=n_samples,
        slope_hz_per_s=config.slope_hz_per_s,
        sample_rate_hz=config.sample_rate_hz,
        target_range_m=target_range_m,
        interp=interp,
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


def calibration_from_ti_mat(
    path: str | PathLike,
    *,
    sample_rate_hz: float | None = None,
    target_range_m: float = 5.0,
    interp: int = 5,
    tx_order: tuple[int, ...] = TI_DEFAULT_TX_ORDER,
) -> RadarCalibration:
    """Read TI's ``calibrateResults*.mat`` and recompute its peaks from ``Rx_fft``.

    Parameters
    ----------
    path : path-like
        A ``calibrateResults*.mat`` written by TI's ``cascade_MIMO_antennaCalib``.
    sample_rate_hz : float, optional
        The calibration capture's ADC rate. Needed when the file lacks
        ``params.Sampling_Rate_sps`` (TI's TxBF example); if the file has it, a
        different value is an error. Default: the file's value, else
        :data:`TI_DEFAULT_SAMPLE_RATE_HZ` (8 Msps, TI's default cascade profile).
    target_range_m : float
        Reflector range used for TI's search window (5 m in TI's examples).
    interp : int
        Zero-padding factor of ``Rx_fft`` (TI's ``calibrationInterp``, 5).
    tx_order : tuple of int
        0-based TX of each chirp slot at calibration time; its first entry is the
        reference TX (TI: ``TxToEnable(1)`` = TX12).

    Returns
    -------
    RadarCalibration
        0-based ``range_bin`` and complex ``peak_value`` found in ``Rx_fft`` with TI's
        search window (``RangeMat - 1`` and ``PeakValMat`` of TI's own run).

    Raises
    ------
    InputError
        Not a MAT file; ``calibResult``/``params`` or their fields missing; ``Rx_fft`` of
        another shape; a channel whose peak is zero or not finite (its phase offset
        would be NaN).

    Notes
    -----
    ``RangeMat``/``PeakValMat`` are never copied: the peak is searched again in
    ``Rx_fft`` (5N x 16 x 12, RX in device order x TX id), so the result depends only on
    the stored spectrum and the documented search window. For TI's TxBF file the
    window at 8 Msps (bins 81..189, 0-based) reproduces ``RangeMat`` exactly; so does
    any rate from 5 to 11.25 Msps, because the reflector dominates the window.

    References
    ----------
    TI ``genCalibrationMatrixCascade/dataPath.m``; REFERENCE.md §1.
    """
    path = Path(path)
    calib_result, params = _load_ti_mat(path)
    spectrum = _mat_field(path, calib_result, "calibResult", "Rx_fft")
    spectrum = np.asarray(spectrum)
    if (
        spectrum.ndim != 3
        or spectrum.shape[1:] != (MMWCAS_N_RX, MMWCAS_N_TX)
        or spectrum.shape[0] % interp
    ):
        raise InputError(
            path, "calibResult.Rx_fft shape",
            expected=f"({interp}N, {MMWCAS_N_RX}, {MMWCAS_N_TX})", found=spectrum.shape,
        )
    if not np.issubdtype(spectrum.dtype, np.number):
        raise InputError(path, "calibResult.Rx_fft", expected="numbers", found=spectrum.dtype)
    slope_mhz_per_us = float(_mat_field(path, params, "params", "Slope_MHzperus"))
    slope_hz_per_s = slope_mhz_per_us * 1e12
    sample_rate_hz = _mat_sample_rate(path, params, sample_rate_hz)
    n_samples = spectrum.shape[0] // interp
    try:
        first_bin, last_bin = ti_search_window(
            n_samples=n_samples, slope_hz_per_s=slope_hz_per_s, sample_rate_hz=sample_rate_hz,
            target_range_m=target_range_m, interp=interp,
        )
    except InputError as exc:
        raise InputError(path, exc.what, expected=exc.expected, found=exc.found) from None
    spectrum_tx_rx = np.transpose(spectrum, (2, 1, 0))  # (12, 16, 5N)
    range_bin, peak_value = _find_peaks(spectrum_tx_rx, first_bin, last_bin)
    _check_peaks(peak_value, path)
    return RadarCalibration(
        slope_hz_per_s=slope_hz_per_s,
        sample_rate_hz=sample_rate_hz,
        target_range_m=float(target_range_m),
        interp=int(interp),
        reference=(int(tx_order[0]), 0),
        range_bin=range_bin,
        peak_value=peak_value,
        n_samples=int(n_samples),
    )


def _load_ti_mat(path: Path):
    from scipy.io import loadmat  # scipy.io is slow to import; only this reader needs it

    if not path.is_file():
        raise InputError(path, "TI calibration file", expected="a .mat file", found="missing")
    from scipy.io.matlab import MatReadError

    try:
        contents = loadmat(path, squeeze_me=True, struct_as_record=False)
    except (MatReadError, ValueError, TypeError, OSError, NotImplementedError) as exc:
        raise InputError(path, "MAT file", expected="MATLAB v5/v7 .mat", found=str(exc)) from None
    for name in ("calibResult", "params"):
        if name not in contents:
            raise InputError(path, f"variable {name}", expected="present", found="missing")
    return contents["calibResult"], contents["params"]


def _mat_field(path: Path, struct: object, struct_name: str, field: str):
    if not hasattr(struct, "_fieldnames") or field not in struct._fieldnames:
        raise InputError(path, f"{struct_name}.{field}", expected="present", found="missing")
    return getattr(struct, field)


def _mat_sample_rate(path: Path, params: object, sample_rate_hz: float | None) -> float:
    stored = getattr(params, "Sampling_Rate_sps", None)
    if stored is not None:
        stored = float(stored)
        if sample_rate_hz is not None and not np.isclose(stored, sample_rate_hz, rtol=1e-9):
            raise InputError(
                path, "params.Sampling_Rate_sps vs sample_rate_hz",
                expected=f"{sample_rate_hz:g}", found=f"{stored:g}",
            )
        return stored
    return float(TI_DEFAULT_SAMPLE_RATE_HZ if sample_rate_hz is None else sample_rate_hz)


def apply_calibration(
    cube: np.ndarray,
    calibration: RadarCalibration,
    config: RadarConfig,
    *,
    equalize_amplitude: bool = False,
    out: np.ndarray | None = None,
) -> np.ndarray:
    """Correct a frame's per-channel frequency and phase (TI ``calibrationCascade``).

    Parameters
    ----------
    cube : ndarray, complex, shape (loops, 12, 16, samples)
        Frame to correct, TX in TX-id order, RX in device order.
    calibration : RadarCalibration
        From :func:`estimate_calibration`, :func:`calibration_from_ti_mat` or
        ``radar_calibration.json``.
    config : RadarConfig
        The capture's chirp configuration (slope and sample rate may differ from the
        calibration's).
    equalize_amplitude : bool
        False (TI's default, ``phaseCalibOnly = 1``): correct the phase only.
        True: also divide out the amplitude mismatch (the full ratio
        ``PeakValMat(ref) / PeakValMat(tx, rx)``).
    out : ndarray, optional
        complex64 array of the cube's shape to write the result into; it may be
        ``cube`` itself (in place, no 25 MB allocation per TI-default frame).

    Returns
    -------
    ndarray, complex64, same shape as ``cube``
        ``cube[l, tx, rx, n] * exp(-j 2 pi delta[tx, rx] n / (interp N_cal)) * g[tx, rx]``
        with ``delta = (range_bin[tx, rx] - range_bin[ref]) (fs_cal / fs) (S / S_cal)``
        and ``g = peak_value[ref] / peak_value[tx, rx]`` (unit modulus unless
        ``equalize_amplitude``).

    Notes
    -----
    A peak-bin offset ``delta_cal`` of the ``interp N_cal``-point calibration FFT is a
    delay offset; in a capture with slope S and rate fs it is a beat-frequency offset of
    ``delta_cal (fs_cal / (interp N_cal)) (S / S_cal)`` Hz, i.e. a phase ramp of
    ``2 pi delta n / (interp N_cal)`` per sample. TI divides by the *capture's*
    ``N`` instead of ``N_cal``; both agree when the capture has as many samples as the
    calibration (all of TI's examples). When ``calibration.n_samples`` is unknown (a
    file without it), the capture's N is used, as TI does.

    The correction is one (12, 16, N) complex64 table built once and broadcast over
    the loops: the same product as TI's per-TX ``repmat`` loop, in one pass over the
    cube.

    References
    ----------
    TI ``calibrationCascade/datapath.m``; REFERENCE.md §1; paper Sec. 7.
    """
    cube = _check_cube(cube, n_samples=config.n_samples)
    correction = calibration_correction(
        calibration, config, equalize_amplitude=equalize_amplitude
    )
    if out is None:
        return np.multiply(cube, correction, dtype=np.complex64)
    if out.shape != cube.shape or out.dtype != np.complex64:
        raise ValueError(f"out must be complex64 of shape {cube.shape}, got "
                         f"{out.dtype} {out.shape}")
    return np.multiply(cube, correction, out=out)


def calibration_correction(
    calibration: RadarCalibration,
    config: RadarConfig,
    *,
    equalize_amplitude: bool = False,
) -> np.ndarray:
    """The (12, 16, samples) complex64 factor that :func:`apply_calibration` multiplies by.

    Parameters
    ----------
    calibration : RadarCalibration
        The channel calibration.
    config : RadarConfig
        The capture's chirp configuration.
    equalize_amplitude : bool
        See :func:`apply_calibration`.

    Returns
    -------
    ndarray, complex64, shape (12, 16, config.n_samples)
        Frequency ramp times complex gain per channel; hoist it out of a frame loop.

    References
    ----------
    TI ``calibrationCascade/datapath.m``; REFERENCE.md §1.
    """
    range_bin = np.asarray(calibration.range_bin, dtype=float)
    peak_value = np.asarray(calibration.peak_value, dtype=np.complex128)
    if range_bin.shape != (MMWCAS_N_TX, MMWCAS_N_RX) or peak_value.shape != range_bin.shape:
        raise InputError(
            None, "calibration table shape", expected=(MMWCAS_N_TX, MMWCAS_N_RX),
            found=(range_bin.shape, peak_value.shape),
        )
    if np.any(peak_value == 0):
        raise InputError(None, "calibration peak_value", expected="non-zero", found="zero")
    ref_tx, ref_rx = calibration.reference
    n_samples_cal = calibration.n_samples or config.n_samples
    bin_offset = _frequency_offset_bins(calibration, config, range_bin, (ref_tx, ref_rx))
    step_rad = (-2.0 * np.pi / (calibration.interp * n_samples_cal)) * bin_offset
    gain = peak_value[ref_tx, ref_rx] / peak_value
    if not equalize_amplitude:
        gain = gain / np.abs(gain)
    return (_phase_ramp(step_rad, config.n_samples) * gain[..., None]).astype(np.complex64)


_RAMP_BLOCK = 16
"""Samples per block of :func:`_phase_ramp`'s two-level product."""


def _phase_ramp(step_rad: np.ndarray, n_samples: int) -> np.ndarray:
    """``exp(1j * step_rad[..., None] * n)`` for n = 0..n_samples-1, complex128.

    Equivalent to the direct exponential (to ~1e-15): with n = B h + l, the ramp is
    ``exp(j step B h) exp(j step l)``, so only n_samples / B + B exponentials per channel
    are evaluated instead of n_samples (8x fewer for 256 samples), and the rest is one
    complex multiply per sample.
    """
    block = _RAMP_BLOCK
    n_blocks = -(-n_samples // block)
    coarse = np.exp(1j * step_rad[..., None] * (block * np.arange(n_blocks)))
    fine = np.exp(1j * step_rad[..., None] * np.arange(block))
    ramp = coarse[..., :, None] * fine[..., None, :]
    return ramp.reshape(*step_rad.shape, n_blocks * block)[..., :n_samples]


def _frequency_offset_bins(
    calibration: RadarCalibration,
    config: RadarConfig,
    range_bin: np.ndarray,
    reference: tuple[int, int],
) -> np.ndarray:
    """TI's ``freq_calib`` before the 2 pi / (interp N): bin offsets scaled to the capture."""
    rate_ratio = calibration.sample_rate_hz / config.sample_rate_hz
    slope_ratio = config.slope_hz_per_s / calibration.slope_hz_per_s
    return (range_bin - range_bin[reference]) * rate_ratio * slope_ratio
