"""Whole-frame detection: a radar cube in, point detections with range/angles/velocity out.

Chain (paper Sec. 5.3, the standard FMCW pipeline of [tifunda]): range FFT ->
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
from .cfar import Peak, cfar_2d, find_peaks, parabolic_offset
from .config import RadarConfig
from .processing import (
    WindowSpec,
    compensate_tdm_doppler,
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
    workers: int | None = None,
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
        sidelobe of the untapered ULA). A second peak must also exceed the angle-bin
        noise (per-channel CFAR noise times the taper's power gain) by ``-ln(pfa)``.
    max_elevation_rad : float, optional
        Elevation search interval ``+/-`` this; default 40 deg.
    workers : int, optional
        Threads for the range/Doppler stage (-1 = all cores); default None = one
        thread, the fastest on a loaded machine and safe inside process pools (on an
        idle multi-core machine ``-1`` is faster).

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
    ``az = arcsin(u_x / cos(el))``. Before the angle FFT each cell's channels are
    focused at its range (second-order Fresnel term of the exact TX/RX paths): the
    0.17 m aperture's far-field distance is ~15 m, and uncorrected near-field phase
    splits the beam of a close target. The CFAR threshold uses the exact statistics of
    ``n_tx_active * n_rx`` integrated looks; with ``remove_static`` the zero-Doppler bin
    and its two neighbours (emptied by the mean removal) neither train nor detect.
    Angle processing runs only on the CFAR peaks, not on the full cube; the full
    Doppler cube is never stored (the few cells needed are recomputed by a direct DFT).

    References
    ----------
    Paper Sec. 3 (86 x 4 virtual antennas, 1.4 x 18 deg), Sec. 5.3 and Sec. 10.2
    (Doppler detection of moving objects), Sec. 8 (hardware).
    """
    cube = _check_inputs(cube, config, array)
    spectrum, power = _range_doppler_power(
        cube, range_window=range_window, doppler_window=doppler_window,
        remove_static=remove_static, workers=workers,
    )
    n_looks = len(set(config.tx_order) & set(range(array.n_tx))) * array.n_rx
    valid = np.ones(power.shape, dtype=bool)
    if remove_static:  # the mean removal empties zero Doppler and its window leakage
        zero = power.shape[0] // 2
        valid[max(zero - 1, 0): zero + 2] = False
    cfar = cfar_2d(
        power, method=cfar_method, guard_cells=guard_cells, training_cells=training_cells,
        pfa=pfa, n_integrated=max(n_looks, 1), boundary=_CFAR_BOUNDARY, valid=valid,
    )
    peaks = find_peaks(power, cfar, boundary=_CFAR_BOUNDARY)
    if not peaks:
        return []
    return _angles_of_peaks(
        spectrum, peaks, config, array, n_looks=max(n_looks, 1), pfa=pfa,
        n_angle_fft=n_angle_fft,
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
) -> tuple[list[np.ndarray], np.ndarray]:
    """Windowed range spectrum of the cube and its integrated range-Doppler power.

    Returns ``spectrum``, one complex64 (loops, rx, range) block per TX, with *both*
    windows already applied (so a Doppler DFT over its loop axis gives the Doppler
    spectrum), and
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
    # TX-major storage: each TX's (L, R, N) block is contiguous and written in place;
    # one scratch block per thread for the Doppler FFT (no per-block allocations).
    storage = np.empty((n_tx, n_loops, n_rx, n_samples), dtype=np.complex64)

    def process(tx_indices: range) -> np.ndarray:
        power = np.zeros((n_loops, 2 * n_samples), dtype=np.float32)
        scratch = np.empty((n_loops, n_rx, n_samples), dtype=np.complex64)
        for tx in tx_indices:
            block = cube[:, tx]  # (L, R, N)
            if remove_static:
                block = block - block.mean(axis=0, keepdims=True, dtype=np.complex64)
            np.multiply(block, weights, out=storage[tx])
            _fft_in_place(storage[tx], axis=-1)
            np.copyto(scratch, storage[tx])
            _fft_in_place(scratch, axis=0)
            as_real = scratch.view(np.float32)  # (L, R, 2N): re, im interleaved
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
    return list(storage), np.fft.fftshift(power, axes=0)


def _fft_in_place(block: np.ndarray, *, axis: int) -> None:
    """FFT of a contiguous complex64 block along ``axis``, result left in ``block``."""
    result = scipy.fft.fft(block, axis=axis, overwrite_x=True)
    if not np.shares_memory(result, block):
        block[...] = result


def _thread_count(workers: int | None, n_tasks: int) -> int:
    if workers is None:
        return 1
    if workers < 0:
        workers = os.cpu_count() or 1
    return max(1, min(int(workers), n_tasks))


def _doppler_vectors(
    spectrum: list[np.ndarray], doppler_bins: np.ndarray, range_bins: np.ndarray
) -> np.ndarray:
    """Doppler-FFT values of all channels at a few (unshifted Doppler, range) cells.

    A direct DFT over loops of the (already windowed) range spectrum, one (L, R, K)
    block per TX: ``X[p, tx, rx] = sum_l S_tx[l, rx, k_p] exp(-j 2 pi l d_p / L)``,
    identical to the Doppler FFT at those cells.
    """
    n_loops = spectrum[0].shape[0]
    gathered = np.stack([block[..., range_bins] for block in spectrum], axis=1)  # (L,T,R,P)
    kernel = np.exp(-2j * np.pi * np.outer(doppler_bins, np.arange(n_loops)) / n_loops)
    return np.einsum("ltrp,pl->ptr", gathered, kernel.astype(np.complex64))


def _angles_of_peaks(
    spectrum: list[np.ndarray],
    peaks: list[Peak],
    config: RadarConfig,
    array: AntennaArray,
    *,
    n_looks: int,
    pfa: float,
    n_angle_fft: int,
    angle_window: WindowSpec,
    angle_dynamic_range_db: float,
    max_elevation_rad: float,
    workers: int | None,
) -> list[Detection]:
    """Angles (and the final records) of the CFAR peaks, all peaks processed together."""
    n_doppler, _, n_range = spectrum[0].shape
    shifted = np.array([p.index[0] for p in peaks])
    range_bin = np.array([p.index[1] for p in peaks])
    unshifted = (shifted - n_doppler // 2) % n_doppler
    vectors = _doppler_vectors(spectrum, unshifted, range_bin)  # (P, T, R)
    velocity_step_mps = config.velocity_resolution_mps * config.n_loops / n_doppler
    velocity_mps = np.array([(p.position[0] - n_doppler // 2) for p in peaks]) * (
        velocity_step_mps
    )
    vectors = compensate_tdm_doppler(vectors, config, velocity_mps, tx_axis=1)
    range_m = range_bin_to_m(np.array([p.position[1] for p in peaks]), config, n_range)
    tx, rx = array.azimuth_ula()
    if n_angle_fft < tx.size:
        raise ValueError(f"n_angle_fft ({n_angle_fft}) must be >= ULA size ({tx.size})")
    angle = _AngleSpectrum(
        tx=tx, rx=rx, weights=window_weights(angle_window, tx.size), n_fft=n_angle_fft,
        sine_per_bin=config.wavelength_m / ula_spacing_m(array), workers=workers,
    )
    # Noise of one angle bin: per-channel noise (CFAR estimate / channels) times the
    # power gain of the taper; a second source must clear it like a CFAR detection of an
    # exponential cell, by -ln(pfa).
    bin_noise = np.array([p.noise_power for p in peaks]) / n_looks * float(
        np.sum(angle.weights.astype(float) ** 2)
    )
    with np.errstate(divide="ignore"):
        log_floor = np.log(bin_noise * -np.log(pfa))
    owner, u_x, relative_db, focused = _cell_azimuths(
        vectors, range_m, config, array, angle, dynamic_range_db=angle_dynamic_range_db,
        log_noise_floor=log_floor,
    )
    elevation_rad = _elevations(focused, u_x, config, array, max_elevation_rad)
    azimuth_rad = np.arcsin(np.clip(u_x / np.cos(elevation_rad), -1.0, 1.0))
    return [
        Detection(
            range_m=float(range_m[p]), azimuth_rad=float(az), elevation_rad=float(el),
            velocity_mps=float(velocity_mps[p]), snr_db=float(peaks[p].snr_db + rel),
        )
        for p, az, el, rel in zip(owner, azimuth_rad, elevation_rad, relative_db, strict=True)
    ]


@dataclass(frozen=True)
class _AngleSpectrum:
    """Zero-padded ULA FFT: ``u = (k - n/2) / n * lambda / d`` for fftshifted bin ``k``."""

    tx: np.ndarray
    rx: np.ndarray
    weights: np.ndarray
    n_fft: int
    sine_per_bin: float  # lambda / d
    workers: int | None

    def log_power(self, vectors: np.ndarray) -> np.ndarray:
        """(P, T, R) channel vectors -> (P, n_fft) log power of the fftshifted ULA FFT."""
        elements = vectors[:, self.tx, self.rx] * self.weights
        spectrum = scipy.fft.fftshift(
            scipy.fft.ifft(elements, n=self.n_fft, axis=-1, norm="forward",
                           workers=self.workers),
            axes=-1,
        )
        power = spectrum.real.astype(float) ** 2 + spectrum.imag.astype(float) ** 2
        return np.log(np.maximum(power, np.finfo(float).tiny))

    def sine(self, position: np.ndarray) -> np.ndarray:
        return (np.asarray(position, float) - self.n_fft // 2) / self.n_fft * self.sine_per_bin


def _near_field_focus(
    vectors: np.ndarray,
    range_m: np.ndarray,
    u_x: np.ndarray,
    config: RadarConfig,
    array: AntennaArray,
) -> np.ndarray:
    """Remove the second-order (Fresnel) path term of points at ``range_m``, ``u_x``.

    ``|R u - p| = R - u.p + (|p|^2 - (u.p)^2) / (2 R) + O(R^-2)`` for each TX and RX
    position ``p``; the far-field steering vectors keep only the first two terms. The
    MMWCAS aperture (~0.17 m) has a far-field distance ``2 D^2 / lambda`` of ~15 m, so
    at the ranges of the short-range presets the quadratic term reaches ~1 rad and
    splits the beam; multiplying by ``exp(-j 2 pi q / lambda)`` focuses it. Elevation
    is taken as 0 in ``u`` (the elevation rows sit within 12 mm of z = 0).
    ``vectors`` (P, T, R), ``range_m`` and ``u_x`` (P,).
    """
    u_x = np.asarray(u_x, float)
    u = np.stack([u_x, np.sqrt(np.maximum(0.0, 1.0 - u_x**2)), np.zeros_like(u_x)], axis=-1)
    t, r = array.tx_positions_m, array.rx_positions_m
    q_tx_m = np.sum(t**2, axis=-1) - (u @ t.T) ** 2  # (P, T)
    q_rx_m = np.sum(r**2, axis=-1) - (u @ r.T) ** 2  # (P, R)
    path_m = (q_tx_m[:, :, None] + q_rx_m[:, None, :]) / (
        2.0 * np.maximum(np.asarray(range_m, float), 1e-3)[:, None, None]
    )
    return vectors * np.exp(-2j * np.pi / config.wavelength_m * path_m).astype(np.complex64)


def _refine(log_power: np.ndarray, near: np.ndarray, half_width: int = 3) -> np.ndarray:
    """Per row, fractional position of the maximum within +/- half_width bins of ``near``.

    Log-parabolic interpolation around the best bin; the spectrum is circular and the
    result is unwrapped next to ``near``.
    """
    n = log_power.shape[-1]
    near = np.asarray(near, float)
    rows = np.arange(log_power.shape[0])[:, None]
    window = (np.rint(near).astype(int)[:, None] + np.arange(-half_width, half_width + 1)) % n
    best = window[np.arange(window.shape[0]), np.argmax(log_power[rows, window], axis=1)]
    r = rows[:, 0]
    offset = parabolic_offset(log_power[r, (best - 1) % n], log_power[r, best],
                              log_power[r, (best + 1) % n])
    position = best + offset
    return position + n * np.round((near - position) / n)


def _cell_azimuths(
    vectors: np.ndarray,
    range_m: np.ndarray,
    config: RadarConfig,
    array: AntennaArray,
    angle: _AngleSpectrum,
    *,
    dynamic_range_db: float,
    log_noise_floor: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Azimuth peaks of each range-Doppler cell.

    1. focus at broadside, take the strongest ULA-FFT peak; 2. refocus there and keep
    every local maximum within ``dynamic_range_db`` of the strongest and (except the
    strongest) above ``exp(log_noise_floor)``; 3. refocus on each and refine its
    position (log-parabolic interpolation of the zero-padded FFT).

    Returns
    -------
    owner : (D,) int
        Index of the cell (peak) each azimuth belongs to, strongest first per cell.
    u_x : (D,)
        ``sin(az) cos(el)``.
    relative_db : (D,)
        Power relative to the cell's strongest azimuth peak (0 for it).
    focused : (D, T, R)
        The cell's channels focused on that direction (for elevation).
    """
    n_cells = vectors.shape[0]
    first = angle.log_power(_near_field_focus(vectors, range_m, np.zeros(n_cells), config,
                                              array))
    u_strongest = angle.sine(_refine(first, np.argmax(first, axis=1)))
    log_power = angle.log_power(
        _near_field_focus(vectors, range_m, u_strongest, config, array)
    )
    left, right = np.roll(log_power, 1, axis=1), np.roll(log_power, -1, axis=1)
    is_peak = (log_power > left) & (log_power >= right)
    relative_db = (log_power - np.max(np.where(is_peak, log_power, -np.inf), axis=1,
                                      keepdims=True)) * (10.0 / np.log(10.0))
    keep = is_peak & (relative_db >= -abs(dynamic_range_db)) & (
        (log_power >= np.asarray(log_noise_floor)[:, None]) | (relative_db >= 0.0)
    )
    owner, bins = np.nonzero(keep)
    order = np.lexsort((-relative_db[owner, bins], owner))  # by cell, strongest first
    owner, bins = owner[order], bins[order]
    focused = _near_field_focus(vectors[owner], range_m[owner], angle.sine(bins), config,
                                array)
    u_x = angle.sine(_refine(angle.log_power(focused), bins))
    inside = np.abs(u_x) <= 1.0
    return owner[inside], u_x[inside], relative_db[owner, bins][inside], focused[inside]


