import sys, json
import numpy as np
from metamoran.fusion.moving import sweep_detection_range
label = sys.argv[1]; seeds = tuple(int(s) for s in sys.argv[2].split(','))
ranges = [float(r) for r in sys.argv[3].split(',')]; nf = int(sys.argv[4])
for r in ranges:
    sw = sweep_detection_range([r], labels=(label,), seeds=seeds, n_frames=nf)[label]
    print(json.dumps({"label": label, "range_m": r, "n_frames": nf, "detected": sw.detected[0].tolist(),
                      "snr_db": [None if not np.isfinite(v) else round(float(v), 2) for v in sw.snr_db[0]],
                      "err_m": [None if not np.isfinite(v) else round(float(v), 2) for v in sw.range_error_m[0]]}), flush=True)
