"""Radar link budget of the simulated MMWCAS: TX power, element pattern, noise, ADC scale.

Everything that turns "a scatterer of RCS sigma at distances R_t, R_r" into ADC counts
lives here, as one :class:`LinkBudget` record of datasheet-class figures (each field's
source is in its docstring) and small pure functions of it.

The chain modelled (per virtual channel, per scatterer; REFERENCE.md §1):

    P_r = P_t G_t(theta_t) G_r(theta_r) lambda^2 sigma / ((4 pi)^3 R_t^2 R_r^2)   [W]
    noise power per complex sample  N = k T0 F fs                                   [W]

(radar equation for a bistatic TX/RX pair; thermal noise kTB with the noise figure F and
B = fs, the complex sample rate). Both are referred to the antenna port (50 ohm); the
receiver's power gain ``rx_gain_db`` then maps port voltage to ADC input voltage, and an
ADC full scale of ``adc_full_scale_v`` peak maps to 2**15 - 1 counts (see
:func:`counts_per_sqrt_watt`).

References
----------
M. Skolnik, *Radar Handbook*, 3rd ed., ch. 1 (radar equation, kT0 F B noise).
TI AWR2243 datasheet (SWRS223): 12-13 dBm TX power, 12-14 dB RX noise figure,
RX gain 24-48 dB; MMWCAS-RF-EVM user guide: ~10 dBi patch-array elements.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..constants import BOLTZMANN_J_PER_K, REFERENCE_TEMPERATURE_K

__all__ = [
    "LinkBudget",
    "DEFAULT_LINK_BUDGET",
    "element_gain_linear",
    "noise_power_w",
    "counts_per_sqrt_watt",
    "noise_std_counts",
    "radar_equation_amplitude_sqrt_w",
]

_ADC_FULL_SCALE_COUNTS = 2**15 - 1
"""Largest int16 word: the ADC's 16-bit output format (REFERENCE.md §1)."""


@dataclass(frozen=True)
class LinkBudget:
    """Datasheet-class link-budget figures of one AWR2243 channel.

    Parameters
    ----------
    tx_power_dbm : float
        Power of one TX at its antenna port (AWR2243 datasheet: 12-13 dBm; 12 dBm used).
    noise_figure_db : float
        Receiver noise figure (AWR2243 datasheet: 12-14 dB at 76-81 GHz; 13 dB used).
    element_gain_dbi : float
        Peak gain of one TX or RX patch-array element (MMWCAS-RF-EVM: ~10 dBi).
    azimuth_beamwidth_deg, elevation_beamwidth_deg : float
        Half-power beamwidths of an element, 80 deg and 32 deg. They follow from the
        10 dBi gain with the usual estimate G = 26000 / (theta_az theta_el) (Balanis,
        *Antenna Theory*, eq. 2-27 for practical antennas): 26000 / (80 x 32) = 10.2.
    system_loss_db : float
        Two-way losses not in the radar equation: radome/PCB feed losses of ~1 dB each
        way and ~1 dB implementation loss (TI mmWave SDK sensing-estimator default
        "system loss" of 3 dB).
    adc_full_scale_v : float
        Peak voltage at the ADC input that maps to 2**15 - 1 counts. 1 V is an assumption
        (TI does not publish the AWR2243 ADC reference); with 48 dB RX gain it puts the
        thermal floor at ~47 counts rms for 8 Msps, the order of magnitude seen in real
        MMWCAS captures, and clips a 1 m^2 target closer than ~1.5 m.
    load_ohm : float
        Reference impedance for power-to-voltage conversion (50 ohm).
    temperature_k : float
        Noise temperature T0 of the noise figure (290 K, IEEE Std 100).
    """

    tx_power_dbm: float = 12.0
    noise_figure_db: float = 13.0
    element_gain_dbi: float = 10.0
    azimuth_beamwidth_deg: float = 80.0
    elevation_beamwidth_deg: float = 32.0
    system_loss_db: float = 3.0
    adc_full_scale_v: float = 1.0
    load_ohm: float = 50.0
    temperature_k: float = REFERENCE_TEMPERATURE_K

    @property
    def tx_power_w(self) -> float:
        """TX power in watts."""
        return 10.0 ** (self.tx_power_dbm / 10.0) * 1e-3

    @property
    def noise_factor(self) -> float:
        """Noise factor F (linear) from :attr:`noise_figure_db`."""
        return 10.0 ** (self.noise_figure_db / 10.0)


DEFAULT_LINK_BUDGET = LinkBudget()
"""The figures used by the simulator unless a scenario overrides them."""


def _cos_power_exponent(beamwidth_deg: float) -> float:
    """Exponent q of a cos^q power pattern whose half-power full width is ``beamwidth_deg``."""
    half_rad = np.deg2rad(beamwidth_deg) / 2.0
    return float(np.log(0.5) / np.log(np.cos(half_rad)))


