"""Radar channel calibration: TI's estimator on real TI files, synthetic mismatch, JSON."""

from __future__ import annotations

import json

import numpy as np
import pytest
import scipy.io

from metamoran.constants import SPEED_OF_LIGHT_M_PER_S
from metamoran.errors import InputError
from metamoran.io.radar_calibration import read_radar_calibration, write_radar_calibration
from metamoran.radar.array import mmwcas_array
from metamoran.radar.calibration import (
    apply_calibration,
    calibration_correction,
    calibration_from_ti_mat,
    estimate_calibration,
    ti_hann_window,
    ti_search_window,
)
from metamoran.radar.config import PRESETS

TI_FILES = {
    # file name: (loops averaged in TI's capture, as the integer grid of Rx_fft shows)
    "ti_calibrateResults_high.mat": 64,
    "ti_txbf_calibrateResults_high.mat": 128,
}


def _load_ti(shared_data_dir, name):
    path = shared_data_dir / "ti-cascade-calibration" / name
    mat = scipy.io.loadmat(path, squeeze_me=True, struct_as_record=False)
    return path, mat["calibResult"], mat["params"]


# --- real TI files -------------------------------------------------------------------------


@pytest.mark.parametrize("name", sorted(TI_FILES))
def test_ti_mat_recomputed_peaks_match_ti(shared_data_dir, name):
    path, result, params = _load_ti(shared_data_dir, name)
    calibration = calibration_from_ti_mat(path)
    np.testing.assert_array_equal(calibration.range_bin, result.RangeMat.astype(int) - 1)
    relative = np.abs(calibration.peak_value - result.PeakValMat) / np.abs(result.PeakValMat)
    assert relative.max() < 1e-6
    assert calibration.slope_hz_per_s == pytest.approx(params.Slope_MHzperus * 1e12)
    assert calibration.sample_rate_hz == 8e6
    assert calibration.reference == (11, 0)  # TxToEnable(1) = TX12, RX1
    assert calibration.n_samples == 256


def test_ti_txbf_search_window_at_8msps(shared_data_dir):
    # The TxBF file stores no sample rate: at TI's default 8 Msps the window is 82..190
    # (1-based), which reproduces RangeMat; a wrong rate with a window that misses the
    # reflector does not.
    path, result, params = _load_ti(shared_data_dir, "ti_txbf_calibrateResults_high.mat")
    assert not hasattr(params, "Sampling_Rate_sps")
    first, last = ti_search_window(
        n_samples=256, slope_hz_per_s=params.Slope_MHzperus * 1e12, sample_rate_hz=8e6
    )
    assert (first + 1, last + 1) == (82, 190)
    far = calibration_from_ti_mat(path, sample_rate_hz=3e6)
    assert not np.array_equal(far.range_bin, result.RangeMat.astype(int) - 1)


def test_ti_mat_conflicting_sample_rate_is_an_input_error(shared_data_dir):
    path, _, _ = _load_ti(shared_data_dir, "ti_calibrateResults_high.mat")
    with pytest.raises(InputError, match="Sampling_Rate_sps"):
        calibration_from_ti_mat(path, sample_rate_hz=10e6)


@pytest.mark.parametrize("name", sorted(TI_FILES))
def test_estimate_on_adc_recovered_from_ti_spectrum(shared_data_dir, name):
    # Undo TI's window and FFT: the chirp averages come out on a grid of 1 / n_loops
    # (int16 ADC words averaged over the loops), which pins down TI's window. Running the
    # estimator on those samples must give TI's RangeMat and PeakValMat.
    path, result, params = _load_ti(shared_data_dir, name)
    spectrum = result.Rx_fft  # (5N, 16 rx, 12 tx)
    n_samples = spectrum.shape[0] // 5
    windowed = np.fft.ifft(spectrum, axis=0)
    assert np.abs(windowed[n_samples:]).max() < 1e-9 * np.abs(windowed).max()
    mean_chirp = windowed[:n_samples] / ti_hann_window(n_samples)[:, None, None]
    on_grid = mean_chirp * TI_FILES[name]
    assert np.abs(on_grid - np.round(on_grid.real) - 1j * np.round(on_grid.imag)).max() < 1e-6
    cube = np.transpose(mean_chirp, (2, 1, 0))[None]  # (1 loop, 12 tx, 16 rx, N)
    config = PRESETS["ti-default"].with_(
        slope_hz_per_s=params.Slope_MHzperus * 1e12, sample_rate_hz=8e6, n_loops=1
    )
    calibration = estimate_calibration(cube, config)
    np.testing.assert_array_equal(calibration.range_bin, result.RangeMat.astype(int) - 1)
    relative = np.abs(calibration.peak_value - result.PeakValMat) / np.abs(result.PeakValMat)
    assert relative.max() < 1e-6


