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
from dataclasses import dataclass, field, replace
from os import PathLike
from pathlib import Path

from ..constants import SPEED_OF_LIGHT_M_PER_S
from ..errors import InputError
from ..io.json_fields import is_finite_number, read_json_object

__all__ = ["RadarConfig", "PRESETS", "preset", "read_mmwave_json", "IF_PASSBAND_FRACTION"]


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


def read_mmwave_json(path: str | PathLike) -> RadarConfig:
    """Read a TI mmWave Studio ``*.mmwave.json`` cascade configuration.

    Parameters
    ----------
    path : path-like
        The JSON file mmWave Studio writes beside a capture.

    Returns
    -------
    RadarConfig
        The profile of the first device (all cascade devices share it) and the TDM
        order derived from every device's chirp table: chirp ``k`` is sent by the TX
        whose bit is set in ``txEnable`` of device ``i``'s chirp ``k``, TX index
        ``3 i + bit`` (dev1 = master TX1-3, ..., dev4 = slave3 TX10-12).

    Notes
    -----
    Field names are those listed in REFERENCE.md §1. ``rxGain_dB`` may be written as a
    hex string by some mmWave Studio versions; both forms are accepted.
    """
    path = Path(path)
    doc = read_json_object(path, "mmWave Studio configuration")
    devices = _get(doc, path, "mmWaveDevices", list)
    if not devices:
        raise InputError(path, "mmWaveDevices", expected="at least one device", found="[]")
    rf = _get(devices[0], path, "mmWaveDevices[0].rfConfig", dict, key="rfConfig")
    profiles = _get(rf, path, "rfConfig.rlProfiles", list, key="rlProfiles")
    if not profiles:
        raise InputError(path, "rfConfig.rlProfiles", expected="one profile", found="[]")
    prof = _get(profiles[0], path, "rlProfiles[0].rlProfileCfg_t", dict, key="rlProfileCfg_t")
    frame = _get(rf, path, "rfConfig.rlFrameCfg_t", dict, key="rlFrameCfg_t")

    def num(mapping: dict, key: str, where: str) -> float:
        value = mapping.get(key)
        if isinstance(value, str):
            try:
                return float(int(value, 16)) if value.lower().startswith("0x") else float(value)
            except ValueError:
                pass
        if isinstance(value, int | float) and not isinstance(value, bool):
            return float(value)
        raise InputError(path, f"{where}.{key}", expected="number", found=value)

    pwhere, fwhere = "rlProfileCfg_t", "rlFrameCfg_t"
    chirp_start = int(num(frame, "chirpStartIdx", fwhere))
    chirp_end = int(num(frame, "chirpEndIdx", fwhere))
    tx_order = _tx_order_from_devices(devices, path, chirp_start, chirp_end)
    fmt = devices[0].get("rawDataCaptureConfig", {}).get("rlDevDataFmtCfg_t", {})
    try:
        return RadarConfig(
            start_freq_hz=num(prof, "startFreqConst_GHz", pwhere) * 1e9,
            slope_hz_per_s=num(prof, "freqSlopeConst_MHz_usec", pwhere) * 1e12,
            sample_rate_hz=num(prof, "digOutSampleRate", pwhere) * 1e3,
            n_samples=int(num(prof, "numAdcSamples", pwhere)),
            n_loops=int(num(frame, "numLoops", fwhere)),
            idle_time_s=num(prof, "idleTimeConst_usec", pwhere) / 1e6,
            adc_start_time_s=num(prof, "adcStartTimeConst_usec", pwhere) / 1e6,
            ramp_end_time_s=num(prof, "rampEndTime_usec", pwhere) / 1e6,
            frame_period_s=num(frame, "framePeriodicity_msec", fwhere) / 1e3,
            tx_order=tx_order,
            rx_gain_db=num(prof, "rxGain_dB", pwhere) if "rxGain_dB" in prof else 48.0,
            n_frames=int(num(frame, "numFrames", fwhere)) if "numFrames" in frame else 0,
            iq_swap=bool(int(fmt.get("iqSwapSel", 0) or 0)),
        )
    except InputError as exc:
        raise InputError(path, exc.what, expected=exc.expected, found=exc.found) from None


def _get(mapping: object, path: Path, where: str, kind: type, *, key: str | None = None):
    key = key or where
    if not isinstance(mapping, dict) or key not in mapping:
        raise InputError(path, where, expected="present", found="missing")
    value = mapping[key]
    if not isinstance(value, kind):
        raise InputError(path, where, expected=kind.__name__, found=type(value).__name__)
    return value


def _tx_order_from_devices(
    devices: list, path: Path, chirp_start: int, chirp_end: int
) -> tuple[int, ...]:
    """TX index (0-based, 3 per device) that sends each chirp slot of the frame."""
    order = []
    for slot in range(chirp_start, chirp_end + 1):
        sender = None
        for dev_index, device in enumerate(devices):
            chirps = device.get("rfConfig", {}).get("rlChirps", [])
            for entry in chirps:
                cfg = entry.get("rlChirpCfg_t", {}) if isinstance(entry, dict) else {}
                lo, hi = int(cfg.get("chirpStartIdx", -1)), int(cfg.get("chirpEndIdx", -1))
                if lo <= slot <= hi:
                    mask = cfg.get("txEnable", 0)
                    mask = int(mask, 16) if isinstance(mask, str) else int(mask)
                    for bit in range(3):
                        if mask >> bit & 1:
                            if sender is not None:
                                raise InputError(
                                    path, f"chirp {slot} txEnable",
                                    expected="one TX per chirp (TDM)", found="several",
                                )
                            sender = 3 * dev_index + bit
        if sender is None:
            raise InputError(path, f"chirp {slot} txEnable", expected="one TX", found="none")
        order.append(sender)
    return tuple(order)
