"""Azimuth beam powers over the Doppler aliasing integers, with TDM-MIMO compensation.

Per (Doppler, range) cell and azimuth beam the largest beamformed power over the
aliasing integers ``m`` (``v = v_measured + 2 m v_max``), the TDM phase of every TX
corrected per hypothesis (TI SWRA554 Sec. 3.2), and the noise power of one such beam.
The map the coherent and the Doppler-integrating detectors threshold (paper Sec. 5.3).
"""

from __future__ import annotations

import math

import numpy as np

from ...numerics import row_medians
from ...radar.array import AntennaArray
from ...radar.config import RadarConfig
from ...radar.processing import tx_slot_delays_s


def _azimuth_positions(array: AntennaArray, *, elevated_rows: bool = True):
    """(tx rows used, (n_tx, n_rx) integer azimuth positions, FFT length)."""
    grid = array.virtual_grid_index
    row0 = [t for t in range(array.n_tx) if np.all(grid[t, :, 1] == 0)]
    tx_rows = list(range(array.n_tx)) if elevated_rows else row0
    positions = grid[..., 0] - min(grid[t, :, 0].min() for t in row0)
    if positions[tx_rows].min() < 0:
        raise ValueError("elevated virtual channels lie outside the azimuth row")
    n_fft = int(2 ** math.ceil(math.log2(positions[tx_rows].max() + 1)))
    return tx_rows, positions, n_fft