# --- synthetic corner reflector with channel mismatch ------------------------------------------


@pytest.fixture(scope="module")
def mismatch():
    """Per-channel amplitude, phase and delay offsets (delay -> beat-frequency offset)."""
    rng = np.random.default_rng(7)
    return {
        "amplitude": rng.uniform(0.5, 1.5, (12, 16)),
        "phase_rad": rng.uniform(-np.pi, np.pi, (12, 16)),
        # delays giving -3..3 bins of the 5x padded FFT at the calibration settings
        "delay_bins": rng.uniform(-3.0, 3.0, (12, 16)),
    }


CAL_CONFIG = PRESETS["ti-default"].with_(n_loops=4)


def _reflector_cube(config, point_m, *, amplitude, phase_rad, delay_s, noise_rms, rng):
    """Closed-form IF of one point reflector (REFERENCE.md §1 IF model), exact paths.

    ``s = g exp(j 2 pi (f0 tau + S tau t - S tau^2 / 2))`` per virtual channel, with
    tau = (|p - tx| + |p - rx|) / c + the channel's delay offset and g its complex gain,
    plus circular white noise of ``noise_rms`` per sample.
    """
    array = mmwcas_array()
    path_m = (
        np.linalg.norm(point_m - array.tx_positions_m, axis=1)[:, None]
        + np.linalg.norm(point_m - array.rx_positions_m, axis=1)[None, :]
    )
    tau_s = (path_m / SPEED_OF_LIGHT_M_PER_S + delay_s)[..., None]
    t_s = np.arange(config.n_samples) / config.sample_rate_hz
    slope, f0 = config.slope_hz_per_s, config.adc_start_freq_hz
    gain = (amplitude * np.exp(1j * phase_rad))[..., None]
    chirp = gain * np.exp(2j * np.pi * (f0 * tau_s + slope * tau_s * t_s - 0.5 * slope * tau_s**2))
    shape = (config.n_loops, *chirp.shape)
    noise = noise_rms / np.sqrt(2) * (rng.standard_normal(shape) + 1j * rng.standard_normal(shape))
    return (chirp[None] + noise).astype(np.complex64)


def _delay_s(config, delay_bins, interp=5):
    return delay_bins * config.sample_rate_hz / (interp * config.n_samples * config.slope_hz_per_s)


def _mismatched(config, point_m, mismatch, rng, *, with_mismatch=True, noise_rms=0.01):
    if with_mismatch:
        return _reflector_cube(
            config, point_m, amplitude=mismatch["amplitude"], phase_rad=mismatch["phase_rad"],
            delay_s=_delay_s(CAL_CONFIG, mismatch["delay_bins"]), noise_rms=noise_rms, rng=rng,
        )
    return _reflector_cube(
        config, point_m, amplitude=mismatch["amplitude"], phase_rad=np.zeros((12, 16)),
        delay_s=0.0, noise_rms=noise_rms, rng=rng,
    )


def _spectrum(cube, interp=5):
    n = cube.shape[-1]
    return np.fft.fft(cube.mean(axis=0) * ti_hann_window(n), n=interp * n, axis=-1)


def test_estimate_recovers_injected_frequency_offsets(mismatch):
    rng = np.random.default_rng(1)
    cube = _mismatched(CAL_CONFIG, np.array([0.0, 5.0, 0.0]), mismatch, rng)
    calibration = estimate_calibration(cube, CAL_CONFIG)
    ref = calibration.reference
    assert ref == (11, 0)
    found = calibration.range_bin - calibration.range_bin[ref]
    injected = mismatch["delay_bins"] - mismatch["delay_bins"][ref]
    assert np.abs(found - injected).max() <= 1.0
    # 5 m at 79 MHz/us, 8 Msps, 1280 bins: bin 5 * 1280 * 2 S / (c fs) ~ 421
    assert abs(calibration.range_bin[ref] - 421) <= 4


