""":class:`RadarConfig`: what the ADC samples depend on, every derived quantity a property
with its unit in its name, its JSON form (``to_dict`` / ``from_dict``), checked.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from os import PathLike

from ...constants import SPEED_OF_LIGHT_M_PER_S
from ...errors import InputError
from ...io.json_fields import is_finite_number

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
