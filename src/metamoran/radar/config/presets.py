"""Named configurations (:data:`PRESETS`, :func:`preset`): TI's default cascade profile and
the paper's four range buckets (Sec. 8, 10.1-10.2).
"""

from __future__ import annotations

import math

from ...errors import InputError
from .radar_config import RadarConfig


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
    # Paper Sec. 8, 10.1-10.2: the four range/resolution buckets, at most 512 complex samples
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
