""":func:`calibration_from_ti_mat`: TI's ``calibrateResults*.mat``, the peaks recomputed
from its ``Rx_fft`` as TI's own code finds them.
"""

from __future__ import annotations

from os import PathLike
from pathlib import Path

import numpy as np

from ...errors import InputError
from ...types import RadarCalibration
from .board import MMWCAS_N_RX, MMWCAS_N_TX, TI_DEFAULT_SAMPLE_RATE_HZ, TI_DEFAULT_TX_ORDER
from .estimate import _check_peaks, _check_search_options, _find_peaks, _search_window_of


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
        ``target_range_m``, ``interp`` or ``sample_rate_hz`` out of range (checked before
        the file is read; the message names no file); not a MAT file;
        ``calibResult``/``params`` or their fields missing; ``Rx_fft`` of another shape;
        a channel whose peak is zero or not finite (its phase offset would be NaN).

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
    _check_search_options(target_range_m=target_range_m, interp=interp)
    if sample_rate_hz is not None and not (np.isfinite(sample_rate_hz) and sample_rate_hz > 0):
        raise InputError(None, "sample_rate_hz", expected="a finite number > 0",
                         found=sample_rate_hz)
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
    first_bin, last_bin = _search_window_of(
        path, n_samples=n_samples, slope_hz_per_s=slope_hz_per_s, sample_rate_hz=sample_rate_hz,
        target_range_m=target_range_m, interp=interp,
    )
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
