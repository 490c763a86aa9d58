"""FMCW chirp and frame configuration, read from mmWave Studio or given explicitly.

:class:`RadarConfig` holds what the ADC samples depend on; every derived quantity
(range resolution, maximum range, chirp and loop periods, velocity resolution,
maximum unambiguous velocity, wavelength) is a property with its unit in its name.

References
----------
TI, "Programming Chirp Parameters in TI Radar Devices" (SWRA553), Sec. 2-3: range
resolution c / (2 B) with B the *sampled* bandwidth, complex-baseband maximum range
c fs / (2 S), velocity resolution lambda / (2 N T_loop) and maximum velocity
lambda / (4 T_loop) for a TDM-MIMO loop of period T_loop.
Paper Sec. 7 ("Implementation"): the four range configurations of the evaluation.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field, replace
from os import PathLike
from pathlib import Path

from ..constants import SPEED_OF_LIGHT_M_PER_S
from ..errors import InputError
from ..io.json_fields import (
    describe_json_value,
    is_finite_number,
    json_type_name,
    read_json_object,
)

__all__ = [
    "RadarConfig",
    "PRESETS",
    "preset",
    "read_mmwave_json",
    "IF_PASSBAND_FRACTION",
    "MMWCAS_N_CHIPS",
    "MMWCAS_TX_PER_CHIP",
    "MMWCAS_RX_PER_CHIP",
]


IF_PASSBAND_FRACTION = 0.9
"""Complex-1x IF bandwidth of the AWR2243 as a fraction of the sample rate (TI SWRA553,
"Programming Chirp Parameters in TI Radar Devices": IF bandwidth 0.9 x fs, complex mode)."""


@dataclass(frozen=True)
class RadarConfig:
    """Chirp, frame and TDM-MIMO schedule of one FMCW capture.

    Parameters
    ----------
    start_freq_hz : float
        Ramp start frequency (``startFreqConst_GHz``).
    slope_hz_per_s : float
        Chirp slope S (``freqSlopeConst_MHz_usec``).
    sample_rate_hz : float
        Complex ADC sample rate fs (``digOutSampleRate``, ksps in the JSON).
    n_samples : int
        ADC samples per chirp (``numAdcSamples``).
    n_loops : int
        Loops (Doppler chirps per TX) per frame (``numLoops``).
    idle_time_s, adc_start_time_s, ramp_end_time_s : float
        Profile timing (``idleTimeConst_usec``, ``adcStartTimeConst_usec``,
        ``rampEndTime_usec``).
    frame_period_s : float
        Frame periodicity (``framePeriodicity_msec``).
    tx_order : tuple of int
        0-based index of the TX that sends chirp slot k of each loop (TI's
        ``TxToEnable`` minus one). The cascade default is ``(11, 10, ..., 0)``.
    rx_gain_db : float
        RX gain (``rxGain_dB``); used by the simulator's ADC scaling only.
    n_frames : int
        Frames configured (``numFrames``; 0 = unbounded in mmWave Studio).
    iq_swap : bool
        ``iqSwapSel``: True when the files store Q before I.
    """

    start_freq_hz: float
    slope_hz_per_s: float
    sample_rate_hz: float
    n_samples: int
    n_loops: int
    idle_time_s: float
    adc_start_time_s: float
    ramp_end_time_s: float
    frame_period_s: float
    tx_order: tuple[int, ...] = field(default_factory=lambda: tuple(range(11, -1, -1)))
    rx_gain_db: float = 48.0
    n_frames: int = 0
    iq_swap: bool = False

    def __post_init__(self) -> None:
        object.__setattr__(self, "tx_order", tuple(int(t) for t in self.tx_order))
        _require(self.n_samples > 0, "n_samples", "> 0", self.n_samples)
        _require(self.n_loops > 0, "n_loops", "> 0", self.n_loops)
        _require(self.sample_rate_hz > 0, "sample_rate_hz", "> 0", self.sample_rate_hz)
        _require(self.slope_hz_per_s != 0, "slope_hz_per_s", "non-zero", self.slope_hz_per_s)
        _require(len(self.tx_order) > 0, "tx_order", "at least one TX", self.tx_order)
        sampling_end_s = self.adc_start_time_s + self.n_samples / self.sample_rate_hz
        _require(
            sampling_end_s <= self.ramp_end_time_s + 1e-12,
            "ADC sampling window end (adc start + n_samples / fs)",
            f"<= ramp end {self.ramp_end_time_s * 1e6:.3f} us",
            f"{sampling_end_s * 1e6:.3f} us",
        )

    # --- timing -----------------------------------------------------------------
    @property
    def n_chirps_per_loop(self) -> int:
        """Chirps in one TDM loop (one per entry of ``tx_order``)."""
        return len(self.tx_order)

    @property
    def chirp_period_s(self) -> float:
        """Time from one chirp start to the next: idle time + ramp end time."""
        return self.idle_time_s + self.ramp_end_time_s

    @property
    def loop_period_s(self) -> float:
        """Time between two chirps of the same TX (the Doppler sampling period)."""
        return self.chirp_period_s * self.n_chirps_per_loop

    @property
    def sampling_time_s(self) -> float:
        """Duration of the ADC window, n_samples / fs."""
        return self.n_samples / self.sample_rate_hz

    # --- frequency ----------------------------------------------------------------
    @property
    def adc_start_freq_hz(self) -> float:
        """Instantaneous TX frequency at the first ADC sample (f0 of REFERENCE.md §1)."""
        return self.start_freq_hz + self.slope_hz_per_s * self.adc_start_time_s

    @property
    def bandwidth_hz(self) -> float:
        """Sampled sweep bandwidth B = S * n_samples / fs (sets the range resolution)."""
        return abs(self.slope_hz_per_s) * self.sampling_time_s

    @property
    def center_freq_hz(self) -> float:
        """Centre of the sampled sweep, the carrier that Doppler phases see on average."""
        return self.adc_start_freq_hz + 0.5 * self.slope_hz_per_s * self.sampling_time_s

    @property
    def wavelength_m(self) -> float:
        """Wavelength at :attr:`center_freq_hz`."""
        return SPEED_OF_LIGHT_M_PER_S / self.center_freq_hz

    # --- range and velocity -----------------------------------------------------------
    @property
    def range_resolution_m(self) -> float:
        """c / (2 B): the spacing of range FFT bins without zero padding."""
        return SPEED_OF_LIGHT_M_PER_S / (2.0 * self.bandwidth_hz)

    @property
    def max_range_m(self) -> float:
        """Complex-baseband maximum range c fs / (2 S) = n_samples * range resolution."""
        return SPEED_OF_LIGHT_M_PER_S * self.sample_rate_hz / (2.0 * abs(self.slope_hz_per_s))

    @property
    def if_passband_range_m(self) -> float:
        """Range whose beat frequency sits at the IF filter's pass-band edge,
        :data:`IF_PASSBAND_FRACTION` x :attr:`max_range_m`; farther returns are
        attenuated by the AWR2243 decimation filter."""
        return IF_PASSBAND_FRACTION * self.max_range_m

    @property
    def velocity_resolution_mps(self) -> float:
        """lambda / (2 n_loops T_loop): the Doppler bin spacing in radial velocity."""
        return self.wavelength_m / (2.0 * self.n_loops * self.loop_period_s)

    @property
    def max_velocity_mps(self) -> float:
        """Maximum unambiguous radial velocity lambda / (4 T_loop), either sign."""
        return self.wavelength_m / (4.0 * self.loop_period_s)

    def with_(self, **changes: object) -> RadarConfig:
        """A copy with some fields replaced (validated again)."""
        return replace(self, **changes)

    def to_dict(self) -> dict:
        """The ``capture.json`` ``radar.config`` form (seconds and hertz)."""
        return {
            "start_freq_hz": self.start_freq_hz,
            "slope_hz_per_s": self.slope_hz_per_s,
            "sample_rate_hz": self.sample_rate_hz,
            "n_samples": self.n_samples,
            "n_loops": self.n_loops,
            "idle_time_s": self.idle_time_s,
            "ramp_end_time_s": self.ramp_end_time_s,
            "adc_start_time_s": self.adc_start_time_s,
            "frame_period_s": self.frame_period_s,
            "tx_order": list(self.tx_order),
            "rx_gain_db": self.rx_gain_db,
            "n_frames": self.n_frames,
            "iq_swap": self.iq_swap,
        }

    @classmethod
    def from_dict(cls, values: dict, *, path: str | PathLike | None = None) -> RadarConfig:
        """Build from the ``capture.json`` ``radar.config`` mapping, with type checks."""
        kwargs = {}
        for name, kind in _DICT_FIELDS.items():
            if name not in values:
                raise InputError(path, f"radar.config.{name}", expected="present", found="missing")
            value = values[name]
            if kind is int and not (isinstance(value, int) and not isinstance(value, bool)):
                raise InputError(path, f"radar.config.{name}", expected="integer", found=value)
            if kind is float and not is_finite_number(value):
                raise InputError(path, f"radar.config.{name}", expected="number", found=value)
            kwargs[name] = value
        order = values.get("tx_order")
        if not isinstance(order, list) or not all(
            isinstance(t, int) and not isinstance(t, bool) for t in order
        ):
            raise InputError(
                path, "radar.config.tx_order", expected="list of integers", found=order
            )
        kwargs["tx_order"] = tuple(order)
        for name, kind in _OPTIONAL_DICT_FIELDS.items():
            if name in values:
                value = values[name]
                ok = isinstance(value, bool) if kind is bool else (
                    isinstance(value, int | float) and not isinstance(value, bool)
                )
                if not ok:
                    raise InputError(
                        path, f"radar.config.{name}", expected=kind.__name__, found=value
                    )
                kwargs[name] = kind(value)
        try:
            return cls(**kwargs)
        except InputError as exc:
            raise InputError(path, exc.what, expected=exc.expected, found=exc.found) from None


_DICT_FIELDS = {
    "start_freq_hz": float,
    "slope_hz_per_s": float,
    "sample_rate_hz": float,
    "n_samples": int,
    "n_loops": int,
    "idle_time_s": float,
    "ramp_end_time_s": float,
    "adc_start_time_s": float,
    "frame_period_s": float,
}


_OPTIONAL_DICT_FIELDS = {"rx_gain_db": float, "n_frames": int, "iq_swap": bool}


def _require(ok: bool, what: str, expected: object, found: object) -> None:
    if not ok:
        raise InputError(None, what, expected=expected, found=found)


# --- presets ----------------------------------------------------------------------


def _preset(
    *, slope_hz_per_s: float, sample_rate_hz: float, n_samples: int, n_loops: int = 64
) -> RadarConfig:
    """A cascade profile with TI's default timing around a given sampling window."""
    adc_start_time_s = 6e-6
    # rampEndTime is programmed in 10 ns steps (mmWave Studio writes it in us, 2 decimals).
    ramp_end_us = math.ceil((adc_start_time_s + n_samples / sample_rate_hz + 1e-6) * 1e8) / 100
    ramp_end_time_s = ramp_end_us / 1e6
    return RadarConfig(
        start_freq_hz=77e9,
        slope_hz_per_s=slope_hz_per_s,
        sample_rate_hz=sample_rate_hz,
        n_samples=n_samples,
        n_loops=n_loops,
        idle_time_s=5e-6,
        adc_start_time_s=adc_start_time_s,
        ramp_end_time_s=ramp_end_time_s,
        frame_period_s=0.1,
    )