def _beam_powers(
    spectrum: np.ndarray,
    config: RadarConfig,
    array: AntennaArray,
    *,
    elevated_rows: bool = True,
    fft_order: bool = False,
    range_chunk: int = 128,
) -> np.ndarray:
    """(doppler, range, beam) float32: largest beam power over the aliasing integers.

    For each Doppler bin and aliasing integer ``m`` (``v = v_measured + 2 m v_max``)
    the TDM phase of every TX is corrected, the elevation-0 channels are placed at
    their virtual azimuth positions, those sharing a position summed (duplicates add
    coherently only under the right ``m``) and an FFT over the positions forms the
    azimuth beams; the result keeps, per cell and beam, the largest power over ``m``.
    With ``elevated_rows`` the channels of the TX above the azimuth row (TX1-3, 1-6
    half-wavelengths up) join at their azimuth positions as if the target were at
    elevation 0 (192 channels, +1.25 dB): at long range targets are within a degree of
    the horizon, where the highest row's phase error is under 0.35 rad.

    ``spectrum`` is ``(doppler, tx, rx, range)``, fftshifted along Doppler (zero velocity
    at ``n // 2``, as :func:`metamoran.radar.processing.doppler_fft` returns it) or, with
    ``fft_order``, in FFT order (zero velocity at 0, :func:`_moving_spectrum`); the
    result is fftshifted either way.

    Notes
    -----
    Equivalent to that literal computation (one placement and FFT per ``m``, kept in
    ``tests/test_moving.py`` as the reference; the previous complex-GEMM version is in
    ``tests/test_moving_fast_paths.py``) up to float32 rounding (tested: within 2e-6 of
    the map's maximum, and 1e-4 of the noise level cell by cell). The beam ``k`` of
    hypothesis ``m`` is ``sum_t W[m, t] B_t[k]``, with
    ``B_t[k] = sum_r x[t, r] exp(-2 pi j k p[t, r] / n_fft)`` the beam of TX ``t``
    alone and ``W[m, t] = c(v_d)[t] c(2 m v_max)[t]`` its TDM phase under hypothesis
    ``m`` (the correction is a phase linear in velocity, so it
    factorises): a (2 n_fft x 2 n_rx) real matrix product per TX and Doppler row,
    then one (2 n_alias x 2 n_tx) real product over TX. Both run on split real and
    imaginary planes (``[[Re, -Im], [Im, Re]]`` blocks, single-precision GEMM; faster
    here than complex GEMM) over ``range_chunk`` range bins at a time into preallocated
    buffers that stay in cache; the powers are the squares of the two planes summed.
    """
    tx_rows, positions, n_fft = _azimuth_positions(array, elevated_rows=elevated_rows)
    n_doppler, _, n_rx, n_range = spectrum.shape
    n_tx = len(tx_rows)
    n_slots = len(config.tx_order)
    if range_chunk < 1:
        raise ValueError(f"range_chunk must be >= 1, got {range_chunk}")
    steering = np.exp(
        -2j * np.pi * np.arange(n_fft)[None, :, None] * positions[tx_rows][:, None, :] / n_fft
    )  # (tx, beam, rx)
    beam_matrix = _real_form(steering)  # (tx, 2 beam, 2 rx): [Re B; Im B] = M [Re x; Im x]
    aliases = range(-(n_slots // 2), n_slots - n_slots // 2)
    alias_phase = np.stack(
        [_tdm_correction(2 * m * config.max_velocity_mps, config)[tx_rows] for m in aliases]
    )  # (alias, tx)
    measured_mps = (np.arange(n_doppler) - n_doppler // 2) * config.velocity_resolution_mps
    base = _tdm_correction(measured_mps, config)  # (doppler, slot)
    chunk = min(range_chunk, n_range)
    planes = np.empty((n_tx, 2, n_rx, n_range), dtype=np.float32)
    per_tx = np.empty((n_tx, 2 * n_fft, chunk), dtype=np.float32)
    hypotheses = np.empty((2 * n_slots, n_fft * chunk), dtype=np.float32)
    power = np.empty((n_slots, n_fft * chunk), dtype=np.float32)
    out = np.empty((n_doppler, n_range, n_fft), dtype=np.float32)
    for d in range(n_doppler):
        row = spectrum[(d - n_doppler // 2) % n_doppler if fft_order else d]
        if n_tx != row.shape[0]:
            row = row[tx_rows]
        np.copyto(planes[:, 0], row.real)
        np.copyto(planes[:, 1], row.imag)
        alias_matrix = _real_form(  # rows (re/im, alias), columns (tx, re/im)
            alias_phase * base[d, tx_rows],
            interleaved_columns=True,
        )
        for start in range(0, n_range, chunk):
            stop = min(start + chunk, n_range)
            width = stop - start
            beams = per_tx[:, :, :width]
            np.matmul(beam_matrix, planes.reshape(n_tx, 2 * n_rx, n_range)[:, :, start:stop],
                      out=beams)
            if width == chunk:
                hyp, pwr = hypotheses, power
            else:
                hyp = hypotheses[:, : n_fft * width]
                pwr = power[:, : n_fft * width]
            np.matmul(alias_matrix, beams.reshape(2 * n_tx, n_fft * width), out=hyp)
            np.multiply(hyp, hyp, out=hyp)
            np.add(hyp[:n_slots], hyp[n_slots:], out=pwr)
            out[d, start:stop] = pwr.max(axis=0).reshape(n_fft, width).T
    return out


def _real_form(matrix: np.ndarray, *, interleaved_columns: bool = False) -> np.ndarray:
    """float32 real form ``(..., 2 n, 2 k)`` of complex matrices ``(..., n, k)``.

    ``[[Re, -Im], [Im, Re]]``: rows are (re/im of the output, n); columns (re/im of the
    input, k), or (k, re/im) with ``interleaved_columns``. The product with the stacked
    real and imaginary parts of a complex vector gives those of the complex product.
    """
    n, k = matrix.shape[-2:]
    lead = matrix.shape[:-2]
    re = matrix.real
    im = matrix.imag
    if interleaved_columns:
        out = np.empty(lead + (2, n, k, 2), dtype=np.float32)
        out[..., 0, :, :, 0] = re
        out[..., 0, :, :, 1] = -im
        out[..., 1, :, :, 0] = im
        out[..., 1, :, :, 1] = re
    else:
        out = np.empty(lead + (2, n, 2, k), dtype=np.float32)
        out[..., 0, :, 0, :] = re
        out[..., 0, :, 1, :] = -im
        out[..., 1, :, 0, :] = im
        out[..., 1, :, 1, :] = re
    return out.reshape(lead + (2 * n, 2 * k))


def _beam_noise_power(powers: np.ndarray, n_alias: int) -> np.ndarray:
    """(range,) noise power of one beam hypothesis, from the median of ``powers``.

    Under noise alone each of the ``n_alias`` hypotheses of a beam is exponential with
    mean ``N sigma^2`` (``N`` channels with unit-modulus weights) and, the TDM alias
    phases forming a DFT over the chirp slots (``T_loop = n_slots T_chirp``), they are
    independent, so the per-beam maximum has CDF ``(1 - e^(-y / N sigma^2))^L`` and
    median ``N sigma^2 (-log(1 - 2^(-1/L)))``. The median over Doppler (the zero bin,
    emptied by the clutter removal, left out) and beams is robust to the few cells
    that movers fill; equivalent to ``N`` times :func:`_channel_noise_power` for white
    noise (tested) and cheaper, the beam powers being computed anyway.
    """
    n_doppler, n_range, n_beams = powers.shape
    centre = n_doppler // 2
    if n_doppler > 1:  # one transposed copy without the zero-velocity row
        samples = np.empty((n_range, n_doppler - 1, n_beams), dtype=powers.dtype)
        samples[:, :centre] = powers[:centre].transpose(1, 0, 2)
        samples[:, centre:] = powers[centre + 1 :].transpose(1, 0, 2)
    else:
        samples = powers.transpose(1, 0, 2).copy()
    median = row_medians(samples.reshape(n_range, -1), overwrite=True).astype(float)
    return median / float(-np.log(-np.expm1(np.log(0.5) / n_alias)))


def _channel_noise_power(spectrum: np.ndarray) -> np.ndarray:
    """(range,) noise power per channel and cell: median over Doppler and channels.

    Moving targets fill a few Doppler cells; the median over the Doppler bins (the
    zero-velocity bin left out: static-clutter removal empties it) and channels of
    ``|X|^2`` is ``ln 2`` times the mean of complex Gaussian noise.
    """
    n_doppler, n_range = spectrum.shape[0], spectrum.shape[-1]
    rows = np.delete(np.arange(n_doppler), n_doppler // 2) if n_doppler > 1 else [0]
    power = spectrum.real**2 + spectrum.imag**2
    power = np.ascontiguousarray(power[rows].reshape(-1, n_range).T)  # rows: fast median
    return np.median(power, axis=1, overwrite_input=True).astype(float) / math.log(2.0)


def _tdm_correction(velocity_mps: float | np.ndarray, config: RadarConfig) -> np.ndarray:
    """(..., n_tx) factors removing the Doppler phase each TX's chirp slot accumulates,
    for one velocity or an array of them."""
    delays_s = tx_slot_delays_s(config, len(config.tx_order))
    velocity = np.asarray(velocity_mps, float)[..., None]
    phase = 4.0 * np.pi * velocity * delays_s / config.wavelength_m
    return np.exp(-1j * phase)
