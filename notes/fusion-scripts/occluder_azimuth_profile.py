"""occluder_azimuth_profile.py SCENARIO SEED INDEX [RANGE_M ...]: the target's P(d) peaks,
the spans of the instances overlapping it, and the azimuth profile (dB over the heatmap
floor, -2..20 deg) of the samples its matched filter sees at each RANGE_M
(notes/fusion-accuracy.md, session 21; PYTHONPATH picks the code)."""
import sys
import numpy as np
from scipy.signal import find_peaks
from metamoran.eval.scene import _pipeline_options, simulated_scene_capture
from metamoran.eval.suite import paper_suite
from metamoran.fusion.heatmap import range_azimuth_heatmap
from metamoran.fusion.pipeline import run_pipeline
from metamoran.fusion.pipeline.run import _instance_spans
from metamoran.fusion.template import elevation_zero_channels

scenario, seed, index = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
spec = next(s for s in paper_suite(seed=seed)
            if s["scenario"] == scenario and s["index"] == index)
capture = simulated_scene_capture(spec)
options, _ = _pipeline_options(capture.truth)
result = run_pipeline(capture, options=options)
truth = capture.truth[0]
target = next(o for o in result.objects if o.id == truth.id)
diag = target.diagnostics
print(target.label, "truth", round(truth.depth_m, 2), "chosen", target.depth_m,
      "occluder (depth, far edge)", diag.get("occluder_depth_m"))
mf = diag["matched_filter"]
peaks, _ = find_peaks(mf.power)
top = peaks[np.argsort(mf.power[peaks])[::-1][:6]]
print("P(d) top peaks (m, relative)",
      [(round(float(mf.depths_m[k]), 2), round(float(mf.power[k] / mf.power.max()), 3))
       for k in top])
spans = _instance_spans(capture)
for inst in capture.segmentation.instances:
    if inst.id in spans and spans[inst.id].overlaps(diag["span"]):
        s = spans[inst.id]
        print("  instance", inst.id, inst.label,
              np.degrees([s.azimuth_min_rad, s.azimuth_max_rad]).round(2), "deg")
heatmap = range_azimuth_heatmap(diag["samples"], capture.config,
                                elevation_zero_channels(capture.array),
                                element_spacing_m=capture.array.element_spacing_m)
azimuth_deg = np.degrees(heatmap.azimuth_rad)
shown = (azimuth_deg > -2) & (azimuth_deg < 20)
for range_m in map(float, sys.argv[4:]):
    r = int(np.argmin(np.abs(heatmap.range_m - range_m)))
    level_db = 20 * np.log10(heatmap.magnitude[r - 1 : r + 2].max(axis=0) / heatmap.noise_floor())
    print(f"range {heatmap.range_m[r]:.2f} m: " + " ".join(
        f"{a:.1f}:{v:.0f}" for a, v in zip(azimuth_deg[shown][::2], level_db[shown][::2])))
