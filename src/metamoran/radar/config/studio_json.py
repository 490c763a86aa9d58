""":func:`read_mmwave_json`: the configuration of an mmWave Studio cascade capture from its
``*.mmwave.json`` (per-chip profile, frame and chirp settings, which the four chips must
agree on; TX order from the chirp table), with the cascade's chip counts.
"""

from __future__ import annotations

import math
import re
from os import PathLike
from pathlib import Path

from ...errors import InputError
from ...io.json_fields import describe_json_value, json_type_name, read_json_object
from .radar_config import RadarConfig

MMWCAS_N_CHIPS = 4
"""AWR2243 chips of the MMWCAS-RF-EVM cascade, ``mmWaveDeviceId`` 0-3: dev1 = master,
dev2 = slave1, dev3 = slave2, dev4 = slave3 (REFERENCE.md §1)."""

MMWCAS_TX_PER_CHIP = 3
"""Transmitters per AWR2243 chip: TX index ``3 * mmWaveDeviceId + bit`` of ``txEnable``
(dev1 = TX1-3, ..., dev4 = TX10-12; REFERENCE.md §1)."""

MMWCAS_RX_PER_CHIP = 4
"""Receivers per AWR2243 chip (dev1 = RX1-4, ..., dev4 = RX13-16; REFERENCE.md §1)."""

_ALL_RX_MASK = (1 << MMWCAS_RX_PER_CHIP) - 1
"""``rxChannelEn`` bits of RX1-4 of one chip (0xF): the reader takes 4 RX from every chip."""

_PROFILE_FIELDS = ("startFreqConst_GHz", "freqSlopeConst_MHz_usec", "digOutSampleRate",
                   "numAdcSamples", "idleTimeConst_usec", "adcStartTimeConst_usec",
                   "rampEndTime_usec", "rxGain_dB", "profileId")
"""``rlProfileCfg_t`` keys the reader uses (REFERENCE.md §1); all four chips must agree."""

_FRAME_FIELDS = ("chirpStartIdx", "chirpEndIdx", "numLoops", "numFrames",
                 "framePeriodicity_msec")
"""``rlFrameCfg_t`` keys the reader uses (REFERENCE.md §1); all four chips must agree."""

_OPTIONAL_DEFAULTS = {"rxGain_dB": 48.0, "profileId": 0.0, "numFrames": 0.0, "iqSwapSel": 0.0}
"""Values of optional keys when absent: TI's default RX gain of 48 dB
(``Cascade_Configuration_MIMO.lua``, REFERENCE.md §1), profile 0, unbounded frames, I
before Q."""

_PER_DEVICE_FIELDS = frozenset({"rxGain_dB", "numFrames"})
"""Keys read from device 0 only and not required to agree across devices: the RX gain
scales a chip's samples without changing how its file is decoded, and the frame count
configured does not set the frames recorded (the files do)."""

_INTEGER_FIELDS = frozenset({"numAdcSamples", "profileId", "chirpStartIdx", "chirpEndIdx",
                             "numLoops", "numFrames", "iqSwapSel"})
"""Keys that must hold whole numbers."""

_HEX_MASK = re.compile(r"^(0[xX])?[0-9a-fA-F]+$")
"""A hex string as mmWave Studio writes masks (``"0x7"``; the prefix is optional)."""


