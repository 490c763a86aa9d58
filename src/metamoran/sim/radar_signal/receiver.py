"""The receiver chain of the simulated cascade: per-channel mismatch, the IF filter,
thermal noise and int16 quantisation.

What TI's calibration removes (:class:`ChannelMismatch`), the anti-alias / decimation
filter that bounds the maximum range (:func:`if_filter_gain`), circular complex Gaussian
noise kT0 F fs in independent per-frame streams (``_add_noise``) and the ADC words
(:func:`quantize_int16`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...radar.config import IF_PASSBAND_FRACTION


@dataclass(frozen=True)
class ChannelMismatch:
    """Per-channel receive-chain errors of the cascade (rows TX-id, columns RX).

    Parameters
    ----------
    gain : ndarray of complex, shape (n_tx, n_rx)
        Complex amplitude factor (gain and phase) of each virtual channel.
    delay_s : ndarray, shape (n_tx, n_rx)
        Extra delay of each channel's path (LO/IF routing), which shifts its beat
        frequency by S * delay - the "frequency mismatch" TI's calibration measures as a
        range-bin offset.
    """

    gain: np.ndarray
    delay_s: np.ndarray


def random_channel_mismatch(
    rng: np.random.Generator,
    *,
    n_tx: int = 12,
    n_rx: int = 16,
    gain_std_db: float = 1.0,
    delay_std_s: float = 50e-12,
) -> ChannelMismatch:
    """Draw a plausible cascade mismatch: log-normal gain, uniform phase, small delays.

    Phases are uniform over 2 pi: the four AWR2243 share one LO distributed over board
    traces, so inter-chip phases are arbitrary until calibrated (TI cascade user guide).
    ``delay_std_s`` of 50 ps is ~1.5 cm of trace; gains vary ~1 dB between channels.
    """
    gain_db = rng.normal(0.0, gain_std_db, (n_tx, n_rx))
    phase = rng.uniform(0.0, 2.0 * np.pi, (n_tx, n_rx))
    gain = 10.0 ** (gain_db / 20.0) * np.exp(1j * phase)
    return ChannelMismatch(gain=gain, delay_s=rng.normal(0.0, delay_std_s, (n_tx, n_rx)))


def quantize_int16(cube: np.ndarray) -> np.ndarray:
    """Round I and Q to integers and clip to the int16 range, as the 16-bit ADC words.

    Returns complex64 holding the integer values the files store: the same numbers as
    :func:`metamoran.io.mmwcas.quantize_to_int16` (the writer's own rounding, half to
    even, clipping at full scale) gives as int16 (I, Q) pairs, converted back.

    Notes
    -----
    Works in place on a float32 view of a complex64 copy instead of going through
    float64 and int16 pairs: rounding a float32 value to the nearest integer (half to
    even) gives an integer a float32 holds exactly, and the clip bounds are exact in
    float32, so the values are identical (``tests/test_eval_simulation.py``); adding
    +0.0 turns the -0.0 that ``rint`` leaves for small negative values into +0.0, as
    the int16 round trip does. NaN or infinite samples raise ``ValueError`` as there.
    """
    out = np.array(cube, dtype=np.complex64, copy=True)
    _quantize_int16_in_place(out)
    return out


def _quantize_int16_in_place(cube: np.ndarray) -> None:
    """:func:`quantize_int16` of a complex64 ``cube``, written into it.

    For the simulator's own cube (:func:`simulate_frames`), which nothing else holds:
    the same values without a second cube-sized array (a 4-frame ``range-320m`` cube is
    100 MB, and allocating and first touching it costs as much as the rounding).
    """
    if cube.dtype != np.complex64:
        raise ValueError(f"cube must be complex64, got {cube.dtype}")
    parts = cube.view(np.float32)
    # min and max propagate NaN and hold any infinity: the np.all(np.isfinite(parts))
    # test, without its cube-sized boolean temporary
    if parts.size and not (np.isfinite(parts.min()) and np.isfinite(parts.max())):
        raise ValueError("samples must be finite to quantize them")
    np.rint(parts, out=parts)
    np.clip(parts, np.iinfo(np.int16).min, np.iinfo(np.int16).max, out=parts)
    parts += np.float32(0.0)



IF_STOPBAND_ATTENUATION_DB = 60.0
"""Attenuation of the AWR2243 decimation filter's stop band (beat frequencies >= fs),
datasheet-class value; without it a complex-sampled cube would alias targets beyond
the maximum range to low bins with full strength."""


def if_filter_gain(beat_freq_hz: np.ndarray, *, sample_rate_hz: float) -> np.ndarray:
    """Amplitude response of the receiver's IF chain at ``beat_freq_hz``.

    1 up to 0.9 fs, a raised-cosine (in dB) transition to -60 dB at fs, -60 dB beyond
    (and for negative beat frequencies, i.e. the image band). Models the anti-alias /
    decimation filter that defines the radar's maximum range. The formula is evaluated
    only outside the passband, where it differs from 1 (the moving synthesis asks for
    millions of beat frequencies, nearly all inside it).
    """
    gain = _if_filter_gain_outside_passband(beat_freq_hz, sample_rate_hz=sample_rate_hz)
    if gain is None:
        return np.ones(np.shape(beat_freq_hz))[()]
    return gain


def _if_filter_gain_outside_passband(beat_freq_hz: np.ndarray, *,
                                     sample_rate_hz: float) -> np.ndarray | None:
    """:func:`if_filter_gain`, or None when every beat frequency is inside the passband
    (the gain is then exactly 1 everywhere: a caller multiplying by it can skip the
    product, which leaves every value unchanged)."""
    f = np.asarray(beat_freq_hz, float) / sample_rate_hz
    edge = IF_PASSBAND_FRACTION
    outside = (f >= edge) | (f < 0)  # inside the passband the formula below is exactly 1
    if not outside.any():
        return None
    gain = np.ones(f.shape)
    f = f[outside]
    transition = np.clip((f - edge) / (1.0 - edge), 0.0, 1.0)
    attenuation_db = IF_STOPBAND_ATTENUATION_DB * 0.5 * (1.0 - np.cos(np.pi * transition))
    attenuation_db = np.where(f < 0, IF_STOPBAND_ATTENUATION_DB, attenuation_db)
    gain[outside] = 10.0 ** (-attenuation_db / 20.0)
    return gain[()]



def _add_noise(
    cube: np.ndarray, rng: np.random.Generator, std_counts: float, *,
    frames: tuple[int, ...] | None = None, n_frames: int | None = None,
) -> None:
    """Add circular complex Gaussian noise with E|n|^2 = std_counts^2, in place.

    ``cube`` holds frames ``frames`` (default: all) of an ``n_frames``-frame capture.
    Each frame of the capture has its own stream: frame f draws from the f-th of
    ``n_frames`` generators spawned from ``rng`` (:meth:`numpy.random.Generator.spawn`,
    independent streams of one SeedSequence), in blocks of 2^22 samples over its
    flattened frame (block (size, 2): I then Q of each sample in turn, float32
    standard normals times std / sqrt(2)). Only the kept frames are drawn, and a kept
    frame gets the same noise whichever other frames are kept.

    Notes
    -----
    Equivalent to ``flat += noise[:, 0] + 1j * noise[:, 1]`` per block (the literal
    form), but the (size, 2) block is added to the float32 view of the samples:
    complex addition is component-wise, so the sums are the same float32 values,
    without building a complex temporary.
    """
    frames = tuple(range(cube.shape[0])) if frames is None else tuple(frames)
    n_frames = len(frames) if n_frames is None else int(n_frames)
    if any(not 0 <= f < n_frames for f in frames):
        raise ValueError(f"frames must lie in 0..{n_frames - 1}, got {frames}")
    rail = np.float32(std_counts / np.sqrt(2.0))
    frame_size = cube[0].size
    parts = cube.reshape(len(frames), frame_size).view(np.float32).reshape(
        len(frames), frame_size, 2)
    streams = rng.spawn(n_frames)
    block = 1 << 22
    for position, frame in enumerate(frames):
        stream = streams[frame]
        for start in range(0, frame_size, block):
            size = min(block, frame_size - start)
            noise = stream.standard_normal((size, 2), dtype=np.float32)
            noise *= rail
            parts[position, start:start + size] += noise

