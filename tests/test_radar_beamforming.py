"""Steering vectors, the FFT/Bartlett/Capon beamformers and range-azimuth maps."""

import numpy as np
import pytest

from fixtures.point_targets import PointTarget, point_target_cube
from metamoran.constants import SPEED_OF_LIGHT_M_PER_S
from metamoran.radar.array import MMWCAS_ELEMENT_SPACING_M, mmwcas_array
from metamoran.radar.beamforming import (
    REGISTRY,
    BartlettBeamformer,
    CaponBeamformer,
    FFTBeamformer,
    make_beamformer,
    steering_vectors,
)
from metamoran.radar.beamforming.fft import ula_sine_axis
from metamoran.radar.config import PRESETS
from metamoran.radar.processing import range_azimuth_map

CONFIG = PRESETS["ti-default"]
ARRAY = mmwcas_array()
ULA = ARRAY.azimuth_ula()


def _snapshots(vectors_per_snapshot):
    """(S, C) on the ULA channels -> (S, n_tx, n_rx, 1) snapshots."""
    x = np.zeros((len(vectors_per_snapshot), ARRAY.n_tx, ARRAY.n_rx, 1), np.complex64)
    x[:, ULA[0], ULA[1], 0] = vectors_per_snapshot
    return x


def test_steering_matches_exact_far_path_phase():
    azimuth_rad, elevation_rad, range_m = np.deg2rad(-23.0), np.deg2rad(6.0), 3e4
    u = np.array([np.cos(elevation_rad) * np.sin(azimuth_rad),
                  np.cos(elevation_rad) * np.cos(azimuth_rad), np.sin(elevation_rad)])
    point = range_m * u
    tau = (np.linalg.norm(point - ARRAY.tx_positions_m[:, None], axis=-1)
           + np.linalg.norm(point - ARRAY.rx_positions_m[None], axis=-1)).ravel()
    tau /= SPEED_OF_LIGHT_M_PER_S
    exact = np.exp(2j * np.pi * SPEED_OF_LIGHT_M_PER_S / CONFIG.wavelength_m * tau)
    a = steering_vectors(ARRAY, CONFIG, azimuth_rad, elevation_rad)
    assert a.shape == (192,)
    residual = np.angle(exact * a.conj() * (exact[0] * a[0].conj()).conj())
    assert np.max(np.abs(residual)) < 0.01  # rad; the far-field error at 30 km


def test_fft_bins_use_true_spacing_over_wavelength():
    # lambda/2 at 76.8 GHz is not lambda/2 at the 78.7 GHz carrier: bins differ.
    sine = ula_sine_axis(256, MMWCAS_ELEMENT_SPACING_M, CONFIG.wavelength_m)
    naive = (np.arange(256) - 128) / 256 * 2.0
    assert np.max(np.abs(sine - naive)) > 0.02
    azimuth_rad = np.deg2rad(37.0)
    a = steering_vectors(ARRAY, CONFIG, azimuth_rad, channels=ULA)
    power, grid = FFTBeamformer(n_fft=4096).azimuth_power(_snapshots([a]), CONFIG, ARRAY)
    assert np.all(np.diff(grid) > 0)
    assert abs(grid[np.argmax(power[0])] - azimuth_rad) < np.deg2rad(0.05)
    assert power[0].max() == pytest.approx(1.0, rel=1e-3)


def test_fft_equals_bartlett_on_the_fft_grid():
    rng = np.random.default_rng(1)
    x = (rng.standard_normal((4, ARRAY.n_tx, ARRAY.n_rx, 3))
         + 1j * rng.standard_normal((4, ARRAY.n_tx, ARRAY.n_rx, 3))).astype(np.complex64)
    fft_power, grid = FFTBeamformer(n_fft=256).azimuth_power(x, CONFIG, ARRAY)
    bartlett_power, _ = BartlettBeamformer(azimuth_rad=grid).azimuth_power(x, CONFIG, ARRAY)
    np.testing.assert_allclose(fft_power, bartlett_power, rtol=2e-3)


