"""``matched_filter``: fast back-projection vs literal Algorithm 1 (synthesise + correlate).

A 500-point contour (a 30-degree, 3 m deep object around 31 m), the paper's 20-60 m
configuration (512 samples, 11.6 cm bins), 144 elevation-0 channels, every depth shift
of a quarter bin over 0.5-58.3 m (1991 shifts), non-coherent (the pipeline's default).

The literal filter costs the same for every shift (one 144 x 512 template per contour
point and shift), so it is timed on ``LITERAL_SHIFTS`` shifts and scaled to the full
grid: ``baseline_median_s = median(time of LITERAL_SHIFTS shifts) * n_shifts /
LITERAL_SHIFTS`` (recorded as ``baseline_extrapolated_from_shifts``). Timing it in full
would take tens of minutes. Target: ratio >= 100.
"""

from __future__ import annotations

import numpy as np

from harness import median_seconds, record
from metamoran.fusion.contour import Contour
from metamoran.fusion.matched_filter import depth_grid, matched_filter, matched_filter_literal
from metamoran.fusion.template import elevation_zero_channels, synthesize_template
from metamoran.radar.array import mmwcas_array
from metamoran.radar.config import preset

N_POINTS = 500
LITERAL_SHIFTS = 2


def _setup():
    config = preset("range-60m").with_(n_loops=1)
    channels = elevation_zero_channels(mmwcas_array())
    rng = np.random.default_rng(0)
    azimuth = np.radians(np.linspace(-15, 15, N_POINTS))
    ranges = 31.0 + 3.0 * np.abs(np.sin(3 * azimuth))
    points = np.column_stack([ranges * np.sin(azimuth), ranges * np.cos(azimuth),
                              np.zeros(N_POINTS)])
    reference = float(ranges.min())
    contour = Contour(points, np.arange(N_POINTS), np.zeros(N_POINTS, int),
                      np.ones(N_POINTS, bool), reference, ranges - reference)
    truth = points[::25]
    samples = synthesize_template(truth, config, channels,
                                  amplitudes=np.exp(1j * rng.uniform(0, 6.3, len(truth))))
    samples += 0.5 * (rng.standard_normal(samples.shape) + 1j * rng.standard_normal(samples.shape))
    return config, channels, contour, samples


def run() -> list[dict]:
    config, channels, contour, samples = _setup()
    grid = depth_grid(config, min_depth_m=0.5, max_depth_m=58.3)
    fast_s = median_seconds(
        lambda: matched_filter(samples, contour, config, channels, depths_m=grid),
        repeat=3, warmup=0,
    )
    subset = grid[:: grid.size // LITERAL_SHIFTS][:LITERAL_SHIFTS]
    literal_subset_s = median_seconds(
        lambda: matched_filter_literal(samples, contour, config, channels, depths_m=subset),
        repeat=3, warmup=0,
    )
    literal_s = literal_subset_s * grid.size / LITERAL_SHIFTS
    return [record(
        "matched_filter", fast_s, baseline="matched_filter_literal",
        baseline_median_s=literal_s, target_ratio=100, n_points=N_POINTS,
        n_shifts=int(grid.size), n_channels=channels.n_channels,
        baseline_extrapolated_from_shifts=LITERAL_SHIFTS,
    )]