def _elevations(
    focused: np.ndarray,
    u_x: np.ndarray,
    config: RadarConfig,
    array: AntennaArray,
    max_elevation_rad: float,
) -> np.ndarray:
    """Elevation from the elevation rows: Bartlett scan of ``u_z`` at fixed ``u_x``.

    For each detection the ``u_x`` phase of every channel is removed and the channels
    of each elevation row are summed (coherently, so each row weighs by its channel
    count); the ``u_z`` maximising ``|sum_q y_q exp(+j 2 pi u_z z_q / lambda)|`` on a
    uniform grid, refined by log-parabolic interpolation, gives ``el = arcsin(u_z)``.
    ``focused`` (D, T, R), ``u_x`` (D,); returns (D,) radians.
    """
    rows = array.elevation_rows()
    if len(rows) < 2 or focused.shape[0] == 0:
        return np.zeros(focused.shape[0])
    virtual_m = array.virtual_positions_m
    wavenumber = 2.0 * np.pi / config.wavelength_m
    row_sums, row_z_m = [], []
    for tx, rx in rows.values():
        x_m = virtual_m[tx, rx, 0]
        derotate = np.exp(1j * wavenumber * np.outer(u_x, x_m))  # (D, C_q)
        row_sums.append(np.sum(focused[:, tx, rx] * derotate, axis=1))
        row_z_m.append(float(np.mean(virtual_m[tx, rx, 2])))
    u_limit = np.sin(min(abs(max_elevation_rad), np.pi / 2))
    u_grid = np.linspace(-u_limit, u_limit, 801)
    beams = np.stack(row_sums, axis=1) @ np.exp(1j * wavenumber * np.outer(row_z_m, u_grid))
    log_power = np.log(np.maximum(np.abs(beams) ** 2, np.finfo(float).tiny))  # (D, G)
    best = np.argmax(log_power, axis=1)
    d = np.arange(best.size)
    interior = (best > 0) & (best < u_grid.size - 1)
    lo, hi = np.clip(best - 1, 0, None), np.clip(best + 1, None, u_grid.size - 1)
    offset = np.where(interior, parabolic_offset(log_power[d, lo], log_power[d, best],
                                                 log_power[d, hi]), 0.0)
    u_z = u_grid[best] + offset * (u_grid[1] - u_grid[0])
    return np.arcsin(np.clip(u_z, -1.0, 1.0))
