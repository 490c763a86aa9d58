"""The moving-object detector: :func:`detect_moving` and its map :func:`detection_map`.

Both detectors (coherent and Doppler-integrating) on the beamformed range-Doppler data
of one frame, merged (paper Sec. 4.3 and Sec. 8.2).
"""

from __future__ import annotations

import numpy as np

from ...radar.array import AntennaArray
from ...radar.cfar import CfarResult, find_peaks, max_exponential_sum_threshold
from ...radar.config import RadarConfig
from ...radar.processing import doppler_velocities_mps, range_bin_to_m
from .beams import _beam_noise_power, _beam_powers
from .coherent import _allowed_cells, _reject_sidelobes
from .integrated import _detect_integrated, _gait_window_bins, _n_windows, _unexplained
from .measure import _measure_detection
from .record import MovingDetection
from .spectrum import _check_cube, _doppler_row, _moving_spectrum

__all__ = ["GAIT_HALF_WIDTH_MPS", "detect_moving", "detection_map"]


GAIT_HALF_WIDTH_MPS = 1.5
"""Half-width of a walker's radial-velocity spread around the torso, m/s.

Source: van Dorp and Groen, "Human walking estimation with radar", IEE Proc. Radar
Sonar Navig. 150(5), 2003: at 1.4 m/s walking the torso oscillates by about +-0.2 m/s
and the legs swing from 0 to about 2.5 times the torso speed, so the limbs' return
spreads about +-1.5 m/s around the torso's Doppler (issue 5 brief).
"""


