"""SHA-256 (first 16 hex digits) of everything a simulated capture holds, for two scenes of
every scenario (seed 4): the processed radar frame, the image, the segmentation masks
(with ids, labels and scores), the monocular depth, the lidar points and the truth. Run
on two code versions to check that a refactor of the simulator changes nothing.

    PYTHONPATH=src python notes/sim-radar-scripts/scenario_capture_hashes.py
"""
import hashlib
import json

import numpy as np

from metamoran.sim.bundle import simulated_capture
from metamoran.sim.scenarios import SCENARIOS


def _digest(*arrays) -> str:
    digest = hashlib.sha256()
    for array in arrays:
        digest.update(b"none" if array is None else np.ascontiguousarray(array).tobytes())
    return digest.hexdigest()[:16]


def _text_digest(text: str) -> str:
    return hashlib.sha256(text.encode()).hexdigest()[:16]


for scenario in SCENARIOS:
    for index in (0, 1):
        capture = simulated_capture(scenario, seed=4, index=index)
        instances = [] if capture.segmentation is None else capture.segmentation.instances
        masks = _digest(*[i.mask for i in instances]) + ":" + ",".join(
            f"{i.id}{i.label}{i.score}" for i in instances)
        truth = json.dumps([repr(t) for t in (capture.truth or ())])
        print(scenario, index, "radar", _digest(capture.radar_cube()),
              "image", _digest(capture.image), "masks", _text_digest(masks),
              "mono", _digest(capture.mono_depth_m), "lidar", _digest(capture.lidar_m),
              "truth", _text_digest(truth), flush=True)