def read_mmwave_json(path: str | PathLike) -> RadarConfig:
    """Read a TI mmWave Studio ``*.mmwave.json`` cascade configuration.

    Parameters
    ----------
    path : path-like
        The JSON file mmWave Studio writes beside a capture.

    Returns
    -------
    RadarConfig
        The profile and frame shared by the four devices, and the TDM order derived from
        every device's chirp table: chirp slot ``k`` is sent by the TX whose bit ``b`` is
        set in ``txEnable`` of the chirp entry covering ``k`` of the device with
        ``mmWaveDeviceId`` ``i``: TX index ``3 i + b`` (dev1 = master TX1-3, ...,
        dev4 = slave3 TX10-12), whatever the order of ``mmWaveDevices``.

    Raises
    ------
    InputError
        Naming the file and the JSON location (``mmWaveDevices[3].rfConfig.rlChirps[0]
        .rlChirpCfg_t.txEnable``): a key missing or not a number / integer / hex mask;
        devices other than ``mmWaveDeviceId`` 0-3 once each; a device whose profile,
        frame or ``iqSwapSel`` differs from device 0's (the data files are read with one
        configuration; ``rxGain_dB`` and ``numFrames`` may differ); an ``rxChannelEn``
        without all 4 RX of its chip (the reader takes 16 RX); a chirp using a TX that
        ``txChannelEn`` disables; a chirp slot with no TX or several.

    Notes
    -----
    Field names are those listed in REFERENCE.md §1. Numbers may be written as JSON
    numbers, decimal strings or hex strings (``rxGain_dB`` is ``"0x30"`` in some mmWave
    Studio versions). Absent optional keys: ``rxGain_dB`` 48, ``profileId`` 0,
    ``numFrames`` 0, ``iqSwapSel`` 0.
    """
    path = Path(path)
    doc = read_json_object(path, "mmWave Studio configuration")
    devices = _devices_by_id(doc, path)
    settings = [_device_settings(device, where, path) for where, device in devices]
    _check_devices_agree(settings, path)
    first = {key: value for key, (value, _where) in settings[0].items()}
    tx_order = _tx_order_from_devices(
        devices, path, int(first["chirpStartIdx"]), int(first["chirpEndIdx"]),
        profile_id=int(first["profileId"]),
    )
    try:
        return RadarConfig(
            start_freq_hz=first["startFreqConst_GHz"] * 1e9,
            slope_hz_per_s=first["freqSlopeConst_MHz_usec"] * 1e12,
            sample_rate_hz=first["digOutSampleRate"] * 1e3,
            n_samples=int(first["numAdcSamples"]),
            n_loops=int(first["numLoops"]),
            idle_time_s=first["idleTimeConst_usec"] / 1e6,
            adc_start_time_s=first["adcStartTimeConst_usec"] / 1e6,
            ramp_end_time_s=first["rampEndTime_usec"] / 1e6,
            frame_period_s=first["framePeriodicity_msec"] / 1e3,
            tx_order=tx_order,
            rx_gain_db=first["rxGain_dB"],
            n_frames=int(first["numFrames"]),
            iq_swap=bool(first["iqSwapSel"]),
        )
    except InputError as exc:
        raise InputError(path, exc.what, expected=exc.expected, found=exc.found) from None


def _get(mapping: dict, path: Path, where: str, key: str, kind: type):
    """``mapping[key]``, which must be a ``kind`` (``where`` is the mapping's location,
    empty for the document)."""
    location = f"{where}.{key}" if where else key
    if key not in mapping:
        raise InputError(path, location, expected="present", found="missing")
    value = mapping[key]
    if not isinstance(value, kind):
        raise InputError(path, location, expected=json_type_name(kind()),
                         found=describe_json_value(value))
    return value


def _number(mapping: dict, path: Path, where: str, key: str) -> float:
    """A finite number (JSON number, decimal or ``0x`` hex string); whole for the keys of
    :data:`_INTEGER_FIELDS`; :data:`_OPTIONAL_DEFAULTS` for an absent optional key."""
    if key not in mapping:
        if key in _OPTIONAL_DEFAULTS:
            return _OPTIONAL_DEFAULTS[key]
        raise InputError(path, f"{where}.{key}", expected="present", found="missing")
    value, number = mapping[key], None
    if isinstance(value, int | float) and not isinstance(value, bool):
        number = float(value)
    elif isinstance(value, str):
        text = value.strip()
        try:
            number = float(int(text, 16)) if text.lower().startswith("0x") else float(text)
        except ValueError:
            number = None
    integer = key in _INTEGER_FIELDS
    if number is None or not math.isfinite(number) or (integer and not number.is_integer()):
        raise InputError(path, f"{where}.{key}", expected="integer" if integer else "number",
                         found=describe_json_value(value))
    return number


def _hex_mask(mapping: dict, path: Path, where: str, key: str) -> int:
    """A channel mask: a hex string (``"0x7"``) or a non-negative JSON integer."""
    if key not in mapping:
        raise InputError(path, f"{where}.{key}", expected="present", found="missing")
    value = mapping[key]
    if isinstance(value, int) and not isinstance(value, bool) and value >= 0:
        return value
    if isinstance(value, str) and _HEX_MASK.match(value.strip()):
        return int(value.strip(), 16)
    raise InputError(path, f"{where}.{key}", expected="hex mask such as '0x7'",
                     found=describe_json_value(value))


