"""Angle (azimuth) estimators, chosen by name.

=============  ===========================================  ===========================
name           algorithm                                    notes
=============  ===========================================  ===========================
``"fft"``      :class:`fft.FFTBeamformer`: zero-padded FFT   fastest; ULA only; bins
               over the 86-element azimuth ULA                mapped with the true d/lambda
``"bartlett"`` :class:`bartlett.BartlettBeamformer`:         any array, any grid, exact
               delay-and-sum with exact steering vectors     steering; the FFT's reference
``"capon"``    :class:`capon.CaponBeamformer`: MVDR with     narrower peaks; needs
               diagonal loading                              snapshots, slower
=============  ===========================================  ===========================

Every estimator implements :class:`base.Beamformer`: ``azimuth_power(snapshots, config,
array) -> (power (cells, azimuths), azimuth_rad)`` with snapshots
``(n_snapshots, n_tx, n_rx, n_cells)``, all on the same power scale (a unit plane wave
gives 1 at its own direction). :mod:`steering` provides exact far-field steering
vectors of any :class:`~metamoran.radar.array.AntennaArray`.

Use :func:`make_beamformer` (``REGISTRY[name](**options)``) to build one by name.
"""

from __future__ import annotations

from .bartlett import BartlettBeamformer
from .base import Beamformer
from .capon import CaponBeamformer
from .fft import FFTBeamformer
from .steering import all_channels, direction_cosines, steering_vectors

__all__ = [
    "REGISTRY",
    "Beamformer",
    "FFTBeamformer",
    "BartlettBeamformer",
    "CaponBeamformer",
    "make_beamformer",
    "steering_vectors",
    "all_channels",
    "direction_cosines",
]

REGISTRY: dict[str, type[Beamformer]] = {
    "fft": FFTBeamformer,
    "bartlett": BartlettBeamformer,
    "capon": CaponBeamformer,
}
"""Beamformer classes by name."""


def make_beamformer(method: str, **options: object) -> Beamformer:
    """Build the beamformer called ``method`` with its options.

    Raises
    ------
    ValueError
        For an unknown name (listing the known ones).
    """
    if method not in REGISTRY:
        raise ValueError(f"unknown beamformer {method!r}; choose one of {sorted(REGISTRY)}")
    return REGISTRY[method](**options)
