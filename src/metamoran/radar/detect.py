"""Whole-frame detection: a radar cube in, point detections with range/angles/velocity out.

Chain (paper Sec. 4.3, the standard FMCW pipeline of [tifunda]): range FFT ->
(optional static clutter removal) -> Doppler FFT -> non-coherent integration over the
virtual channels -> 2-D CFAR on range-Doppler -> for the CFAR peaks only: TDM-MIMO
Doppler compensation, azimuth from the 86-element ULA (zero-padded FFT, sub-bin
interpolation), elevation from the elevation rows, SNR.
"""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np
import scipy.fft

from .array import AntennaArray
from .beamforming.fft import ula_spacing_m
from .cfar import CfarResult, Peak, cfar_2d, find_peaks, parabolic_offset
from .config import RadarConfig
from .processing import (
    WindowSpec,
    compensate_tdm_doppler,
    doppler_velocities_mps,
    range_bin_to_m,
    window_weights,
)

__all__ = ["Detection", "detect_targets"]

_CFAR_BOUNDARY = ("wrap", "reflect")  # Doppler is circular, range is not


@dataclass(frozen=True)
class Detection:
    """One detected point reflector (radar frame, CAPTURE_FORMAT.md conventions).

    Attributes
    ----------
    range_m : float
        Range from the array centre, averaged over the frame (a moving target is
        reported at its frame-centre range).
    azimuth_rad : float
        atan2(x, y), positive right.
    elevation_rad : float
        atan2(z, hypot(x, y)), positive up.
    velocity_mps : float
        Radial velocity, positive moving away (unambiguous within
        ``+/- config.max_velocity_mps``).
    snr_db : float
        Range-Doppler cell power over the CFAR noise estimate, after non-coherent
        integration over the channels; for a second source in the same cell, lowered by
        its angle-power ratio to the strongest.
    """

    range_m: float
    azimuth_rad: float
    elevation_rad: float
    velocity_mps: float
    snr_db: float

    def to_json_dict(self) -> dict:
        """``{"range_m", "azimuth_deg", "elevation_deg", "velocity_mps", "snr_db"}``."""
        return {
            "range_m": float(self.range_m),
            "azimuth_deg": float(np.rad2deg(self.azimuth_rad)),
            "elevation_deg": float(np.rad2deg(self.elevation_rad)),
            "velocity_mps": float(self.velocity_mps),
            "snr_db": float(self.snr_db),
        }