@pytest.mark.parametrize("equalize_amplitude", [False, True])
def test_apply_removes_mismatch_on_calibration_frame(mismatch, equalize_amplitude):
    rng = np.random.default_rng(2)
    cube = _mismatched(CAL_CONFIG, np.array([0.0, 5.0, 0.0]), mismatch, rng)
    calibration = estimate_calibration(cube, CAL_CONFIG)
    corrected = apply_calibration(
        cube, calibration, CAL_CONFIG, equalize_amplitude=equalize_amplitude
    )
    assert corrected.dtype == np.complex64 and corrected.shape == cube.shape
    ref = calibration.reference
    spectrum = _spectrum(corrected)
    # every channel now peaks in the reference channel's bin ...
    peak_bins = np.abs(spectrum[..., 250:600]).argmax(axis=-1) + 250
    assert np.abs(peak_bins - calibration.range_bin[ref]).max() <= 1
    # ... with the reference's phase (< 1 degree) ...
    peaks = spectrum[..., calibration.range_bin[ref]]
    spread_deg = np.degrees(np.abs(np.angle(peaks * np.conj(peaks[ref]))))
    assert spread_deg.max() < 1.0
    raw_peaks = _spectrum(cube)[..., calibration.range_bin[ref]]
    assert np.degrees(np.abs(np.angle(raw_peaks * np.conj(raw_peaks[ref])))).max() > 90
    # ... so the coherent sum over the 192 channels reaches the sum of the magnitudes.
    coherent_gain = np.abs(peaks.sum()) / np.abs(peaks).sum()
    assert coherent_gain > 0.999
    assert np.abs(raw_peaks.sum()) / np.abs(raw_peaks).sum() < 0.3
    if equalize_amplitude:
        magnitude = np.abs(peaks) / np.abs(peaks[ref])
        assert np.abs(magnitude - 1).max() < 0.01
    else:
        np.testing.assert_allclose(np.abs(peaks), np.abs(_spectrum(cube)).max(-1), rtol=0.02)


def _beamformed_peak(cube, point_m, config):
    """Near-field matched beamformer toward ``point_m``, max over range bins."""
    array = mmwcas_array()
    path_m = (
        np.linalg.norm(point_m - array.tx_positions_m, axis=1)[:, None]
        + np.linalg.norm(point_m - array.rx_positions_m, axis=1)[None, :]
    )
    steering = np.exp(2j * np.pi * config.adc_start_freq_hz * path_m / SPEED_OF_LIGHT_M_PER_S)
    beam = np.einsum("trk,tr->k", _spectrum(cube), np.conj(steering))
    return np.abs(beam).max()


@pytest.mark.parametrize(
    "point_m", [[1.5628, 8.8633, 0.0], [-3.0, 18.0, 0.5]], ids=["9m-10deg", "18m-left-up"]
)
def test_calibration_restores_beamformed_gain_elsewhere(mismatch, point_m):
    # Calibrate on the 5 m reflector, then image another point with the same mismatch.
    # Gain relative to the mismatch-free array (same amplitudes); the residual loss is
    # TI's: the 5 m reflector's spherical-wave phase is absorbed into the calibration.
    rng = np.random.default_rng(3)
    point_m = np.asarray(point_m)
    calibration = estimate_calibration(
        _mismatched(CAL_CONFIG, np.array([0.0, 5.0, 0.0]), mismatch, rng), CAL_CONFIG
    )
    capture = _mismatched(CAL_CONFIG, point_m, mismatch, rng)
    ideal = _beamformed_peak(_mismatched(CAL_CONFIG, point_m, mismatch, rng,
                                         with_mismatch=False), point_m, CAL_CONFIG)
    raw = _beamformed_peak(capture, point_m, CAL_CONFIG)
    calibrated = _beamformed_peak(apply_calibration(capture, calibration, CAL_CONFIG),
                                  point_m, CAL_CONFIG)
    assert raw / ideal < 0.2
    assert calibrated / ideal > 0.93


def test_apply_matches_literal_ti_loop(mismatch):
    # Capture with another slope and sample rate than the calibration (same N): the
    # vectorised correction must equal TI's calibrationCascade/datapath.m loop.
    rng = np.random.default_rng(4)
    calibration = estimate_calibration(
        _mismatched(CAL_CONFIG, np.array([0.0, 5.0, 0.0]), mismatch, rng), CAL_CONFIG
    )
    capture_config = CAL_CONFIG.with_(slope_hz_per_s=60e12, sample_rate_hz=10e6, n_loops=3)
    cube = (rng.standard_normal((3, 12, 16, 256)) + 1j * rng.standard_normal((3, 12, 16, 256)))
    cube = cube.astype(np.complex64)
    for equalize in (False, True):
        fast = apply_calibration(cube, calibration, capture_config, equalize_amplitude=equalize)
        literal = _ti_datapath(cube, calibration, capture_config, phase_only=not equalize)
        np.testing.assert_allclose(fast, literal, rtol=0, atol=2e-5 * np.abs(cube).max())


