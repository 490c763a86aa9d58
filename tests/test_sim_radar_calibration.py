"""The simulator against the paper's radar measurements (REFERENCE.md §2, Sec. 9-10).

Each test simulates the scenario's scenes and measures them the way the paper did, with
plain processing written out here (Hann-windowed range FFT, FFT beamforming over the
86-element azimuth ULA of ``mmwcas_array()``); moving targets go through the pipeline's
moving-target detector instead (what the pipeline reports is what is compared). Targets
(paper): from 10 to 50 m the beamformed peak falls 16.7x (car), 63x (person), 4.4x
(sign); at 4 m orientation changes the peak up to 21x (car) and 1.68x (sign); static
cars are found to ~90 m in clutter, persons and signs fade by ~60 m; moving car, sign,
person are detected to 305, 298, 229 m after Doppler processing. Bounds are
a factor of 2 on ratios and +-25 % on ranges; where the physics of the simulator does
not reach the paper's figure the test is an ``xfail(strict=True)`` that states the
measured number (so it turns into a failure if the behaviour changes).

What the paper's numbers are (Sec. 9.1-9.2, 10.2), and how they are measured here:
the reflectivity ratio is of the beamformed peak (magnitude) of 81 LOS settings whose
"variations are due to different orientations" (Fig. caption), so the median over 7
random yaws is compared (3 yaws were too few once the ground bounce spreads the ratios
over 7-47x); the orientation ratio is max/min over the 8 car and 7 sign angles at 4 m;
the moving-target ranges are the farthest swept range at which the pipeline's own
moving-target detector (``fusion.moving.detect_moving``, 0.01 false alarms per frame) finds
the target on full ``long-range-moving`` scenes (seeds 1-2; the paper's wording is "the
received signal strength ... hits the noise floor", a weaker criterion than a 13.5 dB
threshold, see notes/long-range.md Session 3);
"static cars detected to 90 m, persons and signs to ~60 m" is a statement about the
pipeline's detections, measured here by the target's peak over an OS-CFAR reference
level. The scenes include the ground bounce (4-path) of targets and compact clutter
(``objects.with_ground_bounce``); the radar height (1 m) is not given by the paper.
"""

from __future__ import annotations

from functools import cache

import numpy as np
import pytest

from metamoran.constants import SPEED_OF_LIGHT_M_PER_S
from metamoran.fusion.moving import sweep_detection_range
from metamoran.radar.array import mmwcas_array
from metamoran.sim.bundle import object_truth
from metamoran.sim.radar_signal import simulate_scene
from metamoran.sim.scenarios import (
    ORIENTATION_CAR_YAWS_DEG,
    ORIENTATION_SIGN_YAWS_DEG,
    make_scene,
    scene_config,
)

pytestmark = pytest.mark.slow

ARRAY = mmwcas_array()
ULA_TX, ULA_RX = ARRAY.azimuth_ula()
N_ANGLE_BINS = 256


def _range_of_bins(config, n_fft):
    return (np.arange(n_fft) * config.sample_rate_hz / n_fft / config.slope_hz_per_s
            * SPEED_OF_LIGHT_M_PER_S / 2)


def _static_image(scene, *, noise=False, seed=0):
    """|range x azimuth| image of frame 0 (loops averaged), and the bin ranges."""
    config = scene_config(scene)
    cube = simulate_scene(scene, config=config, n_frames=1, seed=seed, noise=noise,
                          quantize=noise)[0]
    chirp = cube.mean(axis=0)[ULA_TX, ULA_RX]  # (86, N)
    spectrum = np.fft.fft(chirp * np.hanning(config.n_samples), axis=-1)
    image = np.abs(np.fft.fftshift(np.fft.fft(spectrum, n=N_ANGLE_BINS, axis=0), axes=0))
    # x grows to the right and the IF phase is +2 pi f0 tau: positive azimuth, negative bins
    azimuth_deg = -np.degrees(np.arcsin(np.fft.fftshift(np.fft.fftfreq(N_ANGLE_BINS)) * 2))
    return image, _range_of_bins(config, config.n_samples), azimuth_deg


