"""Antenna arrays: physical TX/RX positions, virtual channels, the azimuth ULA.

The MMWCAS-RF-EVM positions are typed in once (:data:`MMWCAS_TX_POSITIONS_HALF_WAVELENGTHS`
and :data:`MMWCAS_RX_POSITIONS_HALF_WAVELENGTHS`); everything else (192 virtual channels,
the 86-element unique azimuth ULA, the elevation rows) is derived from them.

Conventions (CAPTURE_FORMAT.md): radar frame x right, y forward, z up; the origin at the
centre of the 86-element virtual azimuth array. A virtual channel (tx, rx) sits at
TX position + RX position. Both physical arrays are shifted by the same vector so that
their sums are centred; the exact bistatic path |p - tx| + |p - rx| is then consistent
with range measured from the origin.

References
----------
TI mmWave Studio ``4chip_cascade_MIMO_example``, ``module_param.m`` ("new format TDA"):
positions in units of lambda/2 at the 76.8 GHz design frequency (REFERENCE.md §1).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..constants import SPEED_OF_LIGHT_M_PER_S

__all__ = [
    "AntennaArray",
    "mmwcas_array",
    "MMWCAS_DESIGN_FREQ_HZ",
    "MMWCAS_ELEMENT_SPACING_M",
]

MMWCAS_DESIGN_FREQ_HZ = 76.8e9
"""Design frequency of the MMWCAS antenna layout (TI ``module_param.m``)."""

MMWCAS_ELEMENT_SPACING_M = 0.5 * SPEED_OF_LIGHT_M_PER_S / MMWCAS_DESIGN_FREQ_HZ
"""lambda/2 at 76.8 GHz, about 1.9517 mm: the unit of the MMWCAS position table."""

# (azimuth, elevation) in units of lambda/2, TX1..TX12 and RX1..RX16 (REFERENCE.md §1).
MMWCAS_TX_POSITIONS_HALF_WAVELENGTHS = np.array(
    [
        [11, 6], [10, 4], [9, 1], [32, 0], [28, 0], [24, 0],
        [20, 0], [16, 0], [12, 0], [8, 0], [4, 0], [0, 0],
    ],
    dtype=float,
)
MMWCAS_RX_POSITIONS_HALF_WAVELENGTHS = np.array(
    [[p, 0] for p in (11, 12, 13, 14, 50, 51, 52, 53, 46, 47, 48, 49, 0, 1, 2, 3)],
    dtype=float,
)


@dataclass(frozen=True)
class AntennaArray:
    """Physical TX and RX positions of a MIMO radar, and what follows from them.

    Parameters
    ----------
    tx_positions_m : ndarray, shape (n_tx, 3)
        TX phase centres in the radar frame, metres, indexed by TX id (0-based).
    rx_positions_m : ndarray, shape (n_rx, 3)
        RX phase centres in the radar frame, metres, in device order.
    element_spacing_m : float
        Grid unit of the layout (the ULA pitch), used to index azimuth positions.
    """

    tx_positions_m: np.ndarray
    rx_positions_m: np.ndarray
    element_spacing_m: float

    def __post_init__(self) -> None:
        for name in ("tx_positions_m", "rx_positions_m"):
            value = np.asarray(getattr(self, name), dtype=float)
            if value.ndim != 2 or value.shape[1] != 3:
                raise ValueError(f"{name} must have shape (n, 3), got {value.shape}")
            value.setflags(write=False)
            object.__setattr__(self, name, value)

    @property
    def n_tx(self) -> int:
        return self.tx_positions_m.shape[0]

    @property
    def n_rx(self) -> int:
        return self.rx_positions_m.shape[0]

    @property
    def virtual_positions_m(self) -> np.ndarray:
        """(n_tx, n_rx, 3) virtual element positions TX + RX."""
        return self.tx_positions_m[:, None, :] + self.rx_positions_m[None, :, :]

    @property
    def virtual_grid_index(self) -> np.ndarray:
        """(n_tx, n_rx, 2) integer (azimuth, elevation) grid indices of each virtual channel,
        azimuth counted from the leftmost elevation-0 element."""
        xz = self.virtual_positions_m[..., [0, 2]] / self.element_spacing_m
        on_row0 = np.abs(xz[..., 1]) < 0.5
        x0 = xz[..., 0][on_row0].min() if np.any(on_row0) else xz[..., 0].min()
        idx = np.rint(np.stack([xz[..., 0] - x0, xz[..., 1]], axis=-1)).astype(int)
        return idx

    def azimuth_ula(self) -> tuple[np.ndarray, np.ndarray]:
        """The uniform linear array of unique azimuth positions at elevation 0.

        Returns
        -------
        tx_index, rx_index : ndarray of int, shape (n_elements,)
            For each ULA element, left to right, the (tx, rx) virtual channel that
            provides it: the first channel in TX-id, then RX order at that position.

        Raises
        ------
        ValueError
            If the elevation-0 positions leave a gap (then the array is not a ULA).
        """
        grid = self.virtual_grid_index
        az, el = grid[..., 0], grid[..., 1]
        tx_of, rx_of = {}, {}
        for t in range(self.n_tx):
            for r in range(self.n_rx):
                if el[t, r] == 0 and az[t, r] not in tx_of:
                    tx_of[az[t, r]], rx_of[az[t, r]] = t, r
        positions = sorted(tx_of)
        if positions != list(range(positions[0], positions[0] + len(positions))):
            raise ValueError("elevation-0 virtual positions have gaps: not a ULA")
        return (
            np.array([tx_of[p] for p in positions]),
            np.array([rx_of[p] for p in positions]),
        )

    def elevation_rows(self) -> dict[int, tuple[np.ndarray, np.ndarray]]:
        """Virtual channels grouped by elevation grid index.

        Returns
        -------
        dict
            ``{elevation_index: (tx_index, rx_index)}``, channels sorted by azimuth.
        """
        grid = self.virtual_grid_index
        rows = {}
        for q in np.unique(grid[..., 1]):
            t, r = np.nonzero(grid[..., 1] == q)
            order = np.argsort(grid[t, r, 0], kind="stable")
            rows[int(q)] = (t[order], r[order])
        return rows


def mmwcas_array() -> AntennaArray:
    """The TI MMWCAS-RF-EVM array (12 TX x 16 RX, 86-element virtual azimuth ULA).

    Position index p maps to x = p * spacing and elevation index q to z = q * spacing;
    TX and RX are each shifted by half of the virtual array's centre so that the 86
    azimuth elements are centred on the origin (REFERENCE.md §1).
    """
    spacing = MMWCAS_ELEMENT_SPACING_M

    def to_m(table: np.ndarray) -> np.ndarray:
        xyz = np.zeros((table.shape[0], 3))
        xyz[:, 0] = table[:, 0] * spacing
        xyz[:, 2] = table[:, 1] * spacing
        return xyz

    tx, rx = to_m(MMWCAS_TX_POSITIONS_HALF_WAVELENGTHS), to_m(MMWCAS_RX_POSITIONS_HALF_WAVELENGTHS)
    virtual_x = (tx[:, None, 0] + rx[None, :, 0])[(tx[:, None, 2] + rx[None, :, 2]) == 0]
    centre_x = 0.5 * (virtual_x.min() + virtual_x.max())
    tx[:, 0] -= centre_x / 2
    rx[:, 0] -= centre_x / 2
    return AntennaArray(tx_positions_m=tx, rx_positions_m=rx, element_spacing_m=spacing)
