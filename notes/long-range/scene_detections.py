"""The moving detections of one long-range-moving evaluation scene (range, azimuth,
velocity, SNR), beside its truth:

    python notes/long-range/scene_detections.py SEED INDEX N_FRAMES   # session 12: 1 1 1
"""
import sys
from metamoran.eval.scene import simulated_scene_capture
from metamoran.fusion.moving import moving_objects
seed, index, nf = int(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3])
spec = {"scenario": "long-range-moving", "seed": seed, "index": index, "moving_frames": nf}
cap = simulated_scene_capture(spec)
t = cap.truth[0]
print("truth", t.label, round(t.depth_m,2), t.azimuth_deg)
cube = cap.radar_cube() if nf == 1 else cap.radar_cubes(nf)
for d in moving_objects(cap, cube=cube):
    print({k: (round(v, 2) if isinstance(v, float) else v) for k, v in d.items() if k in ("range_m","azimuth_deg","velocity_mps","snr_db","doppler_integrated","frames_integrated")})
