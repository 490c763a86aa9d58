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

# ---- compare with the project's reader ------------------------------------------------
sys.path.insert(0, "/work/main/src")
from metamoran.io.mmwcas import open_mmwcas  # noqa: E402

proj = open_mmwcas(RADAR)
for f in range(n_frames):
    p = proj.frame(f)                                  # (loops, tx-id, rx, samples)
    m_txid = np.empty_like(mine[f])
    for k, tx in enumerate(tx_of_slot):
        m_txid[:, tx - 1] = mine[f][:, k]
    print(f"frame {f}: project shape {p.shape} dtype {p.dtype}; max |diff| = "
          f"{np.abs(p - m_txid).max():g}; identical = {np.array_equal(p, m_txid)}")
print("project timestamps_us:", proj.timestamps_us.tolist())

# ---- physics checks on frame 1 ------------------------------------------------------
z = mine[1]                                         # (loops, slot, rx, samples)
spec = np.fft.fft(z, axis=-1)
power = (np.abs(spec) ** 2).mean(axis=(0, 1, 2))
c0 = 299792458.0
rres = c0 / (2 * slope * N / fs)
top = np.argsort(power)[::-1][:8]
print(f"range resolution {rres:.4f} m, max range {c0 * fs / (2 * slope):.2f} m")
print("strongest range bins:", top.tolist(), "-> ranges", [round(b * rres, 2) for b in top])
pos = power[1:N // 2].sum()
neg = power[N // 2 + 1:].sum()
print(f"power in positive-frequency half / negative half = {pos / neg:.1f}")

# Beamform at the truth object's range with the REFERENCE geometry (86-element ULA).
truth = json.load(open(os.path.join(CAP, "truth.json")))["objects"][0]
tx_az = [11, 10, 9, 32, 28, 24, 20, 16, 12, 8, 4, 0]
tx_el = [6, 4, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0]
rx_az = [11, 12, 13, 14, 50, 51, 52, 53, 46, 47, 48, 49, 0, 1, 2, 3]
ula = {}
for k, tx in enumerate(tx_of_slot):
    if tx_el[tx - 1] != 0:
        continue
    for r in range(16):
        ula.setdefault(tx_az[tx - 1] + rx_az[r], (k, r))
pos_idx = sorted(ula)
print("ULA positions:", pos_idx[0], "...", pos_idx[-1], "count", len(pos_idx))
bin_t = int(round(truth["depth_m"] / rres))
x = np.array([spec[:, ula[p][0], ula[p][1], bin_t - 3:bin_t + 4].mean(axis=0) for p in pos_idx])
lam = c0 / (f_start + slope * adc_start + slope * N / fs / 2)
d = 0.5 * c0 / 76.8e9
angles = np.radians(np.linspace(-60, 60, 2401))
steer = np.exp(-1j * 2 * np.pi / lam * d * np.outer(np.array(pos_idx), np.sin(angles)))
bf = np.abs(steer.conj().T @ x) ** 2
bf = bf.sum(axis=1)
print(f"truth object {truth['id']} {truth['label']} depth {truth['depth_m']:.2f} m "
      f"azimuth span {truth['azimuth_deg']}; beam peak at range bins {bin_t-3}..{bin_t+3}: "
      f"{np.degrees(angles[np.argmax(bf)]):.2f} deg")
steer2 = np.exp(+1j * 2 * np.pi / lam * d * np.outer(np.array(pos_idx), np.sin(angles)))
bf2 = (np.abs(steer2.conj().T @ x) ** 2).sum(axis=1)
print(f"  (with the opposite phase convention the peak would be at "
      f"{np.degrees(angles[np.argmax(bf2)]):.2f} deg)")

# Range-azimuth map, top peaks (independent geometry), to compare with segmentation/pipeline
X = np.array([spec[:, ula[p][0], ula[p][1], :].mean(axis=0) for p in pos_idx])  # (86, N)
A = steer.conj().T @ X                                  # (angles, N)
P = np.abs(A) ** 2
for lo, hi in [(70, 80), (160, 175), (176, 186), (38, 45)]:
    sub = P[:, lo:hi]
    a, b = np.unravel_index(np.argmax(sub), sub.shape)
    print(f"bins {lo}-{hi}: peak at {((lo + b) * rres):.2f} m, azimuth {np.degrees(angles[a]):.2f} deg")
span = (np.degrees(angles) >= truth["azimuth_deg"][0]) & (np.degrees(angles) <= truth["azimuth_deg"][1])
mirror = (np.degrees(angles) >= -truth["azimuth_deg"][1]) & (np.degrees(angles) <= -truth["azimuth_deg"][0])
rb = slice(int(truth["depth_m"] / rres) - 2, int(truth["depth_m"] / rres) + 12)
best = np.unravel_index(np.argmax(P[span][:, rb]), P[span][:, rb].shape)
print(f"inside truth span: strongest cell at {(rb.start + best[1]) * rres:.2f} m, "
      f"{np.degrees(angles[span][best[0]]):.2f} deg; span/mirror power ratio "
      f"{P[span][:, rb].max() / P[mirror][:, rb].max():.1f}")