def _devices_by_id(doc: dict, path: Path) -> list[tuple[str, dict]]:
    """``(location, device)`` of ``mmWaveDeviceId`` 0, 1, 2, 3, in that order."""
    devices = _get(doc, path, "", "mmWaveDevices", list)
    by_id: dict[int, tuple[str, dict]] = {}
    for index, device in enumerate(devices):
        where = f"mmWaveDevices[{index}]"
        if not isinstance(device, dict):
            raise InputError(path, where, expected="object", found=describe_json_value(device))
        device_id = _number(device, path, where, "mmWaveDeviceId")
        if not (device_id.is_integer() and 0 <= device_id < MMWCAS_N_CHIPS):
            raise InputError(path, f"{where}.mmWaveDeviceId",
                             expected=f"integer 0..{MMWCAS_N_CHIPS - 1}",
                             found=describe_json_value(device["mmWaveDeviceId"]))
        if int(device_id) in by_id:
            raise InputError(path, f"{where}.mmWaveDeviceId",
                             expected=f"each of 0..{MMWCAS_N_CHIPS - 1} once",
                             found=f"{int(device_id)} again (as {by_id[int(device_id)][0]})")
        by_id[int(device_id)] = (where, device)
    if sorted(by_id) != list(range(MMWCAS_N_CHIPS)):
        raise InputError(path, "mmWaveDevices",
                         expected=f"{MMWCAS_N_CHIPS} devices, mmWaveDeviceId "
                                  f"0..{MMWCAS_N_CHIPS - 1} (MMWCAS cascade)",
                         found=f"mmWaveDeviceId {sorted(by_id)}")
    return [by_id[i] for i in range(MMWCAS_N_CHIPS)]


def _rf_config(device: dict, path: Path, where: str) -> tuple[dict, str]:
    return _get(device, path, where, "rfConfig", dict), f"{where}.rfConfig"


def _device_settings(device: dict, where: str, path: Path) -> dict[str, tuple[float, str]]:
    """Profile, frame and data-format values of one device: ``{key: (value, location)}``."""
    rf, rf_where = _rf_config(device, path, where)
    profiles = _get(rf, path, rf_where, "rlProfiles", list)
    if not profiles:
        raise InputError(path, f"{rf_where}.rlProfiles", expected="one profile", found="[]")
    if not isinstance(profiles[0], dict):
        raise InputError(path, f"{rf_where}.rlProfiles[0]", expected="object",
                         found=describe_json_value(profiles[0]))
    p_where = f"{rf_where}.rlProfiles[0].rlProfileCfg_t"
    profile = _get(profiles[0], path, f"{rf_where}.rlProfiles[0]", "rlProfileCfg_t", dict)
    f_where = f"{rf_where}.rlFrameCfg_t"
    frame = _get(rf, path, rf_where, "rlFrameCfg_t", dict)
    settings = {key: (_number(profile, path, p_where, key), f"{p_where}.{key}")
                for key in _PROFILE_FIELDS}
    settings.update({key: (_number(frame, path, f_where, key), f"{f_where}.{key}")
                     for key in _FRAME_FIELDS})
    fmt_where, fmt = f"{where}.rawDataCaptureConfig", {}
    if "rawDataCaptureConfig" in device:
        raw = _get(device, path, where, "rawDataCaptureConfig", dict)
        if "rlDevDataFmtCfg_t" in raw:
            fmt = _get(raw, path, fmt_where, "rlDevDataFmtCfg_t", dict)
    fmt_where += ".rlDevDataFmtCfg_t"
    swap = _number(fmt, path, fmt_where, "iqSwapSel")
    if swap not in (0.0, 1.0):
        raise InputError(path, f"{fmt_where}.iqSwapSel", expected="0 or 1",
                         found=describe_json_value(fmt["iqSwapSel"]))
    settings["iqSwapSel"] = (swap, f"{fmt_where}.iqSwapSel")
    return settings


def _check_devices_agree(settings: list[dict[str, tuple[float, str]]], path: Path) -> None:
    """Every device's profile, frame and ``iqSwapSel`` equal device 0's (but for
    :data:`_PER_DEVICE_FIELDS`): the data files of all four chips are decoded with one
    configuration."""
    for device in settings[1:]:
        for key, (value, where) in device.items():
            reference, reference_where = settings[0][key]
            if value != reference and key not in _PER_DEVICE_FIELDS:
                raise InputError(path, where,
                                 expected=f"{reference:g} (as {reference_where}: the four "
                                          "chip files are decoded with one configuration)",
                                 found=f"{value:g}")


