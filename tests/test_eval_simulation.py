"""The evaluation's fast simulation path gives the data ``metamoran simulate`` writes.

- :func:`metamoran.sim.bundle.simulated_capture` (in memory, frame 1 only) against
  :func:`metamoran.io.capture.load_capture` of the bundle
  :func:`metamoran.sim.bundle.simulate_capture` writes: every field equal, the radar
  frame bit for bit.
- ``simulate_frames(keep_frames=...)`` against the full simulation, with moving and
  static scatterers and a half-empty first frame.
- The fast noise addition and int16 quantisation against their literal forms.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from metamoran.eval.scene import pipeline_reads_image
from metamoran.io.capture import load_capture
from metamoran.io.mmwcas import quantize_to_int16
from metamoran.radar.array import mmwcas_array
from metamoran.radar.config import PRESETS
from metamoran.sim.bundle import PROCESSED_FRAME, simulate_capture, simulated_capture
from metamoran.sim.radar_signal import quantize_int16, simulate_frames
from metamoran.sim.radar_signal.receiver import _add_noise
from metamoran.sim.scatterers import ScattererSet, concat_scatterers
from metamoran.types import Capture, Instance, Segmentation

ARRAY = mmwcas_array()


def _assert_same_capture(memory, disk):
    assert memory.config == disk.config
    assert memory.frame_index == disk.frame_index == PROCESSED_FRAME
    assert memory.frames.n_frames == disk.frames.n_frames
    frame_memory, frame_disk = memory.radar_cube(), disk.radar_cube()
    assert frame_memory.dtype == frame_disk.dtype == np.complex64
    assert frame_memory.tobytes() == frame_disk.tobytes()  # bit for bit, signed zeros too
    np.testing.assert_array_equal(memory.array.tx_positions_m, disk.array.tx_positions_m)
    np.testing.assert_array_equal(memory.array.rx_positions_m, disk.array.rx_positions_m)
    assert (memory.camera.width, memory.camera.height) == (disk.camera.width,
                                                           disk.camera.height)
    np.testing.assert_array_equal(memory.camera.K, disk.camera.K)
    np.testing.assert_array_equal(np.ravel(memory.camera.dist), np.ravel(disk.camera.dist))
    np.testing.assert_array_equal(memory.extrinsics.rotation, disk.extrinsics.rotation)
    np.testing.assert_array_equal(memory.extrinsics.translation_m,
                                  disk.extrinsics.translation_m)
    for name in ("image", "mono_depth_m", "lidar_m"):
        a, b = getattr(memory, name), getattr(disk, name)
        assert (a is None) == (b is None), name
        if a is not None:
            assert a.dtype == b.dtype and a.shape == b.shape, name
            assert a.tobytes() == b.tobytes(), name
    assert (memory.segmentation is None) == (disk.segmentation is None)
    if memory.segmentation is not None:
        pairs = zip(memory.segmentation.instances, disk.segmentation.instances, strict=True)
        for a, b in pairs:
            assert (a.id, a.label, a.score) == (b.id, b.label, b.score)
            np.testing.assert_array_equal(np.asarray(a.mask, bool), b.mask)
    assert memory.truth == disk.truth
    assert memory.calibration is None and disk.calibration is None


def test_in_memory_capture_equals_the_written_bundle(tmp_path):
    # a partly occluded depth scene: radar, camera render, segmentation, mono depth, lidar
    bundle = simulate_capture("depth-plos", tmp_path / "b", seed=3, index=1)
    disk = load_capture(bundle)
    memory = simulated_capture("depth-plos", seed=3, index=1)
    _assert_same_capture(memory, disk)
    assert disk.image is not None and disk.segmentation.instances and disk.lidar_m.size
    with pytest.raises(ValueError, match="not simulated"):
        memory.frames.frame(0)  # only the processed frame was simulated
    # without the RGB image (what the evaluation simulates): everything else identical
    unshaded = simulated_capture("depth-plos", seed=3, index=1, image=False)
    assert unshaded.image is None
    _assert_same_capture(unshaded, replace(disk, image=None))
    assert not pipeline_reads_image(unshaded)


def test_pipeline_reads_the_image_only_when_no_object_of_interest_is_segmented():
    mask = np.zeros((4, 5), bool)
    mask[1, 2] = True
    capture = Capture(root=Path("x"), config=PRESETS["ti-default"], array=ARRAY,
                      frames=None, mono_depth_m=np.ones((4, 5), np.float32),
                      segmentation=Segmentation((Instance(3, "tree", 0.9, mask),
                                                 Instance(4, "car", 0.8, mask))))
    assert not pipeline_reads_image(capture)
    empty_car = Instance(4, "car", 0.8, np.zeros((4, 5), bool))
    seg = Segmentation((Instance(3, "tree", 0.9, mask), empty_car))
    assert pipeline_reads_image(replace(capture, segmentation=seg))
    assert not pipeline_reads_image(replace(capture, segmentation=None))


def test_in_memory_capture_can_leave_out_the_camera_render_only():
    full = simulated_capture("reflectivity", seed=0, index=0)
    radar_only = simulated_capture("reflectivity", seed=0, index=0, camera=False)
    assert radar_only.image is None and radar_only.segmentation is None
    assert radar_only.mono_depth_m is None
    assert radar_only.radar_cube().tobytes() == full.radar_cube().tobytes()
    assert radar_only.lidar_m.tobytes() == full.lidar_m.tobytes()
    assert radar_only.truth == full.truth
    np.testing.assert_array_equal(radar_only.camera.K, full.camera.K)


def _moving_and_static_scatterers():
    rng = np.random.default_rng(4)
    positions = np.column_stack([rng.uniform(-3, 3, 12), rng.uniform(4, 12, 12),
                                 rng.uniform(-0.5, 1, 12)])
    velocities = np.zeros((12, 3))
    velocities[:4, 1] = [6.0, -3.0, 12.0, 0.5]
    amplitude = 0.3 * np.exp(2j * np.pi * rng.uniform(size=12))
    return ScattererSet(positions, amplitude, velocities)


@pytest.mark.parametrize("keep", [(1,), (0,), (1, 0)])
def test_kept_frames_are_bit_identical_to_the_full_simulation(keep):
    config = PRESETS["ti-default"].with_(n_loops=8)
    scatterers = _moving_and_static_scatterers()

    def simulate(**options):
        return simulate_frames(scatterers, config=config, array=ARRAY, n_frames=2,
                               rng=np.random.default_rng([7, 1]),
                               empty_leading_loops=(4, 0), **options)

    full = simulate()
    kept = simulate(keep_frames=keep)
    assert kept.shape == (len(keep),) + full.shape[1:]
    for position, frame in enumerate(keep):
        assert kept[position].tobytes() == full[frame].tobytes()
    assert np.all(full[0, :4] == 0) and np.any(full[0, 4:] != 0)
    with pytest.raises(ValueError, match="keep_frames"):
        simulate(keep_frames=(2,))


def test_noise_addition_equals_the_literal_complex_sum():
    rng_a, rng_b = np.random.default_rng(11), np.random.default_rng(11)
    size = (1 << 22) + 12345  # two blocks
    base = (np.arange(size) % 7 - 3 + 1j * (np.arange(size) % 5)).astype(np.complex64)
    fast = base.copy().reshape(1, -1)
    _add_noise(fast, rng_a, 9.0)
    literal = base.copy()
    rail = np.float32(9.0 / np.sqrt(2.0))
    (stream,) = rng_b.spawn(1)  # the frame's own stream (the only frame here)
    for start in range(0, size, 1 << 22):
        n = min(1 << 22, size - start)
        noise = stream.standard_normal((n, 2), dtype=np.float32) * rail
        literal[start:start + n] += noise[:, 0] + 1j * noise[:, 1]
    assert fast.reshape(-1).tobytes() == literal.tobytes()


def test_quantize_int16_equals_the_writers_rounding_and_clipping():
    values = np.array([0.5, 1.5, 2.5, -0.5, -0.2, -1.5, 40000.7, -40000.2, 3.49999, -0.0],
                      dtype=np.float32)
    cube = (values + 1j * values[::-1]).astype(np.complex64)
    pairs, _ = quantize_to_int16(cube)
    expected = (pairs[..., 0] + 1j * pairs[..., 1].astype(np.float32)).astype(np.complex64)
    assert quantize_int16(cube).tobytes() == expected.tobytes()  # -0.0 becomes +0.0 too
    with pytest.raises(ValueError, match="finite"):
        quantize_int16(np.array([np.nan + 0j], np.complex64))


def test_simulated_cube_is_quantised_in_place_to_the_same_words():
    """``simulate_frames`` rounds its own cube in place: the same bytes as the public
    ``quantize_int16`` of the float cube, with the same noise; clipping included (a
    strong near scatterer drives some samples past full scale)."""
    config = PRESETS["ti-default"].with_(n_loops=8)
    scatterers = _moving_and_static_scatterers()
    loud = ScattererSet(np.array([[0.0, 1.5, 0.0]]), np.array([25.0 + 0j]))

    def simulate(quantize):
        return simulate_frames(concat_scatterers([scatterers, loud]), config=config,
                               array=ARRAY, n_frames=2, rng=np.random.default_rng([7, 2]),
                               quantize=quantize)

    words = simulate(True)
    assert words.tobytes() == quantize_int16(simulate(False)).tobytes()
    parts = words.view(np.float32)
    clipped = (parts >= np.iinfo(np.int16).max) | (parts <= np.iinfo(np.int16).min)
    assert 0.0 < clipped.mean() < 0.9


def test_bystander_truths_are_the_other_objects_at_the_truth_instant():
    from metamoran.sim.bundle import bystander_truths, object_truth
    from metamoran.sim.scenarios import make_scene
    from metamoran.types import OBJECT_LABELS

    scene = make_scene("depth-los", seed=3, index=0)
    others = bystander_truths("depth-los", seed=3, index=0)
    expected = {o.instance_id for o in scene.objects
                if o.label in OBJECT_LABELS and not o.of_interest}
    assert expected and {t.id for t in others} == expected
    capture = simulated_capture("depth-los", seed=3, index=0, camera=False, lidar=False)
    target = next(o for o in scene.objects if o.of_interest)
    # the same instant as the bundle's truth.json
    time_s = capture.truth[0].extra["time_s"]
    assert object_truth(scene, target, time_s=time_s) == capture.truth[0]
    assert all(t.extra["time_s"] == time_s for t in others)
    some = sorted(expected)[:2]
    assert {t.id for t in bystander_truths("depth-los", seed=3, index=0, ids=tuple(some))} \
        == set(some)


def test_ranging_every_object_gives_the_target_the_result_it_gets_alone():
    from metamoran.eval.scene import score_capture
    from metamoran.sim.bundle import bystander_truths

    # a static car at 92.6 m beside parked cars: when every car's span was protected
    # from the clutter cancellation at once, it was ranged 35 m short in this scene
    spec = {"scenario": "long-range-static", "seed": 0, "index": 14}
    capture = simulated_capture(**spec, image=False)
    others = bystander_truths(**spec)
    alone = score_capture(capture, scenario=spec["scenario"], spec=spec)
    every = score_capture(capture, scenario=spec["scenario"], spec=spec, bystanders=others)
    assert every["objects"] == alone["objects"]
    assert abs(alone["objects"][0]["depth_error_m"]["metamoran"]) < 0.5
    assert "bystanders" not in alone
    assert [b["id"] for b in every["bystanders"]] == [t.id for t in others]
    for entry in every["bystanders"]:
        assert entry["beyond_passband"] == (entry["truth_depth_m"]
                                            > capture.config.if_passband_range_m)


def test_a_bystander_scene_scores_its_uncut_bystanders():
    from metamoran.eval.scene import evaluate_scene
    from metamoran.fusion.geometry import mask_cut_by_frame

    record = evaluate_scene({"scenario": "depth-los", "seed": 3, "index": 0})
    capture = simulated_capture("depth-los", seed=3, index=0, image=False, lidar=False)
    target = capture.truth[0].id
    uncut = {inst.id for inst in capture.segmentation.instances
             if inst.label in ("car", "person", "stop sign") and inst.id != target
             and inst.mask.any() and not mask_cut_by_frame(inst.mask)}
    assert uncut and {b["id"] for b in record["bystanders"]} == uncut
    assert all(0.0 <= b["visible_fraction"] <= 1.0 for b in record["bystanders"])


def test_a_depth_scene_in_radar_only_mode_scores_no_radar_object_as_the_target():
    """The segmentation missed this scene's person (10 m, behind a cart): the pipeline
    runs radar-only, whose object 1 is the strongest radar cluster, not instance 1."""
    from metamoran.eval.scene import RADAR_ONLY_STATUS, evaluate_scene

    record = evaluate_scene({"scenario": "depth-plos", "seed": 0, "index": 58})
    assert record["mode"] == "radar_only"
    (obj,) = record["objects"]
    assert obj["status"] == RADAR_ONLY_STATUS
    assert obj["depth_m"].get("metamoran") is None and obj["depth_error_m"] == {}
