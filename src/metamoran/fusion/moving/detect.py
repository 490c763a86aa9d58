"""The moving-object detector: :func:`detect_moving` and its map :func:`detection_map`.

Both detectors (coherent and Doppler-integrating) on the beamformed range-Doppler data
of one frame, merged (paper Sec. 5.3 and Sec. 10.2); given consecutive frames, the
frame-integrating detector (:mod:`.frames`) adds what they miss.
"""

from __future__ import annotations

import numpy as np

from ...radar.array import AntennaArray
from ...radar.cfar import CfarResult, find_peaks, max_exponential_sum_threshold
from ...radar.config import RadarConfig
from ...radar.processing import doppler_velocities_mps, range_bin_to_m
from .beams import _beam_noise_power, _beam_powers
from .coherent import _allowed_cells, _reject_sidelobes
from .frames import MAX_MOVER_SPEED_MPS, _detect_frame_integrated, _frame_integrated_threshold
from .integrated import _detect_integrated, _gait_window_bins, _n_windows, _unexplained
from .measure import _measure_detection
from .record import MovingDetection
from .spectrum import _check_cube, _check_frames, _doppler_row, _moving_spectrum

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
    Given several consecutive frames, both run on the first and a third,
    frame-integrating detector adds the weak movers that only the frames together show.

    Parameters
    ----------
    cube : ndarray, complex, shape (loops, tx, rx, samples) or (frames, loops, tx, rx, samples)
        One frame, TX in TX-id order (``Capture.radar_cube()``), or consecutive frames
        starting with the processed one (``Capture.radar_cubes(n)``).
    config : RadarConfig
        Chirp and TDM schedule of the frame.
    array : AntennaArray
        Antenna positions (TX-id and RX device order, as the cube).
    false_alarms_per_frame : float
        Bound on the expected number of noise-only false alarms per frame of *each*
        detector (union bound over every cell, beam and aliasing integer; see Notes), so
        at most twice this for the merged list (three times with several frames).
        Sets every threshold.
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
        coherent detection explains (``doppler_integrated=True``), strongest first, then
        (several frames) the frame-integrated ones that neither explains
        (``frames_integrated > 1``), strongest first. Ranges are at the first frame.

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
    ``~2 gait_half_width_mps`` of radial velocity (paper Sec. 5.3 processes
    range-Doppler; a walker is a distributed Doppler target), so no single cell may be
    above ``tau_c``. The normalised per-beam powers are summed over a circular window of
    ``K`` Doppler bins (the whole axis when the window exceeds it), the best (window,
    beam) kept per range bin and compared with ``tau_i`` such that the sum of ``K``
    independent maxima of ``L`` exponentials exceeds it with probability
    ``false_alarms_per_frame / (n_windows n_range n_beams)``. Its detections give
    range and azimuth from the integrated map (parabolic), the velocity of the
    strongest Doppler bin in the window (aliasing resolved there) and elevation 0; the
    SNR is the integrated signal energy over ``N sigma^2``.

    *Frame-integrating detector* (``F > 1`` frames, :mod:`.frames`): per frame, range bin
    and beam the largest normalised power over the open Doppler rows and aliasing
    integers (a maximum of ``L n_open`` independent Exp(1) under noise, whatever the
    mover's Doppler does between frames), summed over the ``F`` frames, the best beam
    kept per range bin and compared with ``tau_f`` such that the sum of ``F`` such maxima
    exceeds it with probability ``false_alarms_per_frame / (n_range n_beams)``. Each
    frame is normalised by its own noise. Detections within the beam of a coherent or
    Doppler-integrated one and within the range it can have covered by the last frame
    (:data:`~metamoran.fusion.moving.frames.MAX_MOVER_SPEED_MPS` times the frames' span,
    plus 2 bins; its velocity is aliased) are set aside as its own. At 0.01 false alarms
    per frame ``tau_f`` is 15.1 dB for two frames of ``PRESETS["range-320m"]`` (12.1 dB
    a frame; 17.0 dB for four, 11.0 dB a frame) against 13.6 dB for the coherent cell:
    a steady target needs about 1.5 dB less in each of two frames, 2.6 dB less in each
    of four.

    Per coherent detection: the aliasing integer (:func:`_resolve_alias`), the TDM
    correction (:func:`metamoran.radar.processing.compensate_tdm_doppler`), FFT
    beamforming over the azimuth ULA and an elevation search over all channels. Ranges
    are corrected for the Doppler shift of the beat frequency,
    ``R = c (f_beat - 2 v / lambda) / (2 S)``, i.e. ``R_measured - v f0 / S``.

    References
    ----------
    Paper Sec. 5.3 and Sec. 10.2; REFERENCE.md §1 (duplicated virtual positions);
    Richards, *Fundamentals of Radar Signal Processing*, Sec. 6.3 (non-coherent
    integration); van Dorp and Groen, "Human walking estimation with radar", IEE Proc.
    Radar Sonar Navig. 150(5), 2003 (limb velocities of a walker).
    """
    if not 0.0 < false_alarms_per_frame < 1.0:
        raise ValueError(f"false_alarms_per_frame must be in (0, 1), got {false_alarms_per_frame}")
    frames = _check_frames(cube, config, array)
    n_alias = len(config.tx_order)
    # FFT order along Doppler (zero velocity at index 0); rows by _doppler_row
    spectrum, powers, beam_noise = _normalised_powers(
        frames[0], config, array, range_window=range_window, doppler_window=doppler_window)
    n_doppler, n_tx, n_rx, n_range = spectrum.shape
    noise_per_channel = beam_noise / (n_tx * n_rx)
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
    if len(frames) > 1 and len(detections) < max_detections:
        spectra, frame_powers = [spectrum], [powers]
        for frame in frames[1:]:
            more_spectrum, more_powers, _ = _normalised_powers(
                frame, config, array, range_window=range_window, doppler_window=doppler_window)
            spectra.append(more_spectrum)
            frame_powers.append(more_powers)
        n_open = int(allowed.any(axis=1).sum())
        integrated = _detect_frame_integrated(
            frame_powers, spectra, allowed, config, array,
            tau=_frame_integrated_threshold(
                false_alarms_per_frame / (int(allowed.any(axis=0).sum()) * n_beams),
                n_frames=len(frames), n_hypotheses=n_alias * n_open,
            ),
            n_alias=n_alias, resolve_ambiguity=resolve_ambiguity,
        )
        reach_m = tuple(MAX_MOVER_SPEED_MPS * f * config.frame_period_s
                        for f in range(len(frames)))
        detections += _unexplained(integrated, detections, config, array, n_range,
                                   reach_m=reach_m)[: max_detections - len(detections)]
    return detections


def _normalised_powers(cube: np.ndarray, config: RadarConfig, array: AntennaArray, *,
                       range_window: str | None, doppler_window: str | None):
    """Spectrum (FFT order), beam powers over one beam's noise (fftshifted) and that noise
    (range,) of one checked frame."""
    spectrum = _moving_spectrum(cube, range_window=range_window, doppler_window=doppler_window)
    powers = _beam_powers(spectrum, config, array, fft_order=True)  # (doppler, range, beam)
    beam_noise = _beam_noise_power(powers, len(config.tx_order))  # noise of one hypothesis
    # a range bin whose moving rows are all exactly zero (a frame the recorder lost, left
    # zero) holds nothing to detect: its powers become 0, not 0 / 0
    divisor = np.where(beam_noise > 0, beam_noise, np.inf).astype(np.float32)
    powers /= divisor[None, :, None]
    return spectrum, powers, beam_noise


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