def _ti_datapath(cube, calibration, config, *, phase_only):
    """TI's datapath.m, transcribed: loop over chirp slots, conj-transposed exp vector."""
    range_mat = calibration.range_bin + 1  # TI's 1-based RangeMat
    peak_mat = calibration.peak_value
    tx_ref = config.tx_order[0]
    n = config.n_samples
    out = np.empty_like(cube, dtype=np.complex128)
    for tx in config.tx_order:
        freq = ((range_mat[tx, :] - range_mat[tx_ref, 0]) * calibration.sample_rate_hz
                / config.sample_rate_hz * config.slope_hz_per_s / calibration.slope_hz_per_s)
        freq = 2 * np.pi * freq / (n * calibration.interp)
        correction = np.conj(np.exp(1j * np.outer(np.arange(n), freq))).T  # (16, n)
        phase = peak_mat[tx_ref, 0] / peak_mat[tx, :]
        if phase_only:
            phase = phase / np.abs(phase)
        out[:, tx] = cube[:, tx] * correction[None] * phase[None, :, None]
    return out


def test_frequency_correction_uses_calibration_sample_count(mismatch):
    # A 512-sample capture calibrated from a 256-sample calibration: the delay offsets are
    # the same, so each channel's beat frequency must line up with the reference's.
    rng = np.random.default_rng(5)
    big = {**mismatch, "delay_bins": mismatch["delay_bins"] * 4}  # -12..12 bins
    calibration = estimate_calibration(
        _mismatched(CAL_CONFIG, np.array([0.0, 5.0, 0.0]), big, rng), CAL_CONFIG
    )
    long_config = CAL_CONFIG.with_(n_samples=512, ramp_end_time_s=80e-6)
    capture = _mismatched(long_config, np.array([0.0, 5.0, 0.0]), big, rng)
    corrected = apply_calibration(capture, calibration, long_config)
    spectrum = np.abs(_spectrum(corrected))  # 2560 bins
    peak_bins = spectrum[..., 500:1200].argmax(axis=-1) + 500
    assert np.ptp(peak_bins) <= 3  # quantisation: 1 calibration bin = 2 bins here
    raw_bins = np.abs(_spectrum(capture))[..., 500:1200].argmax(axis=-1) + 500
    assert np.ptp(raw_bins) >= 30


# --- argument and input errors --------------------------------------------------------------------


def test_bad_cube_and_window_arguments():
    calibration_config = CAL_CONFIG
    with pytest.raises(InputError, match="radar cube shape"):
        estimate_calibration(np.zeros((4, 12, 15, 256), np.complex64), calibration_config)
    with pytest.raises(InputError, match="samples per chirp"):
        estimate_calibration(np.zeros((4, 12, 16, 128), np.complex64), calibration_config)
    with pytest.raises(InputError, match="target_range_m"):
        ti_search_window(n_samples=256, slope_hz_per_s=79e12, sample_rate_hz=8e6,
                         target_range_m=1.0)
    with pytest.raises(InputError, match="search window end"):  # max range ~15 m
        ti_search_window(n_samples=256, slope_hz_per_s=79e12, sample_rate_hz=8e6,
                         target_range_m=14.0)


def _small_ti_mat(path, **params):
    """A calibrateResults-like .mat: a flat 5 x 256-bin Rx_fft and TI's params."""
    scipy.io.savemat(path, {"calibResult": {"Rx_fft": np.ones((5 * 256, 16, 12), complex)},
                            "params": {"Slope_MHzperus": 79.0, **params}})
    return path


@pytest.mark.parametrize("options, says", [
    ({"interp": 0}, "interp (expected an integer >= 1, found 0)"),
    ({"interp": -3}, "interp (expected an integer >= 1, found -3)"),
    ({"target_range_m": float("nan")}, "target_range_m (expected a finite number >= 2"),
    ({"target_range_m": float("inf")}, "target_range_m (expected a finite number >= 2"),
    ({"sample_rate_hz": 0.0}, "sample_rate_hz (expected a finite number > 0, found 0.0)"),
])
def test_ti_mat_arguments_are_checked_before_the_file_is_read(tmp_path, options, says):
    path = _small_ti_mat(tmp_path / "cal.mat")  # no Sampling_Rate_sps, as TI's TxBF file
    with pytest.raises(InputError) as error:
        calibration_from_ti_mat(path, **options)
    assert str(error.value).startswith(says)  # the argument's fault: no file named


