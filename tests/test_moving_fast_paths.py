"""The fast paths of ``metamoran.fusion.moving`` against the implementation they replaced.

Session 3 (issue 6) rewrote the moving-object detector's map stage (real-form GEMMs into
cache-resident buffers), its spectrum (in place, FFT order along Doppler), its noise
median and its Doppler-integrated sum, and cached the integrated threshold. The
previous code is copied here as the reference (``_previous_*``); every fast step is
compared with it, and ``detect_moving`` as a whole with the previous pipeline on
simulated captures with and without moving targets.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import metamoran.fusion.moving as mv
from metamoran.fusion.moving import beams as mv_beams
from metamoran.fusion.moving import detect as mv_detect
from metamoran.fusion.moving import integrated as mv_integrated
from metamoran.fusion.moving import spectrum as mv_spectrum
from metamoran.radar.array import mmwcas_array
from metamoran.radar.cfar import _max_exponential_sum_threshold, max_exponential_sum_threshold
from metamoran.radar.config import PRESETS
from metamoran.radar.processing import doppler_fft, range_fft, remove_static_clutter

ARRAY = mmwcas_array()


def _previous_beam_powers(spectrum, config, array, *, elevated_rows=True, cells_per_block=128):
    """``_beam_powers`` before session 3 (complex GEMMs, fftshifted spectrum), verbatim."""
    tx_rows, positions, n_fft = mv_beams._azimuth_positions(array, elevated_rows=elevated_rows)
    n_doppler, _, n_rx, n_range = spectrum.shape
    n_tx = len(tx_rows)
    beams = np.arange(n_fft)
    steering = np.exp(
        -2j * np.pi * positions[tx_rows][:, :, None] * beams / n_fft
    ).astype(np.complex64)  # (tx, rx, beam)
    n_slots = len(config.tx_order)
    aliases = range(-(n_slots // 2), n_slots - n_slots // 2)
    alias_phase = np.stack(
        [mv_beams._tdm_correction(2 * m * config.max_velocity_mps, config)[tx_rows]
         for m in aliases]
    ).astype(np.complex64)  # (alias, tx)
    measured_mps = (np.arange(n_doppler) - n_doppler // 2) * config.velocity_resolution_mps
    base = np.stack([mv_beams._tdm_correction(v, config)[tx_rows] for v in measured_mps]).astype(
        np.complex64
    )  # (doppler, tx)
    corrected = spectrum[:, tx_rows] * base[:, :, None, None]  # (doppler, tx, rx, range)
    channels = np.ascontiguousarray(corrected.transpose(1, 0, 3, 2)).reshape(n_tx, -1, n_rx)
    n_cells = channels.shape[1]
    out = np.empty((n_cells, n_fft), dtype=np.float32)
    for start in range(0, n_cells, cells_per_block):
        stop = min(start + cells_per_block, n_cells)
        per_tx = np.matmul(channels[:, start:stop], steering)  # (tx, cells, beam)
        hypotheses = (alias_phase @ per_tx.reshape(n_tx, -1)).view(np.float32)
        np.multiply(hypotheses, hypotheses, out=hypotheses)
        power = hypotheses[:, ::2]
        power += hypotheses[:, 1::2]
        out[start:stop] = power.max(axis=0).reshape(stop - start, n_fft)
    return out.reshape(n_doppler, n_range, n_fft)


def _previous_spectrum(cube, *, range_window="boxcar", doppler_window="boxcar"):
    """The previous spectrum chain (fftshifted along Doppler)."""
    return doppler_fft(
        remove_static_clutter(range_fft(cube, window=range_window), axis=0),
        window=doppler_window,
        axis=0,
    )


def _previous_beam_noise_power(powers, n_alias):
    n_doppler, n_range, _ = powers.shape
    rows = np.delete(np.arange(n_doppler), n_doppler // 2) if n_doppler > 1 else [0]
    samples = np.ascontiguousarray(powers[rows].transpose(1, 0, 2)).reshape(n_range, -1)
    median = np.median(samples, axis=1, overwrite_input=True).astype(float)
    return median / float(-np.log(-np.expm1(np.log(0.5) / n_alias)))


def _noise_cube(config, rng, *, static_amplitude=0.0):
    shape = (config.n_loops, ARRAY.n_tx, ARRAY.n_rx, config.n_samples)
    cube = rng.standard_normal(shape) + 1j * rng.standard_normal(shape)
    if static_amplitude:  # a strong static reflector: clutter removal has work to do
        cube += static_amplitude * np.exp(2j * np.pi * 0.13 * np.arange(config.n_samples))
    return cube.astype(np.complex64)


@pytest.mark.parametrize("windows", [("boxcar", "boxcar"), ("hann", "hann"), (None, "hann")])
def test_spectrum_equals_the_previous_chain_to_the_bit(windows):
    config = PRESETS["range-320m"].with_(n_loops=16, n_samples=128)
    cube = _noise_cube(config, np.random.default_rng(1), static_amplitude=30.0)
    before = cube.copy()
    range_window, doppler_window = windows
    fast = mv_spectrum._moving_spectrum(cube, range_window=range_window,
                                        doppler_window=doppler_window)
    previous = _previous_spectrum(cube, range_window=range_window, doppler_window=doppler_window)
    assert np.array_equal(np.fft.fftshift(fast, axes=0), previous)
    assert np.array_equal(cube, before)  # the caller's frame is not touched
    for doppler_bin in (0, 7, 8, 15):
        assert np.array_equal(mv_spectrum._doppler_row(fast, doppler_bin), previous[doppler_bin])


def _relative_gap(fast, reference):
    """Largest |fast - reference| over the reference's own scale (its largest value)."""
    return float(np.max(np.abs(fast.astype(float) - reference)) / reference.max())


