"""Exact per-channel FMCW model of point reflectors (Eq. 1) and the data it is matched to.

The pipeline works on the elevation-0 virtual channels (TX4-TX12 x RX1-RX16 on the
MMWCAS: 144 channels, 86 unique azimuth positions), averaged over the loops of a frame
(static objects: the zero-Doppler component). On those channels every antenna has
z = 0, so a point's path lengths depend only on its range and on ``x``; the model is
nevertheless evaluated with the exact TX->point->RX distances of each channel, never a
far-field angle.

References
----------
Paper Sec. 5.1, Eq. 1: ``h_i(n) = alpha exp(j 4 pi D_i / lambda) exp(j 2 pi D_i n / D_max)``.
REFERENCE.md §1 gives the exact IF model used here, of which Eq. 1 is the monostatic
far-field form: ``s(t) = A exp(+j 2 pi (f0 tau + S tau t - S tau^2 / 2))`` with tau the
exact bistatic delay of the channel and t = n / fs.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..constants import SPEED_OF_LIGHT_M_PER_S
from ..radar.array import AntennaArray
from ..radar.config import RadarConfig

__all__ = [
    "ChannelSet",
    "elevation_zero_channels",
    "static_channel_data",
    "round_trip_delays_s",
    "synthesize_template",
    "unit_tones",
    "RangeSpectrum",
    "range_spectrum",
    "BandedRangeSpectrum",
    "range_spectrum_bands",
    "range_spectrum_band_bins",
    "bands_of_spectrum",
]


@dataclass(frozen=True)
class ChannelSet:
    """Virtual channels used by the pipeline: (tx, rx) indices and their positions."""

    tx_index: np.ndarray
    rx_index: np.ndarray
    tx_positions_m: np.ndarray
    rx_positions_m: np.ndarray

    @property
    def n_channels(self) -> int:
        return int(self.tx_index.size)

    @property
    def virtual_x_m(self) -> np.ndarray:
        """x of each virtual element (TX + RX), metres."""
        return self.tx_positions_m[:, 0] + self.rx_positions_m[:, 0]

    @cached_property
    def unique_antennas(self) -> tuple[tuple[np.ndarray, np.ndarray], ...]:
        """``((tx positions, channel -> tx row), (rx positions, channel -> rx row))``.

        The distinct TX and RX antenna positions (9 and 16 on the MMWCAS elevation-0
        set, for 144 channels) and, per channel, the row of its antenna.
        """
        sets = []
        for positions in (self.tx_positions_m, self.rx_positions_m):
            unique, inverse = np.unique(positions, axis=0, return_inverse=True)
            sets.append((unique, inverse.reshape(-1)))
        return tuple(sets)


def elevation_zero_channels(array: AntennaArray) -> ChannelSet:
    """All (tx, rx) channels whose virtual element lies at elevation index 0.

    Parameters
    ----------
    array : AntennaArray

    Returns
    -------
    ChannelSet
        Channels in TX-id then RX order.
    """
    rows = array.elevation_rows()
    if 0 not in rows:
        raise ValueError("array has no elevation-0 virtual channels")
    tx, rx = rows[0]
    order = np.lexsort((rx, tx))
    tx, rx = tx[order], rx[order]
    return ChannelSet(tx, rx, array.tx_positions_m[tx], array.rx_positions_m[rx])


def static_channel_data(cube: np.ndarray, channels: ChannelSet) -> np.ndarray:
    """Loop-averaged samples of the selected channels.

    Parameters
    ----------
    cube : ndarray, shape (loops, tx, rx, samples)
        One frame, TX in TX-id order.
    channels : ChannelSet

    Returns
    -------
    ndarray, complex128, shape (n_channels, samples)
        The zero-Doppler (static) component of each channel.
    """
    cube = np.asarray(cube)
    if cube.ndim != 4:
        raise ValueError(f"radar cube must be (loops, tx, rx, samples), got {cube.shape}")
    mean = cube.mean(axis=0, dtype=np.complex128)
    return mean[channels.tx_index, channels.rx_index, :]


def round_trip_delays_s(points_m: np.ndarray, channels: ChannelSet) -> np.ndarray:
    """Exact bistatic delays ``(|p - tx| + |p - rx|) / c`` of points on every channel.

    Parameters
    ----------
    points_m : ndarray, shape (..., 3)
    channels : ChannelSet

    Returns
    -------
    ndarray, shape (..., n_channels)

    Notes
    -----
    ``|p - a| = sqrt(|p|^2 - 2 p.a + |a|^2)``, evaluated with one matrix product per
    antenna set instead of forming ``p - a`` (same value, far less memory traffic), and
    only once per distinct antenna (:attr:`ChannelSet.unique_antennas`: 25 square
    roots per point instead of 288 on the MMWCAS), then gathered to the channels: the
    same sums ``|p - tx_c| + |p - rx_c|`` as evaluating every channel's pair
    (``test_round_trip_delays_equal_direct_distances``).
    """
    points_m = np.asarray(points_m, dtype=np.float64)
    norm2 = np.sum(points_m**2, axis=-1)[..., None]
    distances = []
    for antennas, channel_row in channels.unique_antennas:
        distance = np.sqrt(np.maximum(
            norm2 - 2.0 * points_m @ antennas.T + np.sum(antennas**2, axis=-1), 0.0
        ))
        distances.append(np.take(distance, channel_row, axis=-1))
    tx_m, rx_m = distances
    tx_m += rx_m
    tx_m /= SPEED_OF_LIGHT_M_PER_S
    return tx_m


def carrier_phase_turns(delay_s: np.ndarray, config: RadarConfig) -> np.ndarray:
    """:func:`carrier_phase_rad` in turns, ``tau (f0 - S tau / 2)`` (no 2 pi round trip)."""
    return delay_s * (config.adc_start_freq_hz - 0.5 * config.slope_hz_per_s * delay_s)


def carrier_phase_rad(delay_s: np.ndarray, config: RadarConfig) -> np.ndarray:
    """Sample-independent IF phase ``2 pi (f0 tau - S tau^2 / 2)`` (REFERENCE.md §1)."""
    return 2.0 * np.pi * (
        config.adc_start_freq_hz * delay_s - 0.5 * config.slope_hz_per_s * delay_s**2
    )


def synthesize_template(
    points_m: np.ndarray,
    config: RadarConfig,
    channels: ChannelSet,
    *,
    amplitudes: np.ndarray | None = None,
) -> np.ndarray:
    """IF samples that point reflectors produce on each channel (Eq. 1, exact form).

    Parameters
    ----------
    points_m : ndarray, shape (P, 3)
        Reflector positions in the radar frame.
    config : RadarConfig
    channels : ChannelSet
    amplitudes : ndarray, shape (P,), optional
        Complex amplitude alpha of each reflector (default 1).

    Returns
    -------
    ndarray, complex128, shape (n_channels, n_samples)
        ``sum_i alpha_i exp(j 2 pi (f0 tau_ic + S tau_ic n / fs - S tau_ic^2 / 2))``.
    """
    points_m = np.atleast_2d(np.asarray(points_m, dtype=np.float64))
    delays = round_trip_delays_s(points_m, channels)  # (P, C)
    alpha = np.ones(len(points_m)) if amplitudes is None else np.asarray(amplitudes)
    tones = unit_tones(delays, config)  # (P, C, N)
    if len(points_m) == 1:
        return alpha[0] * tones[0]
    return np.einsum("p,pcn->cn", alpha, tones)


def unit_tones(delay_s: np.ndarray, config: RadarConfig) -> np.ndarray:
    """Unit-amplitude IF tone of every delay: ``exp(j 2 pi (f0 tau + S tau n / fs - S tau^2 / 2))``.

    Parameters
    ----------
    delay_s : ndarray, shape (...,)
        Round-trip delays (e.g. ``(P, C)`` from :func:`round_trip_delays_s`).
    config : RadarConfig

    Returns
    -------
    ndarray, complex128, C-contiguous, shape (..., n_samples)

    Notes
    -----
    Equal (to ~1e-11, the float64 rounding of the ~1e4-turn carrier phase) to the
    literal ``exp(2j pi frac(phi / 2 pi + beta n))`` with ``beta = S tau / fs``, which
    needs one complex exponential per sample. Here the sample index is split as
    ``n = a B + b`` (``B = ceil(sqrt(N))``) and the tone is the product of
    ``exp(j 2 pi (phi / 2 pi + beta a B))`` and ``exp(j 2 pi beta b)``: ``~2 sqrt(N)``
    exponentials per delay instead of ``N``, each phase reduced modulo one turn in float64
    before its exponential (``test_unit_tones_equal_direct_exponentials``). The products
    are written straight into a contiguous ``(..., N)`` array: the same products as
    slicing the first ``N`` samples of the ``A x B`` block (``A B >= N``), bit for bit
    (``test_unit_tones_contiguous_equal_block_slice``), without a strided result that
    every later use (``np.vdot``, the in-place scaling) would copy or stride through.
    """
    delay_s = np.asarray(delay_s, dtype=np.float64)
    n_samples = int(config.n_samples)
    block = max(1, int(np.ceil(np.sqrt(n_samples))))
    n_blocks = -(-n_samples // block)
    beat = (config.slope_hz_per_s * delay_s / config.sample_rate_hz)[..., None]  # turns/sample
    carrier = (carrier_phase_rad(delay_s, config) / (2 * np.pi))[..., None]
    coarse = carrier + beat * (block * np.arange(n_blocks))  # (..., A)
    fine = beat * np.arange(block)  # (..., B)
    coarse -= np.floor(coarse)
    fine -= np.floor(fine)
    coarse = np.exp(2j * np.pi * coarse)
    fine = np.exp(2j * np.pi * fine)
    tones = np.empty(delay_s.shape + (n_samples,), np.complex128)
    n_full, tail = divmod(n_samples, block)
    # rows of B products, as in the A x B block (the same broadcast multiply per row)
    np.multiply(coarse[..., :n_full, None], fine[..., None, :],
                out=tones[..., : n_full * block].reshape(delay_s.shape + (n_full, block)))
    if tail:
        np.multiply(coarse[..., n_full : n_full + 1], fine[..., :tail],
                    out=tones[..., n_full * block :])
    return tones


@dataclass(frozen=True)
class RangeSpectrum:
    """Zero-padded range spectrum of each channel, for evaluation at any delay.

    ``values[k, c] = sum_n h[c, n] exp(-j 2 pi k n / n_fft)``, ``n_fft = pad * N``
    (bin-major, complex64: the channels of one point are read from neighbouring rows),
    or ``values[c, k]`` when ``bin_major`` is False (the FFT's own layout, no transpose).
    """

    values: np.ndarray
    n_fft: int
    config: RadarConfig
    bin_major: bool = True

    def at_delay(self, delay_s: np.ndarray) -> np.ndarray:
        """``H_c(tau) = sum_n h[c, n] exp(-j 2 pi S tau n / fs)`` on the last axis's channels.

        Parameters
        ----------
        delay_s : ndarray, shape (..., n_channels)

        Returns
        -------
        ndarray, complex64, same shape

        Notes
        -----
        The DTFT is read off the zero-padded FFT with linear interpolation between
        bins; with the default 16x padding the magnitude error is below ~0.5 % (the
        Dirichlet kernel's curvature over 1/16 of a bin), far below noise. Both layouts
        read the same two bins and give identical values.
        """
        cfg = self.config
        position = delay_s * (cfg.slope_hz_per_s / cfg.sample_rate_hz * self.n_fft)
        lower = np.floor(position)
        frac = (position - lower).astype(np.float32)
        flat = self.values.reshape(-1)
        index = lower.astype(np.int64)
        wraps = bool(index.size) and (index.min() < 0 or index.max() >= self.n_fft - 1)
        if wraps:
            index %= self.n_fft  # beyond the unambiguous range: the DFT is periodic
        if self.bin_major:
            n_ch = self.values.shape[1]
            index *= n_ch
            index += np.arange(n_ch)
            low = flat[index]
            index += n_ch
            if wraps:  # the upper neighbour of the last bin is bin 0
                index[index >= flat.size] -= flat.size
        else:
            n_ch = self.values.shape[0]
            row = np.arange(n_ch) * self.n_fft
            low = flat[index + row]
            index += 1
            if wraps:
                index[index >= self.n_fft] = 0
            index += row
        high = flat[index]
        high -= low
        high *= frac
        high += low
        return high


def range_spectrum(
    samples: np.ndarray, config: RadarConfig, *, pad: int = 16, bin_major: bool = True
) -> RangeSpectrum:
    """Zero-padded FFT of each channel's samples (no window: exact correlation).

    ``bin_major=False`` keeps the FFT's channel-major layout (no transposed copy of the
    ``n_channels x pad N`` array); :meth:`RangeSpectrum.at_delay` gives identical values.
    """
    from ..radar.processing import range_fft

    n_fft = int(pad) * samples.shape[-1]
    spectrum = range_fft(samples, window=None, n_fft=n_fft)
    if not bin_major:
        return RangeSpectrum(spectrum, n_fft, config, bin_major=False)
    return RangeSpectrum(np.ascontiguousarray(spectrum.T), n_fft, config)


@dataclass(frozen=True)
class BandedRangeSpectrum:
    """Bins of the zero-padded range spectrum around chosen delays, one band per group.

    ``values[g, c, j]`` is bin ``start[g] + j`` (modulo ``n_fft``) of channel ``c``'s
    ``n_fft``-point DFT, i.e. :class:`RangeSpectrum` ``.values`` restricted to
    ``width`` consecutive bins; ``samples`` are kept to evaluate any bin outside a band.
    """

    values: np.ndarray
    start: np.ndarray
    n_fft: int
    config: RadarConfig
    samples: np.ndarray

    def at_delay(self, delay_s: np.ndarray) -> np.ndarray:
        """:meth:`RangeSpectrum.at_delay` of group ``g``'s band for ``delay_s[g, ..., c]``.

        Parameters
        ----------
        delay_s : ndarray, shape (G, ..., n_channels)

        Returns
        -------
        ndarray, complex64, same shape

        Notes
        -----
        Same linear interpolation between the same two bins as
        :meth:`RangeSpectrum.at_delay`; a bin outside its group's band (not expected
        when the band was sized for the look-ups) is computed directly as
        ``sum_n h[c, n] exp(-j 2 pi k n / n_fft)``.
        """
        cfg = self.config
        n_groups, n_ch, width = self.values.shape
        position = delay_s * (cfg.slope_hz_per_s / cfg.sample_rate_hz * self.n_fft)
        lower = np.floor(position)
        frac = (position - lower).astype(np.float32)
        group_shape = (n_groups,) + (1,) * (delay_s.ndim - 2) + (n_ch,)
        offset = lower.astype(np.int64)
        offset -= self.start.reshape(group_shape[:1] + (1,) * (delay_s.ndim - 1))
        row_start = ((np.arange(n_groups)[:, None] * n_ch + np.arange(n_ch)) * width
                     ).reshape(group_shape)  # flat index of bin 0 of (group, channel)
        flat = self.values.reshape(-1)
        if offset.size == 0 or (offset.min() >= 0 and offset.max() < width - 1):
            offset += row_start
            low = flat[offset]
            high = flat[offset + 1]
        else:
            offset %= self.n_fft  # bands may wrap past the last bin
            inside = offset < width - 1
            low = np.empty(offset.shape, np.complex64)
            high = np.empty(offset.shape, np.complex64)
            index = (np.broadcast_to(row_start, offset.shape)[inside] + offset[inside])
            low[inside] = flat[index]
            high[inside] = flat[index + 1]
            outside = ~inside
            start = np.broadcast_to(
                self.start.reshape(group_shape[:1] + (1,) * (delay_s.ndim - 1)), offset.shape)
            bins = start[outside] + offset[outside]
            rows = self.samples[np.broadcast_to(np.arange(n_ch), offset.shape)[outside]]
            low[outside] = _dft_bins(rows, bins % self.n_fft, self.n_fft)
            high[outside] = _dft_bins(rows, (bins + 1) % self.n_fft, self.n_fft)
        high -= low
        high *= frac
        high += low
        return high


def range_spectrum_bands(
    samples: np.ndarray,
    config: RadarConfig,
    *,
    centre_delay_s: np.ndarray,
    half_width_bins: int,
    pad: int = 16,
    twiddle: np.ndarray | None = None,
) -> BandedRangeSpectrum:
    """The bins of :func:`range_spectrum` within ``half_width_bins`` of given delays.

    Parameters
    ----------
    samples : ndarray, shape (n_channels, n_samples)
    config : RadarConfig
    centre_delay_s : ndarray, shape (G, n_channels)
        Delays of each group on every channel (e.g. one point per group): group ``g``'s
        band runs from ``half_width_bins`` below its smallest delay's bin to
        ``half_width_bins`` above its largest, on all channels.
    half_width_bins : int
    pad : int, optional
        Zero-padding factor, as :func:`range_spectrum`.
    twiddle : ndarray, optional
        :func:`range_twiddles` ``(pad * n_samples)``, for a caller that computes many
        band sets of one length (CLEAN: one per cycle); computed here when None (the
        same table: 16384 complex exponentials, ~0.9 ms, saved per reuse).

    Returns
    -------
    BandedRangeSpectrum

    Notes
    -----
    Bin ``k`` of the ``K = pad N``-point DFT is ``sum_n h[n] exp(-j 2 pi k n / K)``:
    one product of the samples with an ``N x U`` matrix of table twiddles, ``U`` the
    distinct bins of all bands (overlapping bands share their bins). The same
    DFT values as the FFT of :func:`range_spectrum` (which rounds in complex64; these
    are computed in complex128 and stored as complex64) for ``G W N C`` complex
    multiply-adds instead of an ``n_channels x K`` FFT: cheaper when only a few bands
    are read (CLEAN's refinement of a few peaks).
    """
    samples = np.asarray(samples, dtype=np.complex128)
    n_samples = samples.shape[-1]
    start, bins = range_spectrum_band_bins(centre_delay_s, config, n_samples=n_samples,
                                           half_width_bins=half_width_bins, pad=pad)
    n_fft = int(pad) * n_samples
    unique, inverse = np.unique(bins, return_inverse=True)  # bands may overlap
    if twiddle is None:
        twiddle = range_twiddles(n_fft)
    elif twiddle.shape != (n_fft,):
        raise ValueError(f"twiddle has shape {twiddle.shape}, expected ({n_fft},)")
    phase_index = np.multiply.outer(np.arange(n_samples), unique)
    if n_fft & (n_fft - 1) == 0:
        phase_index &= n_fft - 1  # modulo a power of two
    else:
        phase_index %= n_fft
    values = (samples @ twiddle[phase_index]).astype(np.complex64)  # (C, U)
    values = values[:, inverse.reshape(bins.shape)]  # (C, G, W)
    return BandedRangeSpectrum(np.ascontiguousarray(values.transpose(1, 0, 2)), start,
                               n_fft, config, samples)


def range_twiddles(n_fft: int) -> np.ndarray:
    """``exp(-j 2 pi m / n_fft)`` for ``m = 0 .. n_fft - 1`` (complex128): the table
    :func:`range_spectrum_bands` reads its DFT twiddles from."""
    return np.exp(-2j * np.pi * np.arange(n_fft) / n_fft)


def bands_of_spectrum(
    spectrum: RangeSpectrum,
    samples: np.ndarray,
    *,
    centre_delay_s: np.ndarray,
    half_width_bins: int,
) -> BandedRangeSpectrum:
    """The bands of :func:`range_spectrum_bands` cut out of an already computed spectrum.

    Same bins, copied from ``spectrum`` (so the same values as reading ``spectrum``
    itself): the look-ups then touch a few kilobytes per group instead of the whole
    ``n_channels x n_fft`` array.
    """
    start, bins = range_spectrum_band_bins(centre_delay_s, spectrum.config,
                                           n_samples=samples.shape[-1],
                                           half_width_bins=half_width_bins,
                                           pad=spectrum.n_fft // samples.shape[-1])
    if spectrum.bin_major:
        values = spectrum.values[bins]  # (G, W, C)
        values = np.ascontiguousarray(values.transpose(0, 2, 1))
    else:
        values = np.ascontiguousarray(spectrum.values[:, bins].transpose(1, 0, 2))
    return BandedRangeSpectrum(values, start, spectrum.n_fft, spectrum.config,
                               np.asarray(samples, dtype=np.complex128))


def range_spectrum_band_bins(
    centre_delay_s: np.ndarray,
    config: RadarConfig,
    *,
    n_samples: int,
    half_width_bins: int,
    pad: int = 16,
) -> tuple[np.ndarray, np.ndarray]:
    """First bin (G,) and all bins (G, W) of the bands :func:`range_spectrum_bands` computes.

    Group ``g``'s band runs from ``half_width_bins`` below the bin of its smallest
    delay to ``half_width_bins`` (plus one: the upper bin of the last lower bin) above
    its largest; all bands have the widest band's width. Bins are modulo ``pad N``.
    """
    n_fft = int(pad) * int(n_samples)
    half = int(half_width_bins)
    cfg = config
    centre = np.floor(np.asarray(centre_delay_s, dtype=np.float64)
                      * (cfg.slope_hz_per_s / cfg.sample_rate_hz * n_fft)).astype(np.int64)
    lowest, highest = centre.min(axis=-1), centre.max(axis=-1)  # (G,)
    start = (lowest - half) % n_fft
    width = int((highest - lowest).max()) + 2 * half + 2
    return start, (start[:, None] + np.arange(width)) % n_fft


def _dft_bins(rows: np.ndarray, bins: np.ndarray, n_fft: int) -> np.ndarray:
    """``sum_n rows[i, n] exp(-j 2 pi bins[i] n / n_fft)`` for each row."""
    n = np.arange(rows.shape[-1])
    return np.einsum("in,in->i", rows, np.exp(-2j * np.pi * ((bins[:, None] * n) % n_fft)
                                              / n_fft))
