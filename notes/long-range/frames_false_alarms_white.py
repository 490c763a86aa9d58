import numpy as np, sys, json
from metamoran.fusion.moving import detect_moving
from metamoran.radar.array import mmwcas_array
from metamoran.radar.config import PRESETS
array = mmwcas_array(); config = PRESETS["range-320m"]
rng = np.random.default_rng(int(sys.argv[1])); n = int(sys.argv[2])
shape = (2, config.n_loops, array.n_tx, array.n_rx, config.n_samples)
c1 = c2 = i1 = 0
for i in range(n):
    cube = ((rng.standard_normal(shape) + 1j * rng.standard_normal(shape)) * 30).astype(np.complex64)
    d = detect_moving(cube, config, array)
    for x in d:
        print(i, round(x.range_m, 1), round(x.snr_db, 1), x.doppler_integrated, x.frames_integrated, flush=True)
print("frames", n, flush=True)