def test_capon_resolves_what_bartlett_cannot():
    # Two incoherent unit sources 0.9 deg apart (below the 1.3 deg Rayleigh limit).
    rng = np.random.default_rng(2)
    az = np.deg2rad([4.0, 4.9])
    a = steering_vectors(ARRAY, CONFIG, az, channels=ULA)  # (2, 86)
    n_snap = 400
    amplitudes = np.exp(2j * np.pi * rng.random((n_snap, 2)))
    noise = 0.05 * (rng.standard_normal((n_snap, 86)) + 1j * rng.standard_normal((n_snap, 86)))
    x = _snapshots(amplitudes @ a + noise)
    grid = np.deg2rad(np.arange(0.0, 9.0, 0.02))

    def n_peaks(power):
        p = power[0]
        inner = (p[1:-1] > p[:-2]) & (p[1:-1] > p[2:]) & (p[1:-1] > 0.3 * p.max())
        return int(inner.sum()), grid[1:-1][inner]

    bartlett, _ = BartlettBeamformer(azimuth_rad=grid).azimuth_power(x, CONFIG, ARRAY)
    capon, _ = CaponBeamformer(azimuth_rad=grid, loading=1e-3).azimuth_power(x, CONFIG, ARRAY)
    assert n_peaks(bartlett)[0] == 1
    count, where = n_peaks(capon)
    assert count == 2
    np.testing.assert_allclose(where, az, atol=np.deg2rad(0.1))
    # Same power scale: each source has unit power.
    assert capon[0].max() == pytest.approx(1.0, rel=0.25)


def test_registry_and_errors():
    assert set(REGISTRY) == {"fft", "bartlett", "capon"}
    assert isinstance(make_beamformer("capon", loading=0.1), CaponBeamformer)
    with pytest.raises(ValueError, match="unknown beamformer"):
        make_beamformer("music")
    with pytest.raises(ValueError, match="snapshots"):
        FFTBeamformer().azimuth_power(np.zeros((1, 3, 16, 1), np.complex64), CONFIG, ARRAY)


def _target(range_m, azimuth_deg, amplitude=1.0):
    az = np.deg2rad(azimuth_deg)
    return PointTarget((range_m * np.sin(az), range_m * np.cos(az), 0.0), 0.0, amplitude)


@pytest.fixture(scope="module")
def two_close_targets_cube():
    config = CONFIG.with_(n_loops=4)
    targets = [_target(9.0, -10.0), _target(9.0, -8.0)]
    rng = np.random.default_rng(3)
    return config, point_target_cube(config, ARRAY, targets, noise_std=0.5, rng=rng)


@pytest.mark.parametrize("method", ["fft", "bartlett", "capon"])
def test_range_azimuth_map_resolves_two_targets_2deg_apart(method, two_close_targets_cube):
    config, cube = two_close_targets_cube
    grid = np.deg2rad(np.arange(-20.0, 2.0, 0.05))
    options = {"n_fft": 2048} if method == "fft" else {"azimuth_rad": grid}
    power, range_m, azimuth_rad = range_azimuth_map(
        cube, config, ARRAY, method=method, beamformer_options=options
    )
    assert power.shape == (range_m.size, azimuth_rad.size)
    k = int(np.argmax(power.max(axis=1)))
    assert abs(range_m[k] - 9.0) <= config.range_resolution_m
    cut = power[k]
    window = (azimuth_rad > np.deg2rad(-12)) & (azimuth_rad < np.deg2rad(-6))
    az, p = azimuth_rad[window], cut[window]
    inner = (p[1:-1] > p[:-2]) & (p[1:-1] >= p[2:]) & (p[1:-1] > 0.25 * p.max())
    peaks = az[1:-1][inner]
    assert peaks.size == 2
    np.testing.assert_allclose(np.rad2deg(peaks), [-10.0, -8.0], atol=0.3)
    between = p[(az > peaks[0]) & (az < peaks[1])].min()
    # A dip of more than 1.5 dB; Capon gets less (~1 dB) because the two static
    # sources are coherent (identical snapshots), its documented weak case.
    assert between < (0.85 if method == "capon" else 0.7) * p[1:-1][inner].min()
