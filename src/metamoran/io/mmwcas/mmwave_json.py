"""The mmWave Studio cascade configuration document (``*.mmwave.json``) of a
:class:`~metamoran.radar.config.RadarConfig`, in the units mmWave Studio uses.
"""

from __future__ import annotations

from decimal import Decimal
from os import PathLike
from pathlib import Path

from ...radar.config import MMWCAS_TX_PER_CHIP, RadarConfig
from ..atomic import atomic_write_json
from .layout import CHIP_NAMES, _check_mmwcas_config


def _in_unit(value: float, exponent: int) -> float:
    """``value * 10**exponent`` by shifting the decimal point of ``repr(value)``.

    Exact in decimal (5e-06 s becomes 5.0 us, not 5.000000000000001), so the JSON holds
    the numbers a person would type into mmWave Studio.
    """
    return float(Decimal(repr(float(value))).scaleb(exponent))


def mmwave_json_dict(config: RadarConfig) -> dict:
    """The mmWave Studio cascade configuration document for ``config``.

    Four devices (master, slave1, slave2, slave3) share one profile; each device has one
    chirp entry per chirp slot ``k`` whose ``txEnable`` mask has bit ``b`` set when TX
    ``config.tx_order[k] = 3 * device + b`` belongs to that device (0x0 otherwise).
    :func:`metamoran.radar.config.read_mmwave_json` reads it back to ``config``.

    Notes
    -----
    Units as mmWave Studio writes them: GHz, MHz/us, us, ksps, ms (REFERENCE.md §1).
    Values are exact decimal shifts of the SI values; reading them back by multiplying
    with a power of ten (as ``read_mmwave_json`` does) may differ from the original by
    one unit in the last place (e.g. 5.0 * 1e-6 != 5e-06 in binary floating point).
    """
    _check_mmwcas_config(config)
    devices = []
    for dev, _name in enumerate(CHIP_NAMES):
        chirps = []
        for slot, tx in enumerate(config.tx_order):
            own = dev * MMWCAS_TX_PER_CHIP <= tx < (dev + 1) * MMWCAS_TX_PER_CHIP
            mask = 1 << (tx - dev * MMWCAS_TX_PER_CHIP) if own else 0
            chirps.append({"rlChirpCfg_t": {
                "chirpStartIdx": slot, "chirpEndIdx": slot, "profileId": 0,
                "startFreqVar_MHz": 0.0, "freqSlopeVar_KHz_usec": 0.0,
                "idleTimeVar_usec": 0.0, "adcStartTimeVar_usec": 0.0,
                "txEnable": hex(mask),
            }})
        devices.append({
            "mmWaveDeviceId": dev,
            "rfConfig": {
                "rlChanCfg_t": {"rxChannelEn": "0xF", "txChannelEn": "0x7",
                                "cascading": 1 if dev == 0 else 2},
                "rlAdcOutCfg_t": {"fmt": {"b2AdcBits": 2, "b2AdcOutFmt": 1}},
                "rlProfiles": [{"rlProfileCfg_t": {
                    "profileId": 0,
                    "startFreqConst_GHz": _in_unit(config.start_freq_hz, -9),
                    "idleTimeConst_usec": _in_unit(config.idle_time_s, 6),
                    "adcStartTimeConst_usec": _in_unit(config.adc_start_time_s, 6),
                    "rampEndTime_usec": _in_unit(config.ramp_end_time_s, 6),
                    "freqSlopeConst_MHz_usec": _in_unit(config.slope_hz_per_s, -12),
                    "numAdcSamples": config.n_samples,
                    "digOutSampleRate": _in_unit(config.sample_rate_hz, -3),
                    "rxGain_dB": config.rx_gain_db,
                }}],
                "rlChirps": chirps,
                "rlFrameCfg_t": {
                    "chirpStartIdx": 0, "chirpEndIdx": config.n_chirps_per_loop - 1,
                    "numLoops": config.n_loops, "numFrames": config.n_frames,
                    "framePeriodicity_msec": _in_unit(config.frame_period_s, 3),
                    "triggerSelect": 1 if dev == 0 else 2,
                },
            },
            "rawDataCaptureConfig": {"rlDevDataFmtCfg_t": {
                "iqSwapSel": int(config.iq_swap), "chInterleave": 0,
            }},
        })
    return {
        "configGenerator": {"createdBy": "metamoran", "isConfigIntermediate": 0},
        "currentVersion": {"jsonCfgVersion": {"major": 0, "minor": 4, "patch": 0}},
        "systemConfig": {"summary": "MMWCAS-RF-EVM 4-chip cascade, TDM-MIMO"},
        "mmWaveDevices": devices,
    }


def write_mmwave_json(path: str | PathLike, config: RadarConfig) -> Path:
    """Write ``config`` as a mmWave Studio cascade ``*.mmwave.json`` (atomically).

    Parameters
    ----------
    path : path-like
        Output file, conventionally ``<name>.mmwave.json``.
    config : RadarConfig
        Its ``tx_order`` must use TX 0..n-1 once each, n <= 12.

    Returns
    -------
    Path
        ``path``. See :func:`mmwave_json_dict` for the content.
    """
    return atomic_write_json(path, mmwave_json_dict(config))
