"""What the scattering models share: the direction and distance to the radar at the
origin, a facet's in-plane axes, sin(x)/x and the Ruze roughness loss (Knott ch. 6).
"""

from __future__ import annotations

import numpy as np

_RADAR_POSITION_M = np.zeros(3)
"""The radar sits at the origin of the radar frame (CAPTURE_FORMAT.md)."""


def _unit_rows(vectors: np.ndarray) -> np.ndarray:
    norm = np.linalg.norm(vectors, axis=-1, keepdims=True)
    return vectors / np.where(norm > 0, norm, 1.0)


def _towards_radar(points_m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit directions from points to the radar and the distances (m)."""
    offset = _RADAR_POSITION_M - np.asarray(points_m, float)
    distance = np.linalg.norm(offset, axis=-1)
    return offset / np.maximum(distance, 1e-9)[..., None], distance


def _plane_axes(normals: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two in-plane unit axes per normal: horizontal (n x z) and the one completing it."""
    up = np.array([0.0, 0.0, 1.0])
    horizontal = np.cross(normals, up)
    flat = np.linalg.norm(horizontal, axis=-1) < 1e-6  # horizontal faces: use x
    horizontal[flat] = np.array([1.0, 0.0, 0.0])
    horizontal = _unit_rows(horizontal)
    return horizontal, _unit_rows(np.cross(normals, horizontal))


def _sinc(x: np.ndarray) -> np.ndarray:
    """sin(x) / x (numpy's sinc is normalised by pi)."""
    return np.sinc(np.asarray(x) / np.pi)


def _roughness_amplitude_loss(
    roughness_rms_m: float, cos_theta: np.ndarray, wavelength_m: float
) -> np.ndarray:
    """Coherent (specular) amplitude kept by a rough surface: exp(-(4 pi h cos / lambda)^2 / 2).

    Ruze / Beckmann: the mean-square phase error of the reflected wave is
    (4 pi h cos(theta) / lambda)^2 for surface height rms h (Knott ch. 6).
    """
    phase_rms = 4.0 * np.pi * roughness_rms_m * cos_theta / wavelength_m
    return np.exp(-0.5 * phase_rms**2)
