"""The exact median helpers against ``np.median``, bit for bit."""

from __future__ import annotations

import numpy as np
import pytest

from metamoran.numerics import median, row_medians


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_row_medians_equal_numpy_median(dtype):
    rng = np.random.default_rng(4)
    samples = rng.exponential(size=(64, 2 * 1000)).astype(dtype)
    samples[3, :1500] = 1.0  # ties across the middle
    samples[5, 17] = np.nan  # a NaN makes the row's median NaN, as np.median does
    expected = np.median(samples, axis=1)
    kept = samples.copy()
    got = row_medians(samples)
    assert got.dtype == expected.dtype
    assert np.array_equal(got, expected, equal_nan=True)
    assert np.isnan(got[5])
    assert np.array_equal(samples, kept, equal_nan=True)  # input untouched by default
    odd = samples[:, :-1].copy()
    assert np.array_equal(row_medians(odd), np.median(odd, axis=1), equal_nan=True)


def test_row_medians_overwrite_partitions_in_place():
    samples = np.random.default_rng(5).normal(size=(8, 40))
    expected = np.median(samples, axis=1)
    work = samples.copy()
    assert np.array_equal(row_medians(work, overwrite=True), expected)
    assert not np.array_equal(work, samples)  # reordered in place
    assert np.array_equal(np.sort(work, axis=1), np.sort(samples, axis=1))


def test_median_of_a_heatmap_equals_numpy():
    rng = np.random.default_rng(6)
    heatmap = np.abs(rng.normal(size=(256, 1023)) + 1j * rng.normal(size=(256, 1023)))
    assert median(heatmap) == float(np.median(heatmap))  # even size
    odd = heatmap[:255, :-2]
    assert odd.size % 2 == 1
    assert median(odd) == float(np.median(odd))
    assert median(np.array([3.0])) == 3.0


def test_bad_shapes_raise():
    with pytest.raises(ValueError, match="2-D"):
        row_medians(np.zeros(5))
    with pytest.raises(ValueError, match="empty"):
        median(np.zeros((0, 3)))


def _band_inputs():
    rng = np.random.default_rng(7)
    shape = (512, 1024)
    complex_map = rng.normal(size=shape) + 1j * rng.normal(size=shape)
    yield np.abs(complex_map)  # a heatmap's magnitudes, C order
    yield np.abs(complex_map.T)  # F order, as Heatmap.magnitude is: read without a copy
    yield (rng.exponential(size=shape) ** 3).astype(np.float32)
    yield np.round(rng.exponential(size=shape) * 3) / 3  # heavy ties at the middle
    spiky = np.abs(rng.normal(size=shape))
    spiky[:40] = 1e300  # a block of huge values: the middle moves off the sample's
    yield spiky
    with_nan = np.abs(rng.normal(size=shape))
    with_nan[100, 7] = np.nan  # NaN: the band path gives up, the median is NaN
    yield with_nan
    zeros = np.zeros(shape)
    zeros[: shape[0] // 2 + 1] = -0.0  # a zero median: left to the C-order path
    yield zeros
    constant = np.full(shape, 2.5)
    yield constant


def test_median_by_band_equals_numpy_bit_for_bit():
    """Equal to ``np.median``, and to the bit (sign of a zero included) to the C-order
    partition that :func:`median` computed before the band path."""
    for values in _band_inputs():
        expected = float(np.median(values))
        before = float(row_medians(values.reshape(1, -1))[0])
        got = median(values)
        assert (np.isnan(expected) and np.isnan(got)) or got == expected
        assert np.array(got).tobytes() == np.array(before).tobytes()


def test_median_by_band_settles_a_heatmap():
    """The band path itself answers on a heatmap-sized input (no fallback)."""
    from metamoran.numerics import _median_by_band

    rng = np.random.default_rng(10)
    magnitude = np.abs(rng.normal(size=(1024, 512)) + 1j * rng.normal(size=(1024, 512)))
    found = _median_by_band(magnitude.ravel())
    assert found is not None and found == np.median(magnitude)


def test_median_by_band_random_sizes_and_layouts():
    rng = np.random.default_rng(8)
    for trial in range(200):
        rows, cols = int(rng.integers(256, 700)), 2 * int(rng.integers(128, 600))
        values = np.abs(rng.standard_t(df=1 + trial % 5, size=(rows, cols)))
        if trial % 2:
            values = values.T
        assert median(values) == float(np.median(values))


def test_median_by_band_declines_when_the_band_misses():
    from metamoran.numerics import _BAND_SAMPLES, _median_by_band

    values = np.arange(1 << 17, dtype=np.float64)
    step = (values.size // _BAND_SAMPLES) | 1  # the sample's stride
    values[::step] = 1e9  # every sampled element is large: the band lies above the middle
    assert _median_by_band(values) is None
    assert median(values) == float(np.median(values))