def _tx_order_from_devices(
    devices: list[tuple[str, dict]], path: Path, chirp_start: int, chirp_end: int,
    *, profile_id: int,
) -> tuple[int, ...]:
    """TX index (0-based, ``3 * mmWaveDeviceId + bit``) that sends each chirp slot."""
    tables = [_chirp_table(device, where, path, chip, profile_id)
              for chip, (where, device) in enumerate(devices)]
    order = []
    for slot in range(chirp_start, chirp_end + 1):
        senders = [(MMWCAS_TX_PER_CHIP * chip + bit, where)
                   for chip, table in enumerate(tables)
                   for lo, hi, mask, where in table if lo <= slot <= hi
                   for bit in range(MMWCAS_TX_PER_CHIP) if mask >> bit & 1]
        if len(senders) != 1:
            raise InputError(path, f"chirp slot {slot} txEnable (all devices)",
                             expected="exactly one TX (TDM-MIMO)",
                             found="none" if not senders else
                             ", ".join(f"TX{tx + 1} ({where})" for tx, where in senders))
        order.append(senders[0][0])
    return tuple(order)


def _chirp_table(device: dict, where: str, path: Path, chip: int,
                 profile_id: int) -> list[tuple[int, int, int, str]]:
    """``(chirpStartIdx, chirpEndIdx, txEnable, location)`` of each chirp entry of one
    device, after checking its channel configuration (``rlChanCfg_t``)."""
    rf, rf_where = _rf_config(device, path, where)
    chan_where = f"{rf_where}.rlChanCfg_t"
    channels = _get(rf, path, rf_where, "rlChanCfg_t", dict)
    rx_mask = _hex_mask(channels, path, chan_where, "rxChannelEn")
    if rx_mask & _ALL_RX_MASK != _ALL_RX_MASK:
        raise InputError(path, f"{chan_where}.rxChannelEn",
                         expected=f"0x{_ALL_RX_MASK:X} (RX{MMWCAS_RX_PER_CHIP * chip + 1}-"
                                  f"{MMWCAS_RX_PER_CHIP * (chip + 1)} enabled: the reader "
                                  f"takes {MMWCAS_RX_PER_CHIP} RX from every chip)",
                         found=describe_json_value(channels["rxChannelEn"]))
    tx_enabled = _hex_mask(channels, path, chan_where, "txChannelEn")
    table = []
    for index, entry in enumerate(_get(rf, path, rf_where, "rlChirps", list)):
        entry_where = f"{rf_where}.rlChirps[{index}]"
        if not isinstance(entry, dict):
            raise InputError(path, entry_where, expected="object",
                             found=describe_json_value(entry))
        cfg = _get(entry, path, entry_where, "rlChirpCfg_t", dict)
        cfg_where = f"{entry_where}.rlChirpCfg_t"
        lo = int(_number(cfg, path, cfg_where, "chirpStartIdx"))
        hi = int(_number(cfg, path, cfg_where, "chirpEndIdx"))
        mask = _hex_mask(cfg, path, cfg_where, "txEnable")
        all_tx = (1 << MMWCAS_TX_PER_CHIP) - 1
        if mask & ~all_tx:
            raise InputError(path, f"{cfg_where}.txEnable",
                             expected=f"bits of TX1-{MMWCAS_TX_PER_CHIP} of the chip "
                                      f"(<= {hex(all_tx)})",
                             found=describe_json_value(cfg["txEnable"]))
        if mask & ~tx_enabled:
            raise InputError(path, f"{cfg_where}.txEnable",
                             expected=f"TX enabled in {chan_where}.txChannelEn "
                                      f"({describe_json_value(channels['txChannelEn'])})",
                             found=describe_json_value(cfg["txEnable"]))
        chirp_profile = int(_number(cfg, path, cfg_where, "profileId"))
        if mask and chirp_profile != profile_id:
            raise InputError(path, f"{cfg_where}.profileId",
                             expected=f"{profile_id} (the profile read, rlProfiles[0])",
                             found=chirp_profile)
        table.append((lo, hi, mask, cfg_where))
    return table