@pytest.mark.parametrize("options", [{"interp": 0}, {"target_range_m": float("nan")}])
def test_estimate_arguments_are_checked_first(options):
    with pytest.raises(InputError, match="^(interp|target_range_m) \\(expected"):
        estimate_calibration(np.zeros((1, 12, 16, 8), np.complex64), CAL_CONFIG, **options)


def test_a_search_window_past_the_spectrum_names_the_capture():
    cube = np.ones((1, 12, 16, CAL_CONFIG.n_samples), np.complex64)
    with pytest.raises(InputError, match=r"^capture_dir: target_range_m \+ 2 m \(search "):
        estimate_calibration(cube, CAL_CONFIG, target_range_m=40.0, source="capture_dir")


def test_ti_search_window_rounds_like_matlab():
    # TI's MIMO file: 78.986 MHz/us, 8 Msps, N = 256 -> 1-based 254..591
    first, last = ti_search_window(n_samples=256, slope_hz_per_s=78.986e12, sample_rate_hz=8e6)
    assert (first + 1, last + 1) == (254, 591)


def test_not_a_mat_file(tmp_path):
    bogus = tmp_path / "calibrateResults.mat"
    bogus.write_bytes(b"not a MATLAB file at all" * 10)
    with pytest.raises(InputError, match=str(bogus)):
        calibration_from_ti_mat(bogus)
    with pytest.raises(InputError, match="missing"):
        calibration_from_ti_mat(tmp_path / "absent.mat")


def test_mat_without_rx_fft(tmp_path):
    path = tmp_path / "cal.mat"
    scipy.io.savemat(path, {"calibResult": {"RangeMat": np.ones((12, 16))},
                            "params": {"Slope_MHzperus": 79.0}})
    with pytest.raises(InputError, match="calibResult.Rx_fft"):
        calibration_from_ti_mat(path)


def test_hann_window_is_ti_hann_local():
    window = ti_hann_window(4)
    raw = 0.5 - 0.5 * np.cos(2 * np.pi * np.arange(1, 5) / 5)
    np.testing.assert_allclose(window, raw / np.sqrt(np.mean(raw**2)))
    assert np.sqrt(np.mean(window**2)) == pytest.approx(1.0)


# --- radar_calibration.json ---------------------------------------------------------------------


def _example_calibration():
    rng = np.random.default_rng(6)
    return estimate_calibration(
        _reflector_cube(
            CAL_CONFIG, np.array([0.3, 5.0, 0.0]), amplitude=np.ones((12, 16)),
            phase_rad=rng.uniform(-np.pi, np.pi, (12, 16)), delay_s=0.0, noise_rms=0.01,
            rng=rng,
        ),
        CAL_CONFIG,
    )


def test_json_round_trip_is_exact_and_follows_the_contract(tmp_path):
    calibration = _example_calibration()
    path = write_radar_calibration(tmp_path / "radar_calibration.json", calibration)
    doc = json.loads(path.read_text())
    assert doc["format"] == "metamoran.radar_calibration" and doc["version"] == 1
    assert doc["board"] == "mmwcas" and doc["interp"] == 5 and doc["reference"] == [11, 0]
    assert doc["slope_hz_per_s"] == CAL_CONFIG.slope_hz_per_s
    assert doc["sample_rate_hz"] == CAL_CONFIG.sample_rate_hz
    assert doc["target_range_m"] == 5.0
    assert np.array(doc["range_bin"]).shape == (12, 16)
    assert np.array(doc["peak_value"]).shape == (12, 16, 2)
    assert doc["peak_value"][3][4] == [calibration.peak_value[3, 4].real,
                                       calibration.peak_value[3, 4].imag]
    back = read_radar_calibration(path)
    np.testing.assert_array_equal(back.range_bin, calibration.range_bin)
    np.testing.assert_array_equal(back.peak_value, calibration.peak_value)
    assert back.reference == calibration.reference and back.n_samples == 256
    assert not list(tmp_path.glob(".*tmp"))  # no temporary left behind


