"""Moving objects to 320 m: Doppler detection with TDM-MIMO ambiguity resolution.

Static clutter (buildings, poles, parked cars) has zero radial velocity. Removing the
mean over the loops of a frame deletes it exactly, after which a 2-D range-Doppler
CFAR finds moving reflectors far weaker than the clutter (paper Sec. 5.3, "moving
objects", and Sec. 10.2, "Extremely Long Ranges": a car to 305 m, a stop sign to 298 m
and a person to 229 m, about 20 dB below the static clutter).

With 12 TDM chirps per loop the Doppler sampling period is the loop period and the
unambiguous radial velocity is only ``lambda / (4 T_loop)`` (about 1.35 m/s for
``PRESETS["range-320m"]``): every real car aliases. The true velocity is
``v = v_measured + 2 m v_max`` for an unknown integer ``m``. The TDM phase that a target
adds between the TX slots of one loop, ``4 pi v slot T_chirp / lambda``, depends on
``m`` (by ``2 pi m slot / n_slots``), so a wrong ``m`` leaves a phase error that
differs between TX. Virtual channels at the *same* position but fed by *different*
TX must have equal phase once the correction is right (REFERENCE.md §1: "Duplicated
positions can be used for Doppler-induced phase correction"). :func:`detect_moving`
tests every ``m`` and keeps the one with the most coherent duplicates, then corrects
the phases and estimates azimuth and elevation.

Modules
-------
One file per step of the moving-object chain (paper Sec. 5.3); this package re-exports
the public names, the private step helpers stay in their modules.

==============  =====================================================================
``detect``      :func:`detect_moving` (the coherent and the Doppler-integrating
                detectors on one frame, merged, and with consecutive frames the
                frame-integrating one) and :func:`detection_map` (the coherent map
                the CFAR thresholds); :data:`GAIT_HALF_WIDTH_MPS`
``spectrum``    cube checks; range FFT, static-clutter removal (the mean over loops)
                and Doppler FFT, in place and in FFT order (``_moving_spectrum``)
``beams``       azimuth beam powers per (Doppler, range) cell, the largest over the
                aliasing integers, each hypothesis TDM-MIMO phase compensated
                (``_beam_powers``, ``_tdm_correction``); noise power of one beam
                (``_beam_noise_power``) and of one channel
``coherent``    the coherent CFAR test's cells (off zero Doppler, beyond
                ``min_range_m``) and the range/Doppler sidelobe rejection of its peaks
``integrated``  the Doppler-integrating detector (walkers): windowed Doppler sums,
                their peaks and measurement, and the detections no coherent one
                explains
``frames``      the frame-integrating detector (slow movers too weak for one frame):
                per frame the largest beam power over Doppler, summed over frames,
                its threshold; :data:`MAX_MOVER_SPEED_MPS`
``measure``     per coherent detection: velocity, TDM correction, angles, SNR and the
                DTFT refinement of its range
``angles``      Doppler-alias resolution from the duplicated virtual positions,
                azimuth over the virtual ULA and the elevation search
``record``      :class:`MovingDetection`
``groups``      :func:`mover_groups`: which detections are one mover (a walker's limbs)
``output``      :func:`pan_tilt_rad` (zoom-camera cue), :func:`moving_to_json` (the
                ``moving`` list of ``result.json``, :data:`CAMERA_USEFUL_RANGE_M`) and
                the pipeline hook :func:`moving_objects` (association with the camera
                objects, :mod:`metamoran.fusion.association`)
``sweep``       :func:`sweep_detection_range` (detection rate, SNR and range error
                against range, the paper's Fig. "dop_longrange"), :class:`SweepCapture`,
                :class:`RangeSweep`, the default scenario simulator
``figures``     range-Doppler map and SNR-against-range figures; CLI
                ``python -m metamoran.fusion.moving.figures --out DIR`` (matplotlib;
                not imported by this package)
==============  =====================================================================

References
----------
Paper Sec. 5.3 (Doppler processing of moving objects, camera cueing) and Sec. 10.2.
TI, "MIMO Radar" (SWRA554), Sec. 3.2: TDM-MIMO Doppler-induced phase and its
compensation before angle estimation.
"""

from .detect import GAIT_HALF_WIDTH_MPS, detect_moving, detection_map
from .groups import mover_groups
from .output import CAMERA_USEFUL_RANGE_M, moving_objects, moving_to_json, pan_tilt_rad
from .record import MovingDetection
from .sweep import RangeSweep, SweepCapture, sweep_detection_range

__all__ = [
    "MovingDetection",
    "detect_moving",
    "detection_map",
    "mover_groups",
    "CAMERA_USEFUL_RANGE_M",
    "GAIT_HALF_WIDTH_MPS",
    "pan_tilt_rad",
    "moving_to_json",
    "moving_objects",
    "SweepCapture",
    "RangeSweep",
    "sweep_detection_range",
]
