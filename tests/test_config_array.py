import json

import numpy as np
import pytest

from metamoran.constants import SPEED_OF_LIGHT_M_PER_S
from metamoran.errors import InputError
from metamoran.radar.array import MMWCAS_ELEMENT_SPACING_M, mmwcas_array
from metamoran.radar.config import PRESETS, RadarConfig, read_mmwave_json


def test_mmwcas_virtual_array_is_86_element_ula_centred():
    array = mmwcas_array()
    assert array.virtual_positions_m.shape == (12, 16, 3)
    tx, rx = array.azimuth_ula()
    assert len(tx) == 86
    x = array.virtual_positions_m[tx, rx, 0]
    np.testing.assert_allclose(np.diff(x), MMWCAS_ELEMENT_SPACING_M)
    assert x[0] == pytest.approx(-x[-1])
    rows = array.elevation_rows()
    assert sorted(rows) == [0, 1, 4, 6]
    assert len(rows[0][0]) == 144 and all(len(rows[q][0]) == 16 for q in (1, 4, 6))


def test_presets_match_paper_range_buckets():
    # (paper's resolution, bucket's far end) for the buckets whose nominal pair fits
    # the IF pass band: their resolution is the paper's.
    expected = {"range-20m": (0.042, 20), "range-60m": (0.116, 60), "range-120m": (0.30, 120)}
    for name, (resolution_m, max_range_m) in expected.items():
        config = PRESETS[name]
        assert config.n_samples <= 512
        assert config.range_resolution_m == pytest.approx(resolution_m, rel=0.05)
        assert config.max_range_m == pytest.approx(max_range_m, rel=0.08)
        assert config.max_range_m == pytest.approx(config.n_samples * config.range_resolution_m)
    # 320 m bucket: designed so that 320 m stays inside the 0.9 fs IF pass band.
    far = PRESETS["range-320m"]
    assert far.n_samples == 512
    assert far.if_passband_range_m >= 320.0
    assert far.range_resolution_m == pytest.approx(far.max_range_m / 512)
    assert far.range_resolution_m < 0.70


def test_ti_default_derived_quantities():
    config = PRESETS["ti-default"]
    assert config.tx_order == tuple(range(11, -1, -1))
    assert config.chirp_period_s == pytest.approx(45e-6)
    assert config.loop_period_s == pytest.approx(12 * 45e-6)
    assert config.max_range_m == pytest.approx(SPEED_OF_LIGHT_M_PER_S * 8e6 / (2 * 79e12))
    lam = config.wavelength_m
    assert config.max_velocity_mps == pytest.approx(lam / (4 * 12 * 45e-6))
    assert config.velocity_resolution_mps == pytest.approx(lam / (2 * 64 * 12 * 45e-6))


def test_sampling_window_longer_than_ramp_is_rejected():
    with pytest.raises(InputError, match="ramp end"):
        PRESETS["ti-default"].with_(n_samples=1024)


def _mmwave_doc(tx_order):
    devices = []
    for dev in range(4):
        chirps = []
        for slot, tx in enumerate(tx_order):
            mask = 1 << (tx - 3 * dev) if 3 * dev <= tx < 3 * dev + 3 else 0
            chirps.append({"rlChirpCfg_t": {"chirpStartIdx": slot, "chirpEndIdx": slot,
                                            "profileId": 0, "txEnable": hex(mask)}})
        devices.append({
            "mmWaveDeviceId": dev,
            "rfConfig": {
                "rlChanCfg_t": {"rxChannelEn": "0xF", "txChannelEn": "0x7"},
                "rlProfiles": [{"rlProfileCfg_t": {
                    "startFreqConst_GHz": 77.0, "freqSlopeConst_MHz_usec": 78.986,
                    "idleTimeConst_usec": 5, "adcStartTimeConst_usec": 6,
                    "rampEndTime_usec": 40, "numAdcSamples": 256,
                    "digOutSampleRate": 8000, "rxGain_dB": "0x30"}}],
                "rlChirps": chirps,
                "rlFrameCfg_t": {"chirpStartIdx": 0, "chirpEndIdx": 11, "numLoops": 64,
                                 "numFrames": 10, "framePeriodicity_msec": 100},
            },
            "rawDataCaptureConfig": {"rlDevDataFmtCfg_t": {"iqSwapSel": 0}},
        })
    return {"mmWaveDevices": devices}


def test_read_mmwave_json_derives_tdm_order(tmp_path):
    order = list(range(11, -1, -1))
    path = tmp_path / "a.mmwave.json"
    path.write_text(json.dumps(_mmwave_doc(order)))
    config = read_mmwave_json(path)
    assert config.tx_order == tuple(order)
    assert config.slope_hz_per_s == pytest.approx(78.986e12)
    assert config.sample_rate_hz == 8e6 and config.n_samples == 256 and config.n_loops == 64
    assert config.rx_gain_db == 48 and config.n_frames == 10


def test_read_mmwave_json_missing_field_names_file(tmp_path):
    doc = _mmwave_doc(list(range(12)))
    del doc["mmWaveDevices"][0]["rfConfig"]["rlProfiles"][0]["rlProfileCfg_t"]["numAdcSamples"]
    path = tmp_path / "b.mmwave.json"
    path.write_text(json.dumps(doc))
    with pytest.raises(InputError, match=r"b\.mmwave\.json: mmWaveDevices\[0\]\.rfConfig\."
                                         r"rlProfiles\[0\]\.rlProfileCfg_t\.numAdcSamples "
                                         r"\(expected present, found missing\)"):
        read_mmwave_json(path)


def test_config_dict_round_trip():
    config = PRESETS["range-60m"]
    assert RadarConfig.from_dict(config.to_dict()) == config
    assert RadarConfig.from_dict(config.with_(rx_gain_db=30.0).to_dict()).rx_gain_db == 30.0


@pytest.mark.parametrize("name", sorted(PRESETS))
def test_presets_round_trip_exactly_through_mmwave_json(tmp_path, name):
    from metamoran.io.mmwcas import write_mmwave_json

    path = tmp_path / f"{name}.mmwave.json"
    write_mmwave_json(path, PRESETS[name])
    assert read_mmwave_json(path) == PRESETS[name]
