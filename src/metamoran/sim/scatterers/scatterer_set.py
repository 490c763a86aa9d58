""":class:`ScattererSet`, what the radar model sees of an object (positions, complex
square-root RCS, velocity and sway), and :func:`concat_scatterers`.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class ScattererSet:
    """Point scattering centres seen by a radar at the origin.

    Parameters
    ----------
    positions_m : ndarray, shape (N, 3)
        Positions at time 0 (the start of the capture's first frame), radar frame.
    sqrt_rcs_m : ndarray of complex, shape (N,)
        Complex square root of the RCS towards the radar, sqrt(m^2).
    velocities_mps : ndarray, shape (N, 3)
        Mean velocity of each centre (constant over the capture unless it sways).
    sway_m : ndarray, shape (N, 3), optional
        Amplitude vector ``a`` of a periodic displacement about the uniform motion (a
        walker's swinging limbs, :func:`metamoran.sim.objects.make_person`); zero: none.
    sway_rate_rad_per_s : ndarray, shape (N,), optional
        Its angular frequency ``Omega``.
    sway_phase_rad : ndarray, shape (N,), optional
        Its phase ``phi`` at time 0.

    Notes
    -----
    The centre's position at time ``t`` is ``p + v t + a (sin(Omega t + phi) - sin phi)``
    and its velocity ``v + a Omega cos(Omega t + phi)`` (:meth:`positions_at`,
    :meth:`velocities_at`): exactly the uniform motion ``p + v t`` where ``a = 0``.
    """

    positions_m: np.ndarray
    sqrt_rcs_m: np.ndarray
    velocities_mps: np.ndarray = field(default=None)
    sway_m: np.ndarray = field(default=None)
    sway_rate_rad_per_s: np.ndarray = field(default=None)
    sway_phase_rad: np.ndarray = field(default=None)

    def __post_init__(self) -> None:
        positions = np.asarray(self.positions_m, dtype=float).reshape(-1, 3)
        amplitude = np.asarray(self.sqrt_rcs_m, dtype=complex).reshape(-1)
        if len(amplitude) != len(positions):
            raise ValueError(
                f"sqrt_rcs_m has {len(amplitude)} entries for {len(positions)} positions"
            )
        n = len(positions)
        object.__setattr__(self, "positions_m", positions)
        object.__setattr__(self, "sqrt_rcs_m", amplitude)
        for name, shape in (("velocities_mps", (n, 3)), ("sway_m", (n, 3)),
                            ("sway_rate_rad_per_s", (n,)), ("sway_phase_rad", (n,))):
            value = getattr(self, name)
            value = (np.zeros(shape) if value is None
                     else np.broadcast_to(np.asarray(value, float), shape).copy())
            object.__setattr__(self, name, value)
        if np.any(self.sway_rate_rad_per_s[np.any(self.sway_m != 0, axis=1)] <= 0):
            raise ValueError("a swaying scatterer needs sway_rate_rad_per_s > 0")

    def __len__(self) -> int:
        return len(self.sqrt_rcs_m)

    @property
    def rcs_m2(self) -> np.ndarray:
        """RCS of each centre, |sqrt_rcs|^2 (m^2)."""
        return np.abs(self.sqrt_rcs_m) ** 2

    @property
    def total_rcs_dbsm(self) -> float:
        """Incoherent total RCS in dBsm (the mean RCS over random relative phases)."""
        total = float(self.rcs_m2.sum())
        return 10.0 * np.log10(total) if total > 0 else -np.inf

    @property
    def sways(self) -> np.ndarray:
        """(N,) bool: centres with a periodic displacement."""
        return np.any(self.sway_m != 0, axis=1)

    @property
    def moves(self) -> np.ndarray:
        """(N,) bool: centres that move at all (a velocity or a sway)."""
        return np.any(self.velocities_mps != 0, axis=1) | self.sways

    @property
    def motions(self) -> np.ndarray:
        """(N, 8) each centre's motion parameters (velocity, sway amplitude, rate, phase):
        equal rows move together (a rigid group)."""
        return np.column_stack([self.velocities_mps, self.sway_m, self.sway_rate_rad_per_s,
                                self.sway_phase_rad])

    def positions_at(self, times_s: np.ndarray) -> np.ndarray:
        """(N, T, 3) positions at ``times_s`` (T,) seconds after time 0."""
        t = np.asarray(times_s, float).reshape(1, -1, 1)
        out = self.positions_m[:, None, :] + self.velocities_mps[:, None, :] * t
        if self.sways.any():
            angle = self.sway_rate_rad_per_s[:, None, None] * t + self.sway_phase_rad[:, None, None]
            out += self.sway_m[:, None, :] * (np.sin(angle)
                                              - np.sin(self.sway_phase_rad)[:, None, None])
        return out

    def velocities_at(self, times_s: np.ndarray) -> np.ndarray:
        """(N, T, 3) velocities at ``times_s`` (T,) seconds after time 0."""
        t = np.asarray(times_s, float).reshape(1, -1, 1)
        out = np.broadcast_to(self.velocities_mps[:, None, :],
                              (len(self), t.shape[1], 3)).copy()
        if self.sways.any():
            rate = self.sway_rate_rad_per_s[:, None, None]
            out += self.sway_m[:, None, :] * rate * np.cos(rate * t
                                                           + self.sway_phase_rad[:, None, None])
        return out

    def with_velocity(self, velocity_mps: np.ndarray) -> ScattererSet:
        """The same centres, all moving with ``velocity_mps`` (3,) added."""
        return dataclasses.replace(self,
                                   velocities_mps=self.velocities_mps + np.asarray(velocity_mps))

    def with_sway(self, sway_m: np.ndarray, *, rate_rad_per_s: float,
                  phase_rad: float) -> ScattererSet:
        """The same centres, all swaying with amplitude ``sway_m`` (3,), angular frequency
        ``rate_rad_per_s`` and phase ``phase_rad`` (see the class Notes); they must not
        sway already."""
        if self.sways.any():
            raise ValueError("with_sway: these scatterers already sway")
        if not np.any(np.asarray(sway_m) != 0):
            return self
        return dataclasses.replace(self, sway_m=sway_m, sway_rate_rad_per_s=rate_rad_per_s,
                             sway_phase_rad=phase_rad)

    def select(self, keep: np.ndarray) -> ScattererSet:
        """The subset where the boolean or index array ``keep`` selects."""
        return ScattererSet(
            self.positions_m[keep], self.sqrt_rcs_m[keep], self.velocities_mps[keep],
            self.sway_m[keep], self.sway_rate_rad_per_s[keep], self.sway_phase_rad[keep],
        )

    def scaled(self, amplitude_factor: np.ndarray | float) -> ScattererSet:
        """Amplitudes multiplied by ``amplitude_factor`` (e.g. an occlusion loss)."""
        return dataclasses.replace(self, sqrt_rcs_m=self.sqrt_rcs_m * amplitude_factor)

    def mirrored_motion(self) -> ScattererSet:
        """The same centres with the vertical components of their motion (velocity and
        sway) negated: the motion of their images in a horizontal ground plane."""
        flip = np.array([1.0, 1.0, -1.0])
        return dataclasses.replace(self, velocities_mps=self.velocities_mps * flip,
                             sway_m=self.sway_m * flip)


def concat_scatterers(sets: list[ScattererSet] | tuple[ScattererSet, ...]) -> ScattererSet:
    """One set holding all centres of ``sets`` (in order)."""
    sets = [s for s in sets if s is not None and len(s)]
    if not sets:
        return ScattererSet(np.zeros((0, 3)), np.zeros(0, complex))
    return ScattererSet(
        np.concatenate([s.positions_m for s in sets]),
        np.concatenate([s.sqrt_rcs_m for s in sets]),
        np.concatenate([s.velocities_mps for s in sets]),
        np.concatenate([s.sway_m for s in sets]),
        np.concatenate([s.sway_rate_rad_per_s for s in sets]),
        np.concatenate([s.sway_phase_rad for s in sets]),
    )