def detect_moving(
    cube: np.ndarray,
    config: RadarConfig,
    array: AntennaArray,
    *,
    false_alarms_per_frame: float = 0.01,
    threshold_db: float | None = None,
    integrate_doppler: bool = True,
    gait_half_width_mps: float = GAIT_HALF_WIDTH_MPS,
    min_range_m: float = 1.0,
    zero_doppler_guard_bins: int = 0,
    max_detections: int = 32,
    resolve_ambiguity: bool = True,
    azimuth_oversample: int = 8,
    range_window: str | None = "boxcar",
    doppler_window: str | None = "boxcar",
) -> list[MovingDetection]:
    """Detect moving reflectors in one frame and estimate their range, angle and speed.

    Two detectors run on the same beamformed range-Doppler data and their detections
    are merged: a coherent one (one Doppler cell, for point-like movers such as cars)
    and a Doppler-integrating one (for Doppler-spread movers such as walking people).

    Parameters
    ----------
    cube : ndarray, complex, shape (loops, tx, rx, samples)
        One frame, TX in TX-id order (``Capture.radar_cube()``).
    config : RadarConfig
        Chirp and TDM schedule of the frame.
    array : AntennaArray
        Antenna positions (TX-id and RX device order, as the cube).
    false_alarms_per_frame : float
        Bound on the expected number of noise-only false alarms per frame of *each*
        detector (union bound over every cell, beam and aliasing integer; see Notes), so
        at most twice this for the merged list. Sets both thresholds.
    threshold_db : float, optional
        Fixed threshold of the coherent detector instead, in dB over the per-beam noise
        power (i.e. on ``SNR + 1``).
    integrate_doppler : bool
        Also run the Doppler-integrating detector (default).
    gait_half_width_mps : float
        Half-width of its Doppler window, radial m/s (:data:`GAIT_HALF_WIDTH_MPS`);
        clipped to the unambiguous Doppler span.
    min_range_m : float
        Detections nearer than this are dropped (DC leakage, TX-RX coupling).
    zero_doppler_guard_bins : int
        Doppler bins either side of the zero-velocity bin left out of detection
        (the zero bin itself is always left out: with the rectangular Doppler window
        it is exactly zero after static-clutter removal). Default 0: a mover whose
        aliased velocity is within a bin of zero (a TDM blind speed, e.g. 5.2 m/s
        with ``PRESETS["range-120m"]``) is still seen in the neighbouring bin. Use 1
        on real captures with wind-blown clutter residue.
    max_detections : int
        At most this many detections, strongest first.
    resolve_ambiguity : bool
        Resolve the Doppler aliasing integer from the duplicated virtual positions
        (default). ``False`` keeps the measured (aliased) velocity, i.e. ``m = 0``.
    azimuth_oversample : int
        Zero-padding factor of the azimuth FFT over the virtual ULA before the
        parabolic refinement.
    range_window, doppler_window : str or None
        Windows of the range and Doppler FFTs (:func:`metamoran.radar.processing.window_weights`).
        Rectangular by default: static clutter is removed before the FFTs, so their
        sidelobes only matter around the movers themselves (handled by
        :func:`_reject_sidelobes`), and a Hann window would cost 1.76 dB of SNR in each.

    Returns
    -------
    list of MovingDetection
        Coherent detections strongest first, then the Doppler-integrated ones that no
        coherent detection explains (``doppler_integrated=True``), strongest first.

    Notes
    -----
    Range FFT, static-clutter removal (the mean over loops, which removes exactly what
    does not change within the frame) and Doppler FFT (:mod:`metamoran.radar.processing`).
    For every (Doppler, range) cell and azimuth beam :func:`_beam_powers` keeps the
    largest beamformed power over the aliasing integers ``m`` (TDM phase corrected per
    hypothesis, all 192 channels at their azimuth positions); under noise alone each of
    these ``L = n_slots`` hypotheses is an independent exponential variable of mean
    ``N sigma^2(range)`` (``N`` channels; estimated by :func:`_beam_noise_power`).

    *Coherent detector*: a cell is detected when its largest beam power over
    ``N sigma^2`` exceeds ``tau_c``, with ``n_cells n_beams P(max of L Exp(1) > tau_c)
    = false_alarms_per_frame`` (:func:`metamoran.radar.cfar.max_exponential_sum_threshold`
    with ``K = 1``), then local maxima, sub-bin interpolation, sidelobe rejection.
    This replaces the previous fixed 5 dB over a CA-CFAR estimate of the beam-max map
    (about 13.9 dB over ``N sigma^2``): ``tau_c`` is 13.5 dB for ``PRESETS["range-320m"]``
    at 0.01 false alarms per frame.

    *Doppler-integrating detector*: a walking person's limbs spread its return over
    ``~2 gait_half_width_mps`` of radial velocity (paper Sec. 4.3 processes
    range-Doppler; a walker is a distributed Doppler target), so no single cell may be
    above ``tau_c``. The normalised per-beam powers are summed over a circular window of
    ``K`` Doppler bins (the whole axis when the window exceeds it), the best (window,
    beam) kept per range bin and compared with ``tau_i`` such that the sum of ``K``
    independent maxima of ``L`` exponentials exceeds it with probability
    ``false_alarms_per_frame / (n_windows n_range n_beams)``. Its detections give
    range and azimuth from the integrated map (parabolic), the velocity of the
    strongest Doppler bin in the window (aliasing resolved there) and elevation 0; the
    SNR is the integrated signal energy over ``N sigma^2``.

    Per coherent detection: the aliasing integer (:func:`_resolve_alias`), the TDM
    correction (:func:`metamoran.radar.processing.compensate_tdm_doppler`), FFT
    beamforming over the azimuth ULA and an elevation search over all channels. Ranges
    are corrected for the Doppler shift of the beat frequency,
    ``R = c (f_beat - 2 v / lambda) / (2 S)``, i.e. ``R_measured - v f0 / S``.

    References
    ----------
    Paper Sec. 4.3 and Sec. 8.2; REFERENCE.md §1 (duplicated virtual positions);
    Richards, *Fundamentals of Radar Signal Processing*, Sec. 6.3 (non-coherent
    integration); van Dorp and Groen, "Human walking estimation with radar", IEE Proc.
    Radar Sonar Navig. 150(5), 2003 (limb velocities of a walker).
    """
    if not 0.0 < false_alarms_per_frame < 1.0:
        raise ValueError(f"false_alarms_per_frame must be in (0, 1), got {false_alarms_per_frame}")
    cube = _check_cube(cube, config, array)
    # FFT order along Doppler (zero velocity at index 0); rows by _doppler_row
    spectrum = _moving_spectrum(cube, range_window=range_window, doppler_window=doppler_window)
    n_doppler, n_tx, n_rx, n_range = spectrum.shape
    n_alias = len(config.tx_order)
    powers = _beam_powers(spectrum, config, array, fft_order=True)  # (doppler, range, beam)
    beam_noise = _beam_noise_power(powers, n_alias)  # (range,) noise of one hypothesis
    noise_per_channel = beam_noise / (n_tx * n_rx)
    powers /= beam_noise[None, :, None].astype(np.float32)
    allowed = _allowed_cells(
        (n_doppler, n_range), config,
        min_range_m=min_range_m, zero_doppler_guard_bins=zero_doppler_guard_bins,
    )
    n_beams = powers.shape[-1]
    if threshold_db is None:
        tau_c = max_exponential_sum_threshold(
            false_alarms_per_frame / (int(allowed.sum()) * n_beams), n_max=n_alias
        )
    else:
        tau_c = 10.0 ** (threshold_db / 10.0)
    coherent_map = powers.max(axis=-1)
    detected = (coherent_map > tau_c) & allowed
    cfar = CfarResult(
        detections=detected,
        noise_power=np.ones_like(coherent_map),
        threshold_power=np.full_like(coherent_map, tau_c),
        alpha=tau_c,
    )
    detections = []
    peaks = _reject_sidelobes(find_peaks(coherent_map, cfar), n_doppler, threshold=tau_c)
    for peak in peaks[:max_detections]:
        doppler_bin, range_bin = peak.index
        detections.append(
            _measure_detection(
                _doppler_row(spectrum, doppler_bin),
                peak.position,
                noise_per_channel[range_bin],
                config,
                array,
                resolve_ambiguity=resolve_ambiguity,
                azimuth_oversample=azimuth_oversample,
            )
        )
    detections.sort(key=lambda det: -det.snr_db)
    if integrate_doppler and len(detections) < max_detections:
        window_bins = _gait_window_bins(config, n_doppler, gait_half_width_mps)
        integrated = _detect_integrated(
            powers, allowed, spectrum, config, array,
            window_bins=window_bins,
            tau=max_exponential_sum_threshold(
                false_alarms_per_frame / (_n_windows(window_bins, n_doppler) * n_range * n_beams),
                n_integrated=window_bins, n_max=n_alias,
            ),
            resolve_ambiguity=resolve_ambiguity,
        )
        detections += _unexplained(integrated, detections, config, array, n_range)[
            : max_detections - len(detections)
        ]
    return detections


def detection_map(
    cube: np.ndarray,
    config: RadarConfig,
    array: AntennaArray,
    *,
    range_window: str | None = "boxcar",
    doppler_window: str | None = "boxcar",
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The coherent range-Doppler map that :func:`detect_moving` thresholds.

    Returns
    -------
    power : ndarray (n_loops, n_samples)
        Largest azimuth-beam power over the aliasing integers per (Doppler, range) cell,
        after static-clutter removal (see :func:`_beam_powers`), raw (not normalised).
    velocity_mps : ndarray (n_loops,)
        Measured (aliased) velocity of each row.
    range_m : ndarray (n_samples,)
        Range of each column (before the range-Doppler coupling correction).
    """
    cube = _check_cube(cube, config, array)
    spectrum = _moving_spectrum(cube, range_window=range_window, doppler_window=doppler_window)
    range_m = range_bin_to_m(np.arange(config.n_samples), config, config.n_samples)
    return (
        _beam_powers(spectrum, config, array, fft_order=True).max(axis=-1),
        doppler_velocities_mps(config, config.n_loops),
        range_m,
    )