def test_json_without_optional_n_samples(tmp_path):
    path = write_radar_calibration(tmp_path / "c.json", _example_calibration())
    doc = json.loads(path.read_text())
    del doc["n_samples"]
    path.write_text(json.dumps(doc))
    assert read_radar_calibration(path).n_samples is None


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda d: d.update(format="other"), "format"),
        (lambda d: d.update(version=2), "version"),
        (lambda d: d.pop("slope_hz_per_s"), "slope_hz_per_s"),
        (lambda d: d.update(sample_rate_hz=-1.0), "sample_rate_hz"),
        (lambda d: d.update(interp=2.5), "interp"),
        (lambda d: d.update(reference=[12, 0]), "reference"),
        (lambda d: d["range_bin"].pop(), "range_bin shape"),
        (lambda d: d["range_bin"][0].__setitem__(0, 1.5), "range_bin"),
        (lambda d: d["range_bin"][0].__setitem__(0, 5000), "range_bin values"),
        (lambda d: d["peak_value"][0].__setitem__(0, [0.0, 0.0]), "peak_value"),
        (lambda d: d["peak_value"][0].__setitem__(0, [1.0]), "peak_value shape"),
    ],
)
def test_json_bad_fields_name_file_and_key(tmp_path, edit, message):
    path = write_radar_calibration(tmp_path / "c.json", _example_calibration())
    doc = json.loads(path.read_text())
    edit(doc)
    path.write_text(json.dumps(doc))
    with pytest.raises(InputError, match=message) as info:
        read_radar_calibration(path)
    assert str(path) in str(info.value) and "\n" not in str(info.value)


def test_json_missing_and_invalid(tmp_path):
    with pytest.raises(InputError, match="missing"):
        read_radar_calibration(tmp_path / "absent.json")
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(InputError, match="JSON"):
        read_radar_calibration(bad)


def test_apply_in_place(mismatch):
    rng = np.random.default_rng(8)
    cube = _mismatched(CAL_CONFIG, np.array([0.0, 5.0, 0.0]), mismatch, rng)
    calibration = estimate_calibration(cube, CAL_CONFIG)
    expected = apply_calibration(cube, calibration, CAL_CONFIG)
    result = apply_calibration(cube, calibration, CAL_CONFIG, out=cube)
    assert result is cube
    np.testing.assert_array_equal(cube, expected)
    with pytest.raises(ValueError, match="complex64"):
        apply_calibration(cube, calibration, CAL_CONFIG, out=np.empty(cube.shape, complex))


def test_correction_table_equals_direct_formula_for_any_sample_count(mismatch):
    # the blocked phase ramp must equal exp(-j 2 pi delta n / (interp N_cal)) exactly,
    # also when the sample count is not a multiple of the block
    rng = np.random.default_rng(9)
    calibration = estimate_calibration(
        _mismatched(CAL_CONFIG, np.array([0.0, 5.0, 0.0]), mismatch, rng), CAL_CONFIG
    )
    config = CAL_CONFIG.with_(n_samples=250)
    table = calibration_correction(calibration, config, equalize_amplitude=True)
    ref = calibration.reference
    delta = calibration.range_bin - calibration.range_bin[ref]
    direct = np.exp(-2j * np.pi * delta[..., None] * np.arange(250) / (5 * 256))
    direct *= (calibration.peak_value[ref] / calibration.peak_value)[..., None]
    np.testing.assert_allclose(table, direct, rtol=1e-6, atol=1e-6 * np.abs(direct).max())


def test_channels_off_the_reflector_in_metres_of_range():
    from metamoran.radar.calibration import CHANNEL_PEAK_OFFSET_M, channels_off_the_reflector
    from metamoran.types import RadarCalibration

    bins = np.full((12, 16), 300)
    bins[4, 7] = 300 + 9  # 9 bins of 1.19 cm (8 Msps, 79 MHz/us, 5 x 256): 0.107 m
    bins[2, 3] = 300 - 8  # 0.095 m: within
    calibration = RadarCalibration(
        slope_hz_per_s=7.9e13, sample_rate_hz=8e6, target_range_m=5.0, interp=5,
        reference=(11, 0), range_bin=bins, peak_value=np.ones((12, 16), complex),
        n_samples=256)
    off = channels_off_the_reflector(calibration)
    assert CHANNEL_PEAK_OFFSET_M == 0.10 and off.shape == (12, 16)
    assert np.argwhere(off).tolist() == [[4, 7]]
    assert channels_off_the_reflector(calibration, max_offset_m=0.09).sum() == 2
    unknown = RadarCalibration(**{**calibration.__dict__, "n_samples": None})
    assert channels_off_the_reflector(unknown) is None