@pytest.mark.parametrize("elevated_rows", [True, False])
@pytest.mark.parametrize("n_samples", [128, 100])  # 100: a last range chunk of 4 bins
def test_beam_powers_equal_the_previous_implementation(elevated_rows, n_samples):
    config = PRESETS["range-320m"].with_(n_loops=16, n_samples=n_samples)
    rng = np.random.default_rng(2)
    cube = _noise_cube(config, rng)
    # a strong mover aliased twice (2 + 5/16 turns per loop: aliasing integer 2), on a
    # Doppler and a range bin so that it fills one cell: that cell tests the alias
    # phases, every other cell is noise
    n = np.arange(config.n_loops)[:, None, None, None]
    slot = (11 - np.arange(ARRAY.n_tx))[None, :, None, None]
    turns = (2 + 5 / 16) * (n + slot / 12) + 0.21 * np.arange(ARRAY.n_rx)[None, None, :, None]
    cube += (3.0 * np.exp(2j * np.pi * (turns + 20 / n_samples * np.arange(n_samples)))).astype(
        np.complex64
    )
    spectrum = _previous_spectrum(cube)
    previous = _previous_beam_powers(spectrum, config, ARRAY, elevated_rows=elevated_rows)
    fast = mv_beams._beam_powers(spectrum, config, ARRAY, elevated_rows=elevated_rows,
                                 range_chunk=32)
    unshifted = mv_beams._beam_powers(
        np.fft.ifftshift(spectrum, axes=0), config, ARRAY, elevated_rows=elevated_rows,
        fft_order=True,
    )
    assert fast.shape == previous.shape and fast.dtype == np.float32
    # float32 rounding of sums of 192 terms: ~1e-7 of the largest term
    assert _relative_gap(fast, previous) < 2e-6
    assert _relative_gap(unshifted, previous) < 2e-6
    mover = np.unravel_index(np.argmax(previous), previous.shape)[:2]
    assert mover == (8 + 5, 20)  # zero velocity at row 8; 5 bins up, range bin 20
    # and cell by cell in the noise, whose powers are ~1e-6 of the mover's
    noise = np.ones(previous.shape, bool)
    noise[mover] = False
    assert np.max(np.abs(fast - previous)[noise]) < 1e-4 * previous[noise].mean()


def test_beam_noise_power_equals_the_previous_one():
    powers = np.random.default_rng(5).exponential(size=(16, 40, 128)).astype(np.float32)
    assert np.array_equal(mv_beams._beam_noise_power(powers.copy(), 12),
                          _previous_beam_noise_power(powers.copy(), 12))


