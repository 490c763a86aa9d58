import numpy as np, sys
from metamoran.fusion.moving import detect_moving
from metamoran.radar.array import mmwcas_array
from metamoran.radar.config import PRESETS
array = mmwcas_array(); config = PRESETS["range-320m"]
rng = np.random.default_rng(int(sys.argv[1])); n = int(sys.argv[2])
shape = (config.n_loops, array.n_tx, array.n_rx, config.n_samples)
coh = integ = 0
for i in range(n):
    cube = (rng.standard_normal(shape, dtype=np.float32) + 1j * rng.standard_normal(shape, dtype=np.float32)).astype(np.complex64)
    for x in detect_moving(cube, config, array):
        print(i, round(x.range_m, 1), round(x.snr_db, 2), x.doppler_integrated, flush=True)
        integ += x.doppler_integrated; coh += not x.doppler_integrated
print("frames", n, "coherent", coh, "doppler_integrated", integ, flush=True)
