""":class:`PipelineOptions`, the choices of one :func:`run_pipeline` call, and
``_Target``, one object of interest with its angular span and contour.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...types import Instance
from ..confidence import (
    ConfidenceModel,
)
from ..contour import Contour
from ..geometry import AngularSpan
from ..weak import WeakBounds


@dataclass(frozen=True)
class PipelineOptions:
    """Options of :func:`run_pipeline` (defaults are the measured best, notes/fusion.md).

    Parameters
    ----------
    object_ids : tuple of int, optional
        Instances to range; default every car / person / stop sign. Each is ranged as
        if it were the only one (the others are clutter to it), so an object's result
        does not depend on which others are ranged.
    coherent : bool
        Coherent matched filter (trusts monocular relative phases) or non-coherent.
    cancel_clutter : bool
        Run the Sec. 5.2 cancellation outside the angles of interest.
    use_weak_bounds : bool
        Cancel in-span reflectors above the class bound (Sec. 5.3).
    weak_bounds : WeakBounds, optional
        Bounds table; default the shipped one.
    min_depth_m, max_depth_m : float
        Depth search interval (default max: 98 % of the radar's maximum range).
    fov_deg : float
        Half-width of the radar's azimuth field of view (MMWCAS antennas: about +-60
        degrees, TI MMWCAS-RF-EVM user guide); spans fully outside are ``out_of_fov``.
    max_contour_points : int
        Contour thinned to this many points (the 86-element array resolves 1.4 degrees;
        a car at 5 m spans ~50 degrees, so 120 points oversample every beam).
    detection_threshold : float
        Robust z-score of P(d*) over P's median required for ``ok``.
    mono_window : (float, float) or None
        The depth search is limited to ``[lo, hi] x`` the contour's monocular reference
        depth. Monocular absolute errors reach ~33 % (AdaBins: 19.5 m at 60 m, paper
        Sec. 4) and ~45 % in the simulator's error model; (0.4, 2.5) leaves margin both
        ways while excluding the ground and near clutter a few metres from the radar,
        which otherwise out-shine a person at 50 m by 1/R^4. ``None``: search
        everything, as Algorithm 1 literally does.
    radar_only : bool
        Force the radar-only mode (paper Sec. 7.2) even when the camera is usable.
    size_prior : bool
        Also bound the depth search by the object's class and its mask's azimuth span
        (:func:`metamoran.fusion.size_prior.span_depth_bounds_m`): the window's near end
        is raised to the size floor (whole masks only) and its far end extended to the
        size ceiling where the monocular window stops short of it (monocular networks
        underestimate far objects by 2-4x often enough to lose them; notes/
        fusion-accuracy.md, Session 6).
    class_consistency : bool
        Set aside P(d) peaks whose in-span strength is above the class bound or (for an
        object whose mask is not cut by an occluder) more than 20 dB below it
        (:mod:`metamoran.fusion.consistency`, Sec. 5.3) before the peak choice; needs
        the weak bounds.
    span_concentration : bool
        Set aside P(d) peaks whose return is no stronger inside the object's span than
        just outside it (:mod:`metamoran.fusion.concentration`: a wall, a fence, a
        cart beside the object, a cancelled reflector's residue) before the peak
        choice, when a peak concentrated in the span remains.
    moving_frames : int
        Consecutive frames, from the processed one, that the moving-object detector
        integrates (:func:`metamoran.fusion.moving.detect_moving`: with more than one,
        its frame-integrating detector adds slow movers too weak for one frame). The
        capture must hold them. Default 1: one frame, standard Doppler processing (the
        paper does not say it integrated more).
    confidence_model : ConfidenceModel, optional
        Model of each object's ``confidence`` (:mod:`metamoran.fusion.confidence`: the
        probability that its depth is within 2 m of the truth). Default: the shipped
        ``depth_confidence.json``; without it, a logistic of the z-score.
    """

    object_ids: tuple[int, ...] | None = None
    coherent: bool = False
    cancel_clutter: bool = True
    use_weak_bounds: bool = True
    weak_bounds: WeakBounds | None = None
    min_depth_m: float = 1.0
    max_depth_m: float | None = None
    fov_deg: float = 60.0
    max_contour_points: int = 120
    detection_threshold: float = 6.0
    mono_window: tuple[float, float] | None = (0.4, 2.5)
    radar_only: bool = False
    class_consistency: bool = True
    size_prior: bool = True
    span_concentration: bool = True
    moving_frames: int = 1
    confidence_model: ConfidenceModel | None = None

    def __post_init__(self) -> None:
        if isinstance(self.moving_frames, bool) or not isinstance(
                self.moving_frames, int | np.integer) or self.moving_frames < 1:
            raise ValueError(f"moving_frames: expected an integer >= 1, found "
                             f"{self.moving_frames!r}")


@dataclass
class _Target:
    instance: Instance
    span: AngularSpan
    contour: Contour | None
    in_fov: bool

