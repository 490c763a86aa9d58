"""Clutter suppression by successive cancellation on the raw I/Q (CLEAN), Sec. 5.2.

Each cycle beamforms the residual, picks the strongest eligible peaks, refines each
below a range bin and a tenth of a degree on the raw samples with the exact
per-channel point model (Eq. 1), fits its complex amplitude by least squares and
subtracts ``loop_gain`` times the fitted template. Extended clutter (a facade is many
scatterers) is removed over many cycles; a loop gain below 1 keeps a slightly wrong
component from digging a hole.

The same engine removes reflectors *inside* an object's span that exceed the class's
received-strength bound (Sec. 5.3, :mod:`metamoran.fusion.weak`).

Modules
-------
- ``components``: :class:`CleanComponent`, :class:`CleanResult`, :func:`point_on_plane`.
- ``cancel``: :func:`cancel_clutter`, :func:`cancel_peaks`.
- ``selection``: the peaks each cycle picks.
- ``refine``: their refinement on the raw samples.
- ``literal``: :func:`cancel_peaks_literal`, the reference of the fast path.

References
----------
Paper Sec. 5.2 ("alpha of the template is chosen to be equal to the peak value ...
subtracted from the received raw I/Q ... iterate ... until the magnitude of the peaks in
the angles-of-interest are comparable to the expected magnitude of an object
reflection"); Hogbom, "Aperture synthesis with a non-regular distribution of
interferometer baselines", A&A Suppl. 15 (1974) (CLEAN).
"""

from __future__ import annotations

from .cancel import cancel_clutter, cancel_peaks
from .components import CleanComponent, CleanResult, point_on_plane
from .literal import cancel_peaks_literal

__all__ = [
    "CleanComponent",
    "CleanResult",
    "cancel_clutter",
    "cancel_peaks",
    "cancel_peaks_literal",
    "point_on_plane",
]