def element_gain_linear(
    directions: np.ndarray, budget: LinkBudget = DEFAULT_LINK_BUDGET
) -> np.ndarray:
    """Power gain of one element towards unit ``directions`` (..., 3) in the radar frame.

    Parameters
    ----------
    directions : ndarray, shape (..., 3)
        Unit vectors from the element to the far point (x right, y boresight, z up).
    budget : LinkBudget
        Peak gain and beamwidths.

    Returns
    -------
    ndarray, shape (...)
        ``G0 cos(az)^q_az cos(el)^q_el``, zero behind the board (y <= 0).

    Notes
    -----
    A separable cos^q model of a patch-array element; q is set so that each principal
    plane has the half-power beamwidth of ``budget`` (Balanis, *Antenna Theory*,
    Sec. 2.5, cosine-power patterns).
    """
    directions = np.asarray(directions, dtype=float)
    x, y = directions[..., 0], directions[..., 1]
    horizontal = np.hypot(x, y)
    with np.errstate(invalid="ignore", divide="ignore"):
        cos_az = np.where(horizontal > 0, y / np.maximum(horizontal, 1e-300), 0.0)
    cos_el = horizontal  # cos(el) for a unit vector
    q_az = _cos_power_exponent(budget.azimuth_beamwidth_deg)
    q_el = _cos_power_exponent(budget.elevation_beamwidth_deg)
    peak = 10.0 ** (budget.element_gain_dbi / 10.0)
    gain = peak * np.clip(cos_az, 0.0, None) ** q_az * np.clip(cos_el, 0.0, None) ** q_el
    return np.where(y > 0, gain, 0.0)


def noise_power_w(sample_rate_hz: float, budget: LinkBudget = DEFAULT_LINK_BUDGET) -> float:
    """Thermal noise power per complex sample, k T0 F B with B = ``sample_rate_hz`` (W).

    Complex (I/Q) sampling at fs passes a noise bandwidth of fs (Skolnik, ch. 1).
    """
    return BOLTZMANN_J_PER_K * budget.temperature_k * budget.noise_factor * sample_rate_hz


def counts_per_sqrt_watt(rx_gain_db: float, budget: LinkBudget = DEFAULT_LINK_BUDGET) -> float:
    """ADC counts per sqrt(watt) of complex-envelope power at the antenna port.

    A complex envelope of power P (W) into ``load_ohm`` has rms voltage sqrt(P R); the
    receiver's power gain ``rx_gain_db`` multiplies the voltage by 10**(G/20); the ADC maps
    ``adc_full_scale_v`` to 2**15 - 1 counts.
    """
    volts_per_sqrt_watt = np.sqrt(budget.load_ohm) * 10.0 ** (rx_gain_db / 20.0)
    return float(volts_per_sqrt_watt * _ADC_FULL_SCALE_COUNTS / budget.adc_full_scale_v)


def noise_std_counts(
    sample_rate_hz: float, rx_gain_db: float, budget: LinkBudget = DEFAULT_LINK_BUDGET
) -> float:
    """Rms of the complex thermal noise in ADC counts (sqrt(E|n|^2), both rails together)."""
    return float(np.sqrt(noise_power_w(sample_rate_hz, budget))
                 * counts_per_sqrt_watt(rx_gain_db, budget))


def radar_equation_amplitude_sqrt_w(
    *,
    wavelength_m: float,
    range_tx_m: np.ndarray,
    range_rx_m: np.ndarray,
    gain_tx: np.ndarray,
    gain_rx: np.ndarray,
    budget: LinkBudget = DEFAULT_LINK_BUDGET,
) -> np.ndarray:
    """sqrt(P_r / sigma): received amplitude per sqrt(m^2) of RCS, in sqrt(W)/m.

    Parameters
    ----------
    wavelength_m : float
        Carrier wavelength.
    range_tx_m, range_rx_m : ndarray
        TX -> scatterer and scatterer -> RX distances (broadcastable).
    gain_tx, gain_rx : ndarray
        Linear element power gains towards the scatterer (:func:`element_gain_linear`).
    budget : LinkBudget
        TX power and system loss.

    Returns
    -------
    ndarray
        ``sqrt(P_t G_t G_r lambda^2 / ((4 pi)^3 L)) / (R_t R_r)``; multiply by the complex
        sqrt-RCS of a scatterer to get its complex amplitude in sqrt(W).
    """
    loss = 10.0 ** (budget.system_loss_db / 10.0)
    constant = budget.tx_power_w * wavelength_m**2 / ((4.0 * np.pi) ** 3 * loss)
    return np.sqrt(constant * gain_tx * gain_rx) / (range_tx_m * range_rx_m)