def detect_targets(
    cube: np.ndarray,
    config: RadarConfig,
    array: AntennaArray,
    *,
    range_window: WindowSpec = "hann",
    doppler_window: WindowSpec = "hann",
    remove_static: bool = False,
    cfar_method: str = "ca",
    guard_cells: tuple[int, int] = (2, 2),
    training_cells: tuple[int, int] = (4, 8),
    pfa: float = 1e-6,
    n_angle_fft: int = 1024,
    angle_window: WindowSpec = None,
    angle_dynamic_range_db: float = 10.0,
    max_elevation_rad: float = np.deg2rad(40.0),
    workers: int | None = -1,
) -> list[Detection]:
    """Detect point reflectors in one frame.

    Parameters
    ----------
    cube : ndarray, complex64, shape (loops, tx, rx, samples)
        One frame, TX in TX-id order (calibrated if a calibration exists).
    config : RadarConfig
        Chirp/loop timing, TDM order, wavelength.
    array : AntennaArray
        Virtual channel positions (must have an azimuth ULA).
    range_window, doppler_window : str or array_like or None, optional
        Windows over samples and loops; default Hann.
    remove_static : bool, optional
        Subtract the mean over loops (keep only moving targets); default False.
    cfar_method : {"ca", "os"}, optional
        CFAR on the integrated range-Doppler map (axis 0 Doppler, circular).
    guard_cells, training_cells : (int, int), optional
        CFAR half-widths (Doppler, range).
    pfa : float, optional
        CFAR false-alarm probability per cell; default 1e-6.
    n_angle_fft : int, optional
        Zero-padded azimuth FFT length; default 1024 (~0.11 deg bins at boresight).
    angle_window : str or array_like or None, optional
        Taper across the ULA; default none (full 1.4 deg resolution).
    angle_dynamic_range_db : float, optional
        Azimuth peaks of one range-Doppler cell within this many dB of the strongest
        are reported as separate detections; default 10 dB (below the -13 dB first
        sidelobe of the untapered ULA).
    max_elevation_rad : float, optional
        Elevation search interval ``+/-`` this; default 40 deg.
    workers : int, optional
        Threads for the range/Doppler stage (-1 = all cores, None = 1).

    Returns
    -------
    list of Detection
        Sorted by decreasing range-Doppler power.

    Notes
    -----
    Range and velocity come from log-parabolic (Gaussian) interpolation of the CFAR
    peak on the integrated range-Doppler map; azimuth from the same interpolation on
    the zero-padded ULA spectrum in ``sin(azimuth)``, mapped with the true
    ``d / lambda`` (:func:`~metamoran.radar.beamforming.fft.ula_sine_axis`). The ULA
    gives ``u_x = sin(az) cos(el)``; elevation comes from a Bartlett scan of ``u_z``
    over all channels after removing the ``u_x`` phase, then
    ``az = arcsin(u_x / cos(el))``. Angle processing runs only on the CFAR peaks, not
    on the full cube.

    References
    ----------
    Paper Sec. 3 (86 x 4 virtual antennas, 1.4 x 18 deg), Sec. 4.3 and Sec. 8.4
    (Doppler detection of moving objects), Sec. 7 (hardware).
    """
    cube = _check_inputs(cube, config, array)
    spectrum, power = _range_doppler_power(
        cube, range_window=range_window, doppler_window=doppler_window,
        remove_static=remove_static, workers=workers,
    )
    n_looks = len(set(config.tx_order) & set(range(array.n_tx))) * array.n_rx
    cfar = cfar_2d(
        power, method=cfar_method, guard_cells=guard_cells, training_cells=training_cells,
        pfa=pfa, n_integrated=max(n_looks, 1), boundary=_CFAR_BOUNDARY,
    )
    peaks = find_peaks(power, cfar, boundary=_CFAR_BOUNDARY)
    if not peaks:
        return []
    return _angles_of_peaks(
        spectrum, peaks, cfar, config, array, n_angle_fft=n_angle_fft,
        angle_window=angle_window, angle_dynamic_range_db=angle_dynamic_range_db,
        max_elevation_rad=max_elevation_rad, workers=workers,
    )


def _check_inputs(cube: np.ndarray, config: RadarConfig, array: AntennaArray) -> np.ndarray:
    cube = np.asarray(cube)
    if not np.iscomplexobj(cube):
        raise ValueError(f"cube must be complex, got dtype {cube.dtype}")
    expected = (config.n_loops, array.n_tx, array.n_rx, config.n_samples)
    if cube.shape != expected:
        raise ValueError(f"cube shape {cube.shape} does not match config/array {expected}")
    return cube.astype(np.complex64, copy=False)