def _object_peak(scene, *, window_m=3.0):
    """Largest beamformed magnitude within +-window_m of the target's distance."""
    target = next(o for o in scene.objects if o.of_interest)
    truth = object_truth(scene, target)
    image, ranges, _ = _static_image(scene)
    near = np.abs(ranges - truth.depth_m - 0.5) < window_m
    return float(image[:, near].max())


# --- reflectivity (paper Sec. 9.1) ---------------------------------------------------


def _falloff(label, yaws):
    """Median (and all) 10 m / 50 m peak ratios over ``yaws``, same scene seed per yaw."""
    ratios = []
    for k, yaw in enumerate(yaws):
        near = make_scene("reflectivity", seed=k, label=label, distance_m=10.0, yaw_rad=yaw)
        far = make_scene("reflectivity", seed=k, label=label, distance_m=50.0, yaw_rad=yaw)
        ratios.append(_object_peak(near) / _object_peak(far))
    return float(np.median(ratios)), ratios


def _random_yaws(label, n=7, seed=7):
    rng = np.random.default_rng(seed)
    if label == "stop sign":
        return rng.uniform(-np.pi / 3, np.pi / 3, n)
    return rng.uniform(0, 2 * np.pi, n)


def test_car_peak_falls_like_the_paper_from_10_to_50_m():
    median, ratios = _falloff("car", _random_yaws("car"))
    print(f"car 10->50 m peak ratio: median {median:.1f} of {np.round(ratios, 1)} (paper 16.7)")
    assert 16.7 / 2 <= median <= 16.7 * 2


@pytest.mark.xfail(strict=True, reason="person falls ~13x over 7 yaws (paper 63x; 19.5x "
                   "before the ground bounce): specular body segments fall like a point "
                   "(25x) and the ground bounce adds power at 50 m; see notes")
def test_person_peak_falls_like_the_paper_from_10_to_50_m():
    median, ratios = _falloff("person", _random_yaws("person"))
    print(f"person 10->50 m ratio: median {median:.1f} of {np.round(ratios, 1)} (paper 63)")
    assert 63 / 2 <= median <= 63 * 2


@pytest.mark.xfail(strict=True, reason="sign off face-on falls ~17.5x over 7 yaws (paper "
                   "4.4x; 12x before the ground bounce); only an exactly face-on sign falls "
                   "~5x (near-field mirror); see notes")
def test_sign_peak_falls_like_the_paper_from_10_to_50_m():
    median, ratios = _falloff("stop sign", _random_yaws("stop sign"))
    print(f"sign 10->50 m ratio: median {median:.1f} of {np.round(ratios, 1)} (paper 4.4)")
    assert 4.4 / 2 <= median <= 4.4 * 2


def test_face_on_sign_falls_about_1_over_r_as_a_near_field_mirror():
    """Exactly face-on in azimuth the sign face is a mirror within its near field, so its
    peak falls ~5x (1/R) from 10 to 50 m, not 25x: the paper's 4.4x."""
    median, _ = _falloff("stop sign", [0.0])
    assert 4.4 / 2 <= median <= 4.4 * 2


# --- orientation (paper Sec. 9.2) -----------------------------------------------------


@cache
def _orientation_ratio(label, yaws_deg):
    """max/min of the 4 m peaks over ``yaws_deg`` (a tuple; cached: two tests use it)."""
    peaks = [_object_peak(make_scene("orientation", seed=0, label=label,
                                     yaw_rad=np.deg2rad(y))) for y in yaws_deg]
    return max(peaks) / min(peaks), peaks


def test_sign_orientation_changes_peak_little():
    ratio, _ = _orientation_ratio("stop sign", ORIENTATION_SIGN_YAWS_DEG)
    print(f"sign orientation ratio at 4 m: {ratio:.2f} (paper 1.68)")
    assert 1.68 / 2 <= ratio <= 1.68 * 2


@pytest.mark.xfail(strict=True, reason="car orientation ratio at 4 m 3.5x (paper 21x), "
                   "with or without the ground bounce (its paths fall into other 4.2 cm "
                   "bins at 4 m): wheel housings and corners keep quarter views bright")
