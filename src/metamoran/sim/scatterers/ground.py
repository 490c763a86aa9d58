"""Ground multipath over asphalt: :func:`ground_reflection_coefficient` (Fresnel x Ament
roughness) and :func:`ground_bounce_scatterers` (the 4-path model as extra entries).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..link_budget import DEFAULT_LINK_BUDGET, LinkBudget, element_gain_linear
from .scatterer_set import ScattererSet, concat_scatterers

ASPHALT_PERMITTIVITY = 3.0 - 0.1j
"""Complex relative permittivity of dry asphalt at 77 GHz (eps' ~ 2.5-3.5, loss tangent
~0.03): the order of the values Kurz et al. derive from Fresnel fits of road-surface
reflections in the 77 GHz band ("Road surface characteristics for the automotive 77 GHz
band", Adv. Radio Sci. 19, 165-172, 2021) and of Sarabandi et al.'s asphalt
measurements (IEEE TGRS 35(5), 1997). At the grazing angles that matter here
(< 15 deg) |Gamma| depends only weakly on it."""
ASPHALT_ROUGHNESS_RMS_M = 0.5e-3
"""Rms surface height of dense road asphalt seen by the coherent (specular) ground
bounce, 0.5 mm (macro-texture depths of dense asphalt are 0.5-1.5 mm, ISO 13473-1; the
rms height is a fraction of the texture depth). Assumption, documented."""


def ground_reflection_coefficient(
    grazing_rad: np.ndarray,
    *,
    wavelength_m: float,
    permittivity: complex = ASPHALT_PERMITTIVITY,
    roughness_rms_m: float = ASPHALT_ROUGHNESS_RMS_M,
    polarization: str = "horizontal",
) -> np.ndarray:
    """Coherent (specular) reflection coefficient of a flat, slightly rough ground.

    Parameters
    ----------
    grazing_rad : array_like
        Grazing angle psi of the bounce (0 = along the ground).
    wavelength_m : float
        Carrier wavelength.
    permittivity : complex
        Relative permittivity of the ground (``ASPHALT_PERMITTIVITY``).
    roughness_rms_m : float
        Rms surface height (``ASPHALT_ROUGHNESS_RMS_M``).
    polarization : {"horizontal", "vertical"}
        E-field parallel to the ground (horizontal) or in the plane of incidence.

    Returns
    -------
    ndarray of complex
        Gamma(psi) = Fresnel coefficient times the Ament roughness factor
        exp(-2 (k h sin psi)^2), k = 2 pi / lambda.

    Notes
    -----
    Fresnel equations for a half space (Born & Wolf; Blake, *Radar Range-Performance
    Analysis*, ch. 6): Gamma_H = (sin psi - sqrt(eps - cos^2 psi)) / (sin psi +
    sqrt(eps - cos^2 psi)), Gamma_V = (eps sin psi - sqrt(eps - cos^2 psi)) / (eps sin
    psi + sqrt(eps - cos^2 psi)); both tend to -1 at grazing incidence. The specular
    amplitude of a Gaussian rough surface is reduced by exp(-2 (k h sin psi)^2)
    (Ament 1953; Beckmann & Spizzichino 1963). The radar's polarization is not stated
    by the paper; TI's cascade board is taken as horizontally polarized (assumption).
    """
    if polarization not in ("horizontal", "vertical"):
        raise ValueError(f"polarization must be 'horizontal' or 'vertical', not {polarization!r}")
    if wavelength_m <= 0 or roughness_rms_m < 0:
        raise ValueError("wavelength_m must be > 0 and roughness_rms_m >= 0")
    sin_psi = np.sin(np.asarray(grazing_rad, float))
    root = np.sqrt(permittivity - (1.0 - sin_psi**2) + 0j)
    if polarization == "horizontal":
        fresnel = (sin_psi - root) / (sin_psi + root)
    else:
        fresnel = (permittivity * sin_psi - root) / (permittivity * sin_psi + root)
    k = 2.0 * np.pi / wavelength_m
    return fresnel * np.exp(-2.0 * (k * roughness_rms_m * sin_psi) ** 2)


def _mirror_in_ground(points_m: np.ndarray, ground_z_m: float) -> np.ndarray:
    mirrored = np.array(points_m, float, copy=True)
    mirrored[..., 2] = 2.0 * ground_z_m - mirrored[..., 2]
    return mirrored


def _bounce_grazing_rad(points_m: np.ndarray, ground_z_m: float) -> np.ndarray:
    """Grazing angle of the specular ground bounce between the radar (origin) and
    ``points_m``: the slope of the line from the radar's image to the point."""
    height_m = points_m[:, 2] - 2.0 * ground_z_m  # above the radar's image
    return np.arctan2(height_m, np.hypot(points_m[:, 0], points_m[:, 1]))


def ground_bounce_scatterers(
    mixed_view: ScattererSet,
    image_view: ScattererSet,
    *,
    ground_z_m: float,
    wavelength_m: float,
    permittivity: complex = ASPHALT_PERMITTIVITY,
    roughness_rms_m: float = ASPHALT_ROUGHNESS_RMS_M,
    polarization: str = "horizontal",
    budget: LinkBudget = DEFAULT_LINK_BUDGET,
) -> ScattererSet:
    """Extra scatterer entries for the three ground-bounce paths of an object (4-path model).

    Parameters
    ----------
    mixed_view : ScattererSet
        The object's scattering centres as seen by a radar at ground level below the
        real one, (0, 0, ``ground_z_m``) (positions in the radar frame): the monostatic
        stand-in for the two bistatic paths radar -> ground -> object -> radar and
        radar -> object -> ground -> radar.
    image_view : ScattererSet
        The object as seen by the radar's image below the ground, (0, 0, 2 ground_z_m):
        the path radar -> ground -> object -> ground -> radar.
    ground_z_m : float
        Height of the (flat) ground plane in the radar frame (< 0).
    wavelength_m : float
        Carrier wavelength.
    permittivity, roughness_rms_m, polarization
        Ground properties (:func:`ground_reflection_coefficient`).
    budget : LinkBudget
        Element pattern used to correct the mixed paths' two different leg directions.

    Returns
    -------
    ScattererSet
        The double bounce as the image point p' (p mirrored in the ground; exact: the
        path length from every element to p' equals the bounced one, amplitude
        Gamma^2 times the image view's), and the two mixed paths as one entry per
        centre with amplitude 2 Gamma times the mixed view's, placed along the direction
        of p' at range (|p| + |p'|) / 2 (the mean of the two legs), with the spreading
        and element gain corrected to those of the true legs: factor
        sqrt(G(p) / G(p')) R_q^2 / (|p| |p'|).

    Notes
    -----
    Image theory over a flat ground with the Fresnel / Ament coefficient Gamma(psi)
    (Blake, ch. 6; Barton, *Radar Equations for Modern Radar*, ch. 8: the pattern
    propagation factor F = 1 + Gamma exp(-j k Delta)). Unlike a propagation factor
    applied to the direct return, every path is its own entry with its own delay, so at
    fine range resolution (4.2 cm at 4-20 m) the paths fall into separate range bins
    and at coarse resolution or long range they interfere in one bin.
    Approximations: the two mixed paths are bistatic; their RCS is the monostatic one at
    the bisector of the two illumination directions (the monostatic-bistatic
    equivalence theorem, Kell, IEEE TAP 1965, valid for small bistatic angles; the
    bisector points at the ground point below the radar). They are merged into one
    point whose delay at the array centre is exact and whose horizontal direction is
    that of p; across the 86-element azimuth ULA (all at elevation 0) the residual
    phase error is second order, ~x_a X (1/R_q - 1/R_p') (< 0.1 rad beyond 10 m); the
    elevation rows TX1-TX3 (up to 11.7 mm high) see up to z_a (Z_p' - Z_p) / R of path
    error. An exact per-leg model needs the synthesis kernel to take separate TX-leg
    and RX-leg points (see notes/sim-radar.md).
    """
    parts = []
    if len(image_view):
        image = _mirror_in_ground(image_view.positions_m, ground_z_m)
        gamma = ground_reflection_coefficient(
            _bounce_grazing_rad(image_view.positions_m, ground_z_m), wavelength_m=wavelength_m,
            permittivity=permittivity, roughness_rms_m=roughness_rms_m,
            polarization=polarization,
        )
        parts.append(dataclasses.replace(
            image_view.mirrored_motion(), positions_m=image,
            sqrt_rcs_m=image_view.sqrt_rcs_m * gamma**2,
        ))
    if len(mixed_view):
        direct = mixed_view.positions_m
        image = _mirror_in_ground(direct, ground_z_m)
        range_direct = np.linalg.norm(direct, axis=1)
        range_image = np.linalg.norm(image, axis=1)
        range_mean = 0.5 * (range_direct + range_image)
        towards_image = image / range_image[:, None]
        gain_direct = element_gain_linear(direct / range_direct[:, None], budget)
        gain_image = element_gain_linear(towards_image, budget)
        with np.errstate(divide="ignore", invalid="ignore"):
            gain_ratio = np.where(gain_image > 0, gain_direct / gain_image, 0.0)
        correction = np.sqrt(gain_ratio) * range_mean**2 / (range_direct * range_image)
        gamma = ground_reflection_coefficient(
            _bounce_grazing_rad(direct, ground_z_m), wavelength_m=wavelength_m,
            permittivity=permittivity, roughness_rms_m=roughness_rms_m,
            polarization=polarization,
        )
        parts.append(dataclasses.replace(
            mixed_view, positions_m=towards_image * range_mean[:, None],
            sqrt_rcs_m=2.0 * gamma * correction * mixed_view.sqrt_rcs_m,
        ))
    return concat_scatterers(parts)