PRESETS: dict[str, RadarConfig] = {
    # TI Cascade_Configuration_MIMO.lua: 77 GHz, 79 MHz/us, 5 us idle, 6 us ADC start,
    # 40 us ramp end, 256 samples at 8 Msps, 64 loops of 12 chirps, 100 ms frames.
    "ti-default": RadarConfig(
        start_freq_hz=77e9,
        slope_hz_per_s=79e12,
        sample_rate_hz=8e6,
        n_samples=256,
        n_loops=64,
        idle_time_s=5e-6,
        adc_start_time_s=6e-6,
        ramp_end_time_s=40e-6,
        frame_period_s=0.1,
    ),
    # Paper Sec. 7: the four range/resolution buckets, at most 512 complex samples
    # (the TDA2 capture card's limit). Resolution c/(2B), max range n * resolution.
    # 4.19 cm, 21.5 m
    "range-20m": _preset(slope_hz_per_s=70e12, sample_rate_hz=10e6, n_samples=512),
    # 11.6 cm, 59.5 m
    "range-60m": _preset(slope_hz_per_s=25e12, sample_rate_hz=9.92e6, n_samples=512),
    # 30.0 cm, 120 m
    "range-120m": _preset(slope_hz_per_s=10e12, sample_rate_hz=8e6, n_samples=400),
    # 60 cm to 320 m: the paper's nominal pair (60 cm x 512 = 307 m) ignores the IF
    # filter, which passes only 0.9 fs; to keep beat signals of targets out to 320 m in
    # the pass band (the paper's 305 m car), the bins widen to 69.7 cm (356.9 m
    # full-band range, 321 m in the IF pass band).
    "range-320m": _preset(slope_hz_per_s=4.2e12, sample_rate_hz=10e6, n_samples=512),
}
"""Named configurations: TI's default cascade profile and the paper's range buckets."""


def preset(name: str) -> RadarConfig:
    """Return the preset called ``name`` (see :data:`PRESETS`)."""
    if name not in PRESETS:
        raise InputError(None, "radar preset", expected=" | ".join(PRESETS), found=name)
    return PRESETS[name]


# --- mmWave Studio JSON -------------------------------------------------------------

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