def _range_doppler_power(
    cube: np.ndarray,
    *,
    range_window: WindowSpec,
    doppler_window: WindowSpec,
    remove_static: bool,
    workers: int | None,
) -> tuple[np.ndarray, np.ndarray]:
    """Windowed range spectrum of the cube and its integrated range-Doppler power.

    Returns ``spectrum`` (loops, tx, rx, range), complex64, with *both* windows already
    applied (so a Doppler DFT over its loop axis gives the Doppler spectrum), and
    ``power`` (doppler, range), float32, ``sum_{tx, rx} |X|^2`` fftshifted along Doppler.

    Equivalent to ``range_doppler_map`` (one window multiply, range FFT, Doppler FFT,
    ``|.|^2`` summed over channels), computed one TX at a time so that each 2 MB block
    stays in cache through all passes, TX blocks split over ``workers`` threads (numpy
    and scipy.fft release the GIL). The full Doppler cube is never stored: the angle
    stage recomputes the few Doppler cells it needs from ``spectrum``
    (:func:`_doppler_vectors`).
    """
    n_loops, n_tx, n_rx, n_samples = cube.shape
    weights = (
        window_weights(doppler_window, n_loops)[:, None]
        * window_weights(range_window, n_samples)[None, :]
    )[:, None, :]  # (L, 1, N)
    spectrum = np.empty(cube.shape, dtype=np.complex64)

    def process(tx_indices: range) -> np.ndarray:
        power = np.zeros((n_loops, 2 * n_samples), dtype=np.float32)
        for tx in tx_indices:
            block = cube[:, tx]  # (L, R, N)
            if remove_static:
                block = block - block.mean(axis=0, keepdims=True, dtype=np.complex64)
            block = np.multiply(block, weights, dtype=np.complex64)
            block = scipy.fft.fft(block, axis=-1, overwrite_x=True)
            spectrum[:, tx] = block
            block = scipy.fft.fft(block, axis=0, overwrite_x=True)
            as_real = block.view(np.float32)  # (L, R, 2N): re, im interleaved
            power += np.einsum("lrk,lrk->lk", as_real, as_real)
        return power

    n_threads = _thread_count(workers, n_tx)
    if n_threads == 1:
        summed = process(range(n_tx))
    else:
        with ThreadPoolExecutor(n_threads) as pool:
            parts = list(pool.map(process, [range(i, n_tx, n_threads) for i in range(n_threads)]))
        summed = np.sum(parts, axis=0)
    power = summed[:, 0::2] + summed[:, 1::2]
    return spectrum, np.fft.fftshift(power, axes=0)


def _thread_count(workers: int | None, n_tasks: int) -> int:
    if workers is None:
        return 1
    if workers < 0:
        workers = os.cpu_count() or 1
    return max(1, min(int(workers), n_tasks))


def _doppler_vectors(
    spectrum: np.ndarray, doppler_bins: np.ndarray, range_bins: np.ndarray
) -> np.ndarray:
    """Doppler-FFT values of all channels at a few (unshifted Doppler, range) cells.

    A direct DFT over loops of the (already windowed) range spectrum:
    ``X[p, tx, rx] = sum_l S[l, tx, rx, k_p] exp(-j 2 pi l d_p / L)``, identical to the
    Doppler FFT at those cells.
    """
    n_loops = spectrum.shape[0]
    gathered = spectrum[..., range_bins]  # (L, T, R, P)
    kernel = np.exp(-2j * np.pi * np.outer(doppler_bins, np.arange(n_loops)) / n_loops)
    return np.einsum("ltrp,pl->ptr", gathered, kernel.astype(np.complex64))


