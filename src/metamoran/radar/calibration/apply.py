""":func:`apply_calibration` and :func:`calibration_correction`: TI's time-domain channel
correction (``calibrationCascade/datapath.m``), a frequency shift and a phase (and
optionally amplitude) per channel.
"""

from __future__ import annotations

import numpy as np

from ...errors import InputError
from ...types import RadarCalibration
from ..config import RadarConfig
from .board import MMWCAS_N_RX, MMWCAS_N_TX
from .estimate import _check_cube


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
    TI ``calibrationCascade/datapath.m``; REFERENCE.md §1; paper Sec. 8.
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
