import json, shutil, os, numpy as np, sys
sys.path.insert(0, '/work/main/src')
from metamoran.io.mmwcas import open_mmwcas
from metamoran.radar.array import mmwcas_array
from pathlib import Path
src = Path('/tmp/audit/cap'); dst = Path('/tmp/audit/cap_adc')
shutil.rmtree(dst, ignore_errors=True); dst.mkdir()
for f in src.iterdir():
    if f.name != 'radar': os.link(f, dst / f.name)
fr = open_mmwcas(src / 'radar')
cfg = fr.config
frames = np.stack([fr.frame(i) for i in range(fr.n_frames)])  # (F, loops, tx-id, rx, samples)
slot = frames[:, :, list(cfg.tx_order)]                          # chirp-slot order per contract
np.save(dst / 'adc.npy', slot.astype(np.complex64))
arr = mmwcas_array()
doc = json.loads((src / 'capture.json').read_text())
c = {k: v for k, v in cfg.to_dict().items() if k in ("start_freq_hz","slope_hz_per_s","sample_rate_hz","n_samples","n_loops","idle_time_s","ramp_end_time_s","adc_start_time_s","frame_period_s","tx_order")}
c["tx_positions_m"] = np.asarray(arr.tx_positions_m).tolist(); c["rx_positions_m"] = np.asarray(arr.rx_positions_m).tolist()
doc['radar'] = {"board": "other", "data": "adc.npy", "frame": 1, "config": c}
(dst / 'capture.json').unlink(); (dst / 'capture.json').write_text(json.dumps(doc, indent=1))
print(slot.shape, arr.element_spacing_m if hasattr(arr,'element_spacing_m') else '')
