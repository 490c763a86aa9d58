"""Moving targets the camera segments: static-path depth vs the Doppler detections in
their span (session 8).

movers_in_view.py OUT.json SCENARIO:SEED:INDEX ...   (PYTHONPATH=src)

For each scene: the target's truth, the fusion result as `metamoran run` gives it
(status, depth, confidence, rule, search window) and every moving detection whose
azimuth interval overlaps the object's span (range, velocity, SNR).
"""
import json
import math
import sys

from metamoran.fusion.association import associate_moving
from metamoran.fusion.moving import detect_moving
from metamoran.fusion.pipeline import PipelineOptions, run_pipeline
from metamoran.sim.bundle import simulated_capture

rows = []
for item in sys.argv[2:]:
    scen, seed, idx = item.split(":")
    cap = simulated_capture(scen, seed=int(seed), index=int(idx), image=False)
    res = run_pipeline(cap, options=PipelineOptions())
    dets = detect_moving(cap.radar_cube(), cap.config, cap.array)
    truths = {int(t.id): t for t in cap.truth or ()}
    for obj in res.objects:
        if obj.azimuth_deg is None:
            continue
        span = tuple(math.radians(a) for a in obj.azimuth_deg)
        matched = [m.detection_index for m in associate_moving(dets, [span])]
        t = truths.get(int(obj.id))
        rows.append({
            "item": item, "id": int(obj.id), "label": obj.label,
            "truth_m": None if t is None else t.depth_m,
            "truth_moving": None if t is None else bool(t.moving),
            "status": obj.status, "depth_m": obj.depth_m, "confidence": obj.confidence,
            "mono_m": obj.monocular_depth_m, "notes": obj.notes,
            "static": obj.diagnostics.get("static_choice"),
            "doppler": [{"range_m": dets[i].range_m, "velocity_mps": dets[i].velocity_mps,
                         "snr_db": dets[i].snr_db} for i in matched],
        })
    print(item, [(r["id"], r["label"], r["status"], r["depth_m"] and round(r["depth_m"], 2),
                  r["truth_m"] and round(r["truth_m"], 2),
                  [round(d["range_m"], 2) for d in r["doppler"]])
                 for r in rows if r["item"] == item], flush=True)
json.dump(rows, open(sys.argv[1], "w"), indent=1, default=float)