def test_car_orientation_changes_peak_up_to_21x():
    ratio, peaks = _orientation_ratio("car", ORIENTATION_CAR_YAWS_DEG)
    print(f"car orientation ratio at 4 m: {ratio:.2f} (paper 21)")
    assert 21 / 2 <= ratio <= 21 * 2


def test_car_side_is_its_strongest_orientation():
    _, peaks = _orientation_ratio("car", ORIENTATION_CAR_YAWS_DEG)
    strongest = ORIENTATION_CAR_YAWS_DEG[int(np.argmax(peaks))]
    assert strongest % 180 == 90  # broadside, as the paper found


# --- moving targets after Doppler processing (paper Sec. 10.2) --------------------------

MOVING_SEEDS = (1, 2)
"""Scene seeds of the moving-target sweeps (seed 0 is the evaluation's test set)."""

MOVING_RANGES_M = {
    "car": (305.0,),
    "stop sign": (298.0,),
    "person": (172.0, 229.0, 286.0),
}
"""Target distances swept per class. The person's: the two bounds (0.75 and 1.25 x 229 m)
and the paper's range (a person frame costs ~4.3 s CPU; a 10 m grid is in
notes/long-range.md, Session 3). For the car and the stop sign 1.25 x the paper's range
(381 m, 372 m) lies beyond the 60 cm preset's maximum range (357 m; the scenario places
targets only to 311 m, the IF filter's usable band), so no detection can exceed the upper
bound; a detection at the paper's range itself is then what "farthest detected range within
+-25 %" requires, and only that range is simulated (a car frame costs ~11 s CPU, a sign
frame ~18 s: their PO facets). The whole test takes ~90 s CPU."""


def _farthest_detected_m(label, n_frames=1):
    """Farthest swept range at which :func:`detect_moving` finds the target in at least
    half of :data:`MOVING_SEEDS`, with the sweep itself (full ``long-range-moving`` scenes:
    clutter, ground multipath, thermal noise, int16 quantisation; the detector's default
    0.01 false alarms per frame, coherent and Doppler-integrating detectors; with
    ``n_frames`` > 1 consecutive frames, also the frame-integrating one).

    Not "every range up to it" (``RangeSweep.max_detection_range_m``): with a 1 m radar
    the ground bounce puts fades into the range axis (the paper's stop sign too shows
    strong variations), and the paper reports the farthest range its target was seen.
    Returns NaN when no swept range qualifies.
    """
    sweep = sweep_detection_range(MOVING_RANGES_M[label], labels=(label,),
                                  seeds=MOVING_SEEDS, n_frames=n_frames)[label]
    rates = sweep.detection_rate
    print(f"moving {label}: range {sweep.range_m} m, detected in {rates} of seeds "
          f"{MOVING_SEEDS}, median SNR {np.round(sweep.median_snr_db(), 1)} dB")
    reached = sweep.range_m[rates >= 0.5]
    return float(reached.max()) if reached.size else float("nan")


_PERSON_TOO_WEAK = pytest.mark.xfail(
    strict=True, reason="walking person: detected at none of 172, 229, 286 m (seeds 1-2; "
    "paper 229 m). On a 10 m grid (seeds 1-6) the same detector finds it to 170 m in 5 of "
    "6 seeds and at none of 180-250 m (with the gait frozen, as before session 12: 230 and "
    "240 m in 2 of 6): two-ray fades of the 1 m radar (legs at 0.43 m: null at 223 m; "
    "arms/torso at 1.1-1.2 m: nulls at 192/209 m) on a walker whose strongest free-space "
    "Doppler line is a -10 dBsm leg smeared by its swing; see notes/long-range.md "
    "Sessions 3 and 12")


@pytest.mark.parametrize("label, paper_range_m", [
    ("car", 305.0), ("stop sign", 298.0),
    pytest.param("person", 229.0, marks=_PERSON_TOO_WEAK),
])
def test_moving_target_detected_near_paper_range(label, paper_range_m):
    farthest_m = _farthest_detected_m(label)
    print(f"moving {label}: farthest detected {farthest_m} m (paper {paper_range_m} m)")
    assert 0.75 * paper_range_m <= farthest_m <= 1.25 * paper_range_m