def test_open_row_sum_equals_the_masked_sum_to_the_bit():
    powers = np.random.default_rng(6).exponential(size=(16, 40, 128)).astype(np.float32)
    for open_rows in (np.arange(16) != 8, np.arange(16) % 3 == 1, np.zeros(16, bool)):
        expected = (powers * open_rows[:, None, None]).sum(axis=0)
        assert np.array_equal(mv_integrated._open_row_sum(powers, open_rows), expected)


def test_cached_threshold_equals_the_computation():
    args = (1e-7, 63, 12, 0.005)
    fresh = _max_exponential_sum_threshold.__wrapped__(*args)
    assert max_exponential_sum_threshold(1e-7, n_integrated=63, n_max=12) == fresh
    assert max_exponential_sum_threshold(1e-7, n_integrated=63, n_max=12) == fresh


# --- the whole detector against the previous pipeline, on simulated captures ------------


def _previous_pipeline(monkeypatch):
    """Swap every session-3 fast path of ``moving`` for the previous implementation
    (in the modules that look them up: ``detect`` and ``integrated``)."""
    monkeypatch.setattr(
        mv_detect, "_moving_spectrum",
        lambda cube, *, range_window, doppler_window: np.fft.ifftshift(
            _previous_spectrum(cube, range_window=range_window, doppler_window=doppler_window),
            axes=0,
        ),
    )
    monkeypatch.setattr(
        mv_detect, "_beam_powers",
        lambda spectrum, config, array, *, fft_order=False, **_: _previous_beam_powers(
            np.fft.fftshift(spectrum, axes=0) if fft_order else spectrum, config, array
        ),
    )
    monkeypatch.setattr(mv_detect, "_beam_noise_power", _previous_beam_noise_power)
    monkeypatch.setattr(
        mv_integrated, "_open_row_sum",
        lambda powers, open_rows: (powers * open_rows[:, None, None]).sum(axis=0),
    )


def _assert_same_detections(fast, previous):
    assert len(fast) == len(previous)
    for a, b in zip(fast, previous, strict=True):
        assert a.doppler_integrated == b.doppler_integrated
        # sub-bin Doppler from the map (parabolic): same bin and aliasing integer
        assert a.velocity_mps == pytest.approx(b.velocity_mps, abs=1e-6)
        assert a.range_m == pytest.approx(b.range_m, abs=1e-4)
        assert a.azimuth_rad == pytest.approx(b.azimuth_rad, abs=1e-5)
        assert a.elevation_rad == pytest.approx(b.elevation_rad, abs=1e-4)
        assert a.snr_db == pytest.approx(b.snr_db, abs=1e-3)


@pytest.mark.slow
@pytest.mark.parametrize(
    "spec, expect_detections",
    [
        ({"scenario": "long-range-moving", "seed": 2, "index": 1}, True),  # person, 400 samples
        ({"scenario": "long-range-moving", "seed": 3, "index": 0}, True),  # car
        ({"scenario": "depth-los", "seed": 2, "index": 1}, False),
    ],
)
def test_detect_moving_equals_the_previous_pipeline(spec, expect_detections, monkeypatch):
    from metamoran.eval.scene import simulated_scene_capture

    capture = simulated_scene_capture(spec)
    cube = capture.radar_cube()
    fast = mv.detect_moving(cube, capture.config, capture.array)
    fast_map, velocity_mps, range_m = mv.detection_map(cube, capture.config, capture.array)
    with monkeypatch.context() as patch:
        _previous_pipeline(patch)
        previous = mv.detect_moving(cube, capture.config, capture.array)
        previous_map, _, _ = mv.detection_map(cube, capture.config, capture.array)
    assert (len(previous) > 0) == expect_detections
    _assert_same_detections(fast, previous)
    config = capture.config
    assert fast_map.shape == previous_map.shape == (config.n_loops, config.n_samples)
    assert _relative_gap(fast_map, previous_map) < 2e-6
    assert math.isclose(float(np.median(fast_map)), float(np.median(previous_map)), rel_tol=1e-4)
