"""One version's simulate CPU seconds for scenes of a stratum (seed 1), warm process."""
import sys, time, json, numpy as np
import finufft  # noqa: F401  (its one-off import, 0.3 s, kept out of both timings)
from metamoran.eval.suite import paper_suite
from metamoran.eval.scene import simulated_scene_capture
import metamoran.sim.radar_signal as rs
stratum, indices, tag = sys.argv[1], [int(x) for x in sys.argv[2].split(",")], sys.argv[3]
specs = [s for s in paper_suite(seed=1) if s["stratum"] == stratum]
simulated_scene_capture(specs[indices[0]])  # warm-up: lazy imports, caches
out = {}
for k in indices:
    t = time.process_time(); cap = simulated_scene_capture(specs[k]); dt = time.process_time() - t
    cube = np.asarray(cap.radar_cube())
    parts = cube.view(np.float32)
    assert np.all(parts == np.rint(parts))
    np.save(f"/tmp/tones/cube_{tag}_{k}.npy", parts.astype(np.int16))
    out[k] = dt
print(json.dumps({"file": rs.__file__, "cpu_s": out}))