def test_moving_person_detected_near_paper_range_over_four_frames():
    """The same criterion with the frame-integrating detector over 4 frames (0.4 s,
    ``metamoran run --moving-frames 4``), the walker's gait swinging through them: 172 m
    in both seeds, 229 m in seed 1 only (SNR 13.3 dB: a thin margin, in the 1 m radar's
    225-245 m two-ray lobe; with the gait frozen, before session 12, it was seed 2 at
    13.5 dB), 286 m in neither; ~50 s CPU."""
    farthest_m = _farthest_detected_m("person", n_frames=4)
    assert 0.75 * 229.0 <= farthest_m <= 1.25 * 229.0


# --- static targets in clutter (paper Sec. 10.2) -----------------------------------------

DETECTION_THRESHOLD_DB = 13.0
"""Peak over the median of the reference cells that an ordered-statistic CFAR (k = N/2,
robust to the discrete clutter of the sites) needs for Pfa ~ 1e-5 to 1e-6 (Richards,
*Fundamentals of Radar Signal Processing*, Sec. 6.5)."""


def _static_scnr_db(label, distance_m, seed):
    """Target peak over the local clutter-plus-noise level in its azimuth span (dB).

    The target peak is the largest cell of the target-only, noise-free image within the
    truth azimuth span (+-1 bin) and depth .. depth + 3 m; the interference is the mean
    median of the full noisy image (clutter + noise) over the same azimuths at depth
    -12..-4 m and depth +6..+14 m, the reference cells of an OS-CFAR detector.
    """
    scene = make_scene("long-range-static", seed=seed, label=label, distance_m=distance_m)
    target = next(o for o in scene.objects if o.of_interest)
    truth = object_truth(scene, target)
    only = type(scene)(objects=(target,), ground_z_m=scene.ground_z_m, meta=scene.meta)
    signal, ranges, azimuth = _static_image(only)
    full, _, _ = _static_image(scene, noise=True, seed=seed)
    lo, hi = truth.azimuth_deg
    az = np.flatnonzero((azimuth >= lo - 0.5) & (azimuth <= hi + 0.5))
    az = np.arange(max(az.min() - 1, 0), min(az.max() + 2, len(azimuth)))
    depth = truth.depth_m
    cells = (ranges >= depth - 0.3) & (ranges <= depth + 3.0)
    reference = ((ranges > depth - 12) & (ranges < depth - 4)) | (
        (ranges > depth + 6) & (ranges < depth + 14))
    peak = (signal[np.ix_(az, np.flatnonzero(cells))] ** 2).max()
    interference = np.median(full[np.ix_(az, np.flatnonzero(reference))] ** 2)
    return 10 * np.log10(peak / interference)


def _detected_fraction(label, distance_m, seeds=range(4)):
    values = [_static_scnr_db(label, distance_m, s) for s in seeds]
    return float(np.mean(np.array(values) >= DETECTION_THRESHOLD_DB)), values


def test_static_person_and_sign_are_detectable_at_20_m():
    for label in ("person", "stop sign"):
        fraction, values = _detected_fraction(label, 20.0, seeds=range(2))
        assert fraction >= 0.5, values


def test_static_car_stays_detectable_to_90_m_in_clutter():
    fraction, values = _detected_fraction("car", 90.0)
    print(f"static car at 90 m: SCNR {np.round(values, 1)} dB")
    assert fraction >= 0.5


@pytest.mark.xfail(strict=True, reason="static person/sign at 70 m still stand 25-30 dB "
                   "(person) and 37-39 dB (sign) above the OS-CFAR reference level (paper: "
                   "lost by ~60 m); the sites' homogeneous clutter (asphalt backscatter, "
                   "diffuse walls) is far below a -4 dBsm target; see notes")
@pytest.mark.parametrize("label", ["person", "stop sign"])
def test_static_person_and_sign_fade_by_60_m(label):
    far, far_values = _detected_fraction(label, 70.0)
    print(f"static {label}: SCNR at 70 m {np.round(far_values, 1)} dB")
    assert far < 0.5