def _angles_of_peaks(
    spectrum: np.ndarray,
    peaks: list[Peak],
    cfar: CfarResult,
    config: RadarConfig,
    array: AntennaArray,
    *,
    n_angle_fft: int,
    angle_window: WindowSpec,
    angle_dynamic_range_db: float,
    max_elevation_rad: float,
    workers: int | None,
) -> list[Detection]:
    n_doppler, _, _, n_range = spectrum.shape
    shifted = np.array([p.index[0] for p in peaks])
    range_bin = np.array([p.index[1] for p in peaks])
    unshifted = (shifted - n_doppler // 2) % n_doppler
    vectors = _doppler_vectors(spectrum, unshifted, range_bin)  # (P, T, R)
    velocity_step = doppler_velocities_mps(config, n_doppler)[1] - doppler_velocities_mps(
        config, n_doppler
    )[0]
    velocity_mps = np.array([(p.position[0] - n_doppler // 2) * velocity_step for p in peaks])
    vectors = compensate_tdm_doppler(vectors, config, velocity_mps, tx_axis=1)
    tx, rx = array.azimuth_ula()
    if n_angle_fft < tx.size:
        raise ValueError(f"n_angle_fft ({n_angle_fft}) must be >= ULA size ({tx.size})")
    angle = _AngleSpectrum(
        tx=tx, rx=rx, weights=window_weights(angle_window, tx.size), n_fft=n_angle_fft,
        sine_per_bin=config.wavelength_m / ula_spacing_m(array), workers=workers,
    )
    detections = []
    for peak, vector, velocity in zip(peaks, vectors, velocity_mps, strict=True):
        range_m = float(range_bin_to_m(peak.position[1], config, n_range))
        for u_x, relative_db, focused in _cell_azimuths(
            vector, range_m, config, array, angle, dynamic_range_db=angle_dynamic_range_db
        ):
            elevation_rad = _elevation(focused, u_x, config, array, max_elevation_rad)
            azimuth_rad = float(np.arcsin(np.clip(u_x / np.cos(elevation_rad), -1.0, 1.0)))
            detections.append(
                Detection(
                    range_m=range_m, azimuth_rad=azimuth_rad, elevation_rad=elevation_rad,
                    velocity_mps=float(velocity), snr_db=peak.snr_db + relative_db,
                )
            )
    return detections


@dataclass(frozen=True)
class _AngleSpectrum:
    """Zero-padded ULA FFT: ``u = (k - n/2) / n * lambda / d`` for fftshifted bin ``k``."""

    tx: np.ndarray
    rx: np.ndarray
    weights: np.ndarray
    n_fft: int
    sine_per_bin: float  # lambda / d
    workers: int | None

    def log_power(self, vector: np.ndarray) -> np.ndarray:
        elements = vector[self.tx, self.rx] * self.weights
        spectrum = scipy.fft.fftshift(
            scipy.fft.ifft(elements, n=self.n_fft, norm="forward", workers=self.workers)
        )
        power = spectrum.real.astype(float) ** 2 + spectrum.imag.astype(float) ** 2
        return np.log(np.maximum(power, np.finfo(float).tiny))

    def sine(self, position: float) -> float:
        return float((position - self.n_fft // 2) / self.n_fft * self.sine_per_bin)

    def position(self, sine: float) -> float:
        return sine / self.sine_per_bin * self.n_fft + self.n_fft // 2


def _near_field_focus(
    vector: np.ndarray, range_m: float, u_x: float, config: RadarConfig, array: AntennaArray
) -> np.ndarray:
    """Remove the second-order (Fresnel) path term of a point at ``range_m``, ``u_x``.

    ``|R u - p| = R - u.p + (|p|^2 - (u.p)^2) / (2 R) + O(R^-2)`` for each TX and RX
    position ``p``; the far-field steering vectors keep only the first two terms. The
    MMWCAS aperture (~0.17 m) has a far-field distance ``2 D^2 / lambda`` of ~15 m, so
    at the ranges of the short-range presets the quadratic term reaches ~1 rad and
    splits the beam; multiplying by ``exp(-j 2 pi q / lambda)`` focuses it. Elevation
    is taken as 0 in ``u`` (the elevation rows sit within 12 mm of z = 0).
    """
    u = np.array([u_x, np.sqrt(max(0.0, 1.0 - u_x**2)), 0.0])
    t, r = array.tx_positions_m, array.rx_positions_m
    q_tx_m = np.sum(t**2, axis=-1) - (t @ u) ** 2
    q_rx_m = np.sum(r**2, axis=-1) - (r @ u) ** 2
    path_m = (q_tx_m[:, None] + q_rx_m[None, :]) / (2.0 * max(range_m, 1e-3))
    return vector * np.exp(-2j * np.pi / config.wavelength_m * path_m).astype(np.complex64)


def _refine(log_power: np.ndarray, near: float, half_width: int = 3) -> float:
    """Fractional position of the maximum of ``log_power`` within +/- half_width bins."""
    n = log_power.size
    bins = (int(round(near)) + np.arange(-half_width, half_width + 1)) % n
    best = int(bins[np.argmax(log_power[bins])])
    offset = parabolic_offset(log_power[(best - 1) % n], log_power[best],
                              log_power[(best + 1) % n])
    position = best + float(offset)
    # unwrap next to ``near`` (the spectrum is circular)
    return position + n * np.round((near - position) / n)


def _cell_azimuths(
    vector: np.ndarray,
    range_m: float,
    config: RadarConfig,
    array: AntennaArray,
    angle: _AngleSpectrum,
    *,
    dynamic_range_db: float,
) -> list[tuple[float, float, np.ndarray]]:
    """Azimuth peaks of one range-Doppler cell: ``[(u_x, dB below strongest, focused)]``.

    1. focus at broadside, take the strongest ULA-FFT peak; 2. refocus there and keep
    every local maximum within ``dynamic_range_db`` of the strongest; 3. refocus on
    each and refine its position (log-parabolic interpolation of the zero-padded FFT).
    ``u_x = sin(az) cos(el)``.
    """
    first = angle.log_power(_near_field_focus(vector, range_m, 0.0, config, array))
    u_strongest = angle.sine(_refine(first, float(np.argmax(first))))
    log_power = angle.log_power(_near_field_focus(vector, range_m, u_strongest, config, array))
    left, right = np.roll(log_power, 1), np.roll(log_power, -1)
    bins = np.flatnonzero((log_power > left) & (log_power >= right))
    relative = (log_power[bins] - log_power[bins].max()) * (10.0 / np.log(10.0))
    keep = relative >= -abs(dynamic_range_db)
    results = []
    for k in np.argsort(-relative)[keep[np.argsort(-relative)]]:
        u_guess = angle.sine(float(bins[k]))
        focused = _near_field_focus(vector, range_m, u_guess, config, array)
        u_x = angle.sine(_refine(angle.log_power(focused), float(bins[k])))
        if abs(u_x) <= 1.0:
            results.append((u_x, float(relative[k]), focused))
    return results


def _elevation(
    vector: np.ndarray,
    u_x: float,
    config: RadarConfig,
    array: AntennaArray,
    max_elevation_rad: float,
) -> float:
    """Elevation from the elevation rows: Bartlett scan of ``u_z`` at fixed ``u_x``.

    The ``u_x`` phase of every channel is removed and the channels of each elevation
    row are summed (coherently, so each row weighs by its channel count); the
    ``u_z`` maximising ``|sum_q y_q exp(+j 2 pi u_z z_q / lambda)|`` on a uniform grid,
    refined by log-parabolic interpolation, gives ``el = arcsin(u_z)``.
    """
    rows = array.elevation_rows()
    if len(rows) < 2:
        return 0.0
    virtual_m = array.virtual_positions_m
    wavenumber = 2.0 * np.pi / config.wavelength_m
    row_sums, row_z_m = [], []
    for tx, rx in rows.values():
        x_m = virtual_m[tx, rx, 0]
        row_sums.append(np.sum(vector[tx, rx] * np.exp(1j * wavenumber * u_x * x_m)))
        row_z_m.append(float(np.mean(virtual_m[tx, rx, 2])))
    u_limit = np.sin(min(abs(max_elevation_rad), np.pi / 2))
    u_grid = np.linspace(-u_limit, u_limit, 801)
    beams = np.exp(1j * wavenumber * np.outer(u_grid, row_z_m)) @ np.array(row_sums)
    log_power = np.log(np.maximum(np.abs(beams) ** 2, np.finfo(float).tiny))
    best = int(np.argmax(log_power))
    u_z = u_grid[best]
    if 0 < best < u_grid.size - 1:
        offset = parabolic_offset(log_power[best - 1], log_power[best], log_power[best + 1])
        u_z += float(offset) * (u_grid[1] - u_grid[0])
    return float(np.arcsin(np.clip(u_z, -1.0, 1.0)))
