"""Independent MMWCAS reader written from /work/shared/REFERENCE.md only (numpy + json).

Then compares with the project's reader (metamoran.io.mmwcas.open_mmwcas) and runs a few
physics checks (positive IF bin at the target's range, beam peak at the truth azimuth).
"""
import glob
import json
import os
import re
import sys

import numpy as np

CAP = sys.argv[1] if len(sys.argv) > 1 else "/tmp/audit/cap"
RADAR = os.path.join(CAP, "radar")
CHIPS = ["master", "slave1", "slave2", "slave3"]

# ---- configuration from the *.mmwave.json (REFERENCE §1 field names) ----------------
cfg_files = glob.glob(os.path.join(RADAR, "*.mmwave.json"))
assert len(cfg_files) == 1, cfg_files
doc = json.load(open(cfg_files[0]))
devs = doc["mmWaveDevices"]
by_id = {d["mmWaveDeviceId"]: d for d in devs}
rf0 = by_id[0]["rfConfig"]
prof = rf0["rlProfiles"][0]["rlProfileCfg_t"]
fr = rf0["rlFrameCfg_t"]
N = int(prof["numAdcSamples"])
L = int(fr["numLoops"])
C = int(fr["chirpEndIdx"]) - int(fr["chirpStartIdx"]) + 1
fs = prof["digOutSampleRate"] * 1e3
slope = prof["freqSlopeConst_MHz_usec"] * 1e12
f_start = prof["startFreqConst_GHz"] * 1e9
adc_start = prof["adcStartTimeConst_usec"] * 1e-6
iq_swap = int(devs[0]["rawDataCaptureConfig"]["rlDevDataFmtCfg_t"]["iqSwapSel"])
# TX (1-based, dev1 = TX1-3 ...) of each chirp slot, by mmWaveDeviceId and txEnable bit.
tx_of_slot = []
for k in range(int(fr["chirpStartIdx"]), int(fr["chirpEndIdx"]) + 1):
    senders = []
    for dev_id, d in by_id.items():
        for ch in d["rfConfig"]["rlChirps"]:
            c = ch["rlChirpCfg_t"]
            if c["chirpStartIdx"] <= k <= c["chirpEndIdx"]:
                m = int(c["txEnable"], 16)
                senders += [3 * dev_id + b + 1 for b in range(3) if m >> b & 1]
    assert len(senders) == 1, (k, senders)
    tx_of_slot.append(senders[0])
print(f"config: N={N} loops={L} chirps={C} fs={fs:g} slope={slope:g} iqSwap={iq_swap}")
print("TX of chirp slot k (1-based TX):", tx_of_slot,
      "REFERENCE expects TX(12-k):", tx_of_slot == [12 - k for k in range(12)])

# ---- file names -----------------------------------------------------------------------
names = sorted(os.listdir(RADAR))
pat = re.compile(r"^(master|slave[123])_(\d{4})_(data|idx)\.bin$")
bins = [n for n in names if pat.match(n)]
others = [n for n in names if not pat.match(n)]
print("chip files:", bins, "other files:", others)

frame_values = N * C * L * 4 * 2          # int16 values per chip frame (REFERENCE)
frame_bytes = frame_values * 2


def read_idx(path):
    raw = open(path, "rb").read()
    tag, ver, flags, num_idx = np.frombuffer(raw[:16], "<u4")
    data_size = int(np.frombuffer(raw[16:24], "<u8")[0])
    recs = []
    for i in range(num_idx):
        r = raw[24 + 48 * i: 24 + 48 * (i + 1)]
        size = int(np.frombuffer(r[28:32], "<u4")[0])
        ts = int(np.frombuffer(r[32:40], "<u8")[0])
        off = int(np.frombuffer(r[40:48], "<u8")[0])
        recs.append((size, ts, off))
    return dict(tag=int(tag), version=int(ver), flags=int(flags), num_idx=int(num_idx),
                data_size=data_size, idx_len=len(raw), records=recs)


# ---- decode frames (REFERENCE: fastest first RX(4), sample, chirp(12), loop; I,Q) -----
def decode_frame(fi, n_files_index="0000"):
    per_chip = []
    for chip in CHIPS:
        idx = read_idx(os.path.join(RADAR, f"{chip}_{n_files_index}_idx.bin"))
        size, ts, off = idx["records"][fi]
        assert size == frame_bytes, (chip, size, frame_bytes)
        with open(os.path.join(RADAR, f"{chip}_{n_files_index}_data.bin"), "rb") as f:
            f.seek(off)
            v = np.frombuffer(f.read(frame_bytes), "<i2").astype(np.float32)
        i, q = (v[1::2], v[0::2]) if iq_swap else (v[0::2], v[1::2])
        z = (i + 1j * q).reshape(L, C, N, 4)          # C order: loop slowest ... RX fastest
        per_chip.append(z)
    z = np.concatenate(per_chip, axis=3)               # (loops, slot, samples, rx16)
    return z.transpose(0, 1, 3, 2)                     # (loops, slot, rx16, samples)


for chip in CHIPS:
    idx = read_idx(os.path.join(RADAR, f"{chip}_0000_idx.bin"))
    dsize = os.path.getsize(os.path.join(RADAR, f"{chip}_0000_data.bin"))
    print(chip, {k: v for k, v in idx.items() if k != "records"}, "records:", idx["records"],
          "data file bytes:", dsize, "frames:", dsize / frame_bytes)

n_frames = read_idx(os.path.join(RADAR, "master_0000_idx.bin"))["num_idx"]
mine = [decode_frame(f) for f in range(n_frames)]

