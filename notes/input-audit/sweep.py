"""Bad-input sweep: one fault per copy of /tmp/audit/cap, run the CLI, record the outcome."""
import hashlib
import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
from PIL import Image

BASE = Path("/tmp/audit/cap")
WORK = Path("/tmp/audit/cases")
MM = ["/work/main/.venv/bin/metamoran"]
ENV = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1", MKL_NUM_THREADS="1")
SENTINEL = '{"sentinel": "previous result, must survive a failed run"}\n'


def fresh(name):
    d = WORK / name
    if d.exists():
        shutil.rmtree(d)
    shutil.copytree(BASE, d, copy_function=os.link)  # hard links: unlink before editing!
    return d


def own(p):
    """Break the hard link so p can be edited without touching the base capture."""
    p = Path(p)
    data = p.read_bytes()
    p.unlink()
    p.write_bytes(data)
    return p


def jedit(p, fn):
    p = Path(p)
    doc = json.loads(p.read_text())
    doc = fn(doc) or doc
    p.unlink()
    p.write_text(json.dumps(doc))


def npsave(p, arr, **kw):
    p = Path(p)
    p.unlink(missing_ok=True)
    with open(p, "wb") as f:
        np.save(f, arr, **kw)


def depth():
    return np.load(BASE / "mono_depth.npy")


def seg_edit(fn):
    return lambda d: jedit(d / "segmentation.json", fn)


def set_key(path, value):
    def f(doc):
        cur = doc
        for k in path[:-1]:
            cur = cur[k]
        if value is DELETE:
            del cur[path[-1]]
        else:
            cur[path[-1]] = value
    return f


DELETE = object()


def mmw_edit(fn):
    return lambda d: jedit(d / "radar/radar.mmwave.json", fn)


def all_devs(fn):
    def f(doc):
        for dev in doc["mmWaveDevices"]:
            fn(dev)
    return f


def truncate(p, n):
    p = Path(p)
    data = p.read_bytes()
    p.unlink()
    p.write_bytes(data[:n] if n >= 0 else data[:len(data) + n])


CASES = {}


def case(name, run_args=None, note=""):
    def deco(fn):
        CASES[name] = (fn, run_args, note)
        return fn
    return deco


# ---- capture.json -------------------------------------------------------------------
@case("no_capture_json")
def _(d): (d / "capture.json").unlink()


@case("capture_json_invalid")
def _(d): truncate(d / "capture.json", 100)


@case("capture_json_is_list")
def _(d): (d / "capture.json").unlink(); (d / "capture.json").write_text("[1, 2]")


@case("capture_version_2")
def _(d): jedit(d / "capture.json", set_key(["version"], 2))


@case("capture_format_wrong")
def _(d): jedit(d / "capture.json", set_key(["format"], "metamoran.result"))


@case("capture_missing_radar")
def _(d): jedit(d / "capture.json", set_key(["radar"], DELETE))


@case("capture_width_string")
def _(d): jedit(d / "capture.json", set_key(["camera", "width"], "1224"))


@case("capture_K_2x3")
def _(d): jedit(d / "capture.json", set_key(["camera", "K"], [[1000, 0, 611.5], [0, 1000, 511.5]]))


@case("capture_frame_out_of_range")
def _(d): jedit(d / "capture.json", set_key(["radar", "frame"], 5))


@case("capture_frame_float")
def _(d): jedit(d / "capture.json", set_key(["radar", "frame"], 1.0))


@case("capture_board_unknown")
def _(d): jedit(d / "capture.json", set_key(["radar", "board"], "awr1843"))


@case("capture_R_not_rotation")
def _(d): jedit(d / "capture.json", set_key(["extrinsics", "R"], [[1, 0, 0], [0, 1, 0], [0, 0, -1]]))


@case("capture_data_path_missing")
def _(d): jedit(d / "capture.json", set_key(["radar", "data"], "radar_nope/"))


# ---- radar files --------------------------------------------------------------------
@case("bin_missing")
def _(d): (d / "radar/slave2_0000_data.bin").unlink()


@case("idx_missing")
def _(d): (d / "radar/slave3_0000_idx.bin").unlink()


@case("bin_truncated_3B")
def _(d): truncate(d / "radar/master_0000_data.bin", -3)


@case("bin_truncated_one_frame")
def _(d): truncate(d / "radar/slave1_0000_data.bin", -4915200)


@case("bin_zero_length")
def _(d): truncate(d / "radar/slave1_0000_data.bin", 0)


@case("idx_truncated_10B")
def _(d): truncate(d / "radar/master_0000_idx.bin", 10)


@case("radar_dir_is_file")
def _(d):
    shutil.rmtree(d / "radar")
    (d / "radar").write_text("not a folder")


@case("mmwave_json_missing")
def _(d): (d / "radar/radar.mmwave.json").unlink()


@case("mmwave_json_two")
def _(d): shutil.copy(d / "radar/radar.mmwave.json", d / "radar/copy.mmwave.json")


@case("mmwave_json_invalid")
def _(d): truncate(d / "radar/radar.mmwave.json", 500)


@case("mmwave_samples_200")
def _(d): mmw_edit(all_devs(lambda dev: dev["rfConfig"]["rlProfiles"][0]["rlProfileCfg_t"].__setitem__("numAdcSamples", 200)))(d)


@case("mmwave_samples_256")
def _(d): mmw_edit(all_devs(lambda dev: dev["rfConfig"]["rlProfiles"][0]["rlProfileCfg_t"].__setitem__("numAdcSamples", 256)))(d)


@case("mmwave_loops_32")
def _(d): mmw_edit(all_devs(lambda dev: dev["rfConfig"]["rlFrameCfg_t"].__setitem__("numLoops", 32)))(d)


@case("mmwave_loops_128")
def _(d): mmw_edit(all_devs(lambda dev: dev["rfConfig"]["rlFrameCfg_t"].__setitem__("numLoops", 128)))(d)


@case("mmwave_chirps_0_5")
def _(d): mmw_edit(all_devs(lambda dev: dev["rfConfig"]["rlFrameCfg_t"].__setitem__("chirpEndIdx", 5)))(d)


@case("mmwave_samples_zero")
def _(d): mmw_edit(all_devs(lambda dev: dev["rfConfig"]["rlProfiles"][0]["rlProfileCfg_t"].__setitem__("numAdcSamples", 0)))(d)


@case("mmwave_samples_string")
def _(d): mmw_edit(all_devs(lambda dev: dev["rfConfig"]["rlProfiles"][0]["rlProfileCfg_t"].__setitem__("numAdcSamples", "abc")))(d)


@case("mmwave_txenable_bad_hex")
def _(d): mmw_edit(lambda doc: doc["mmWaveDevices"][3]["rfConfig"]["rlChirps"][0]["rlChirpCfg_t"].__setitem__("txEnable", "0xZZ"))(d)


@case("mmwave_chirp_idx_string")
def _(d): mmw_edit(lambda doc: doc["mmWaveDevices"][3]["rfConfig"]["rlChirps"][0]["rlChirpCfg_t"].__setitem__("chirpStartIdx", "first"))(d)


@case("mmwave_device_not_object")
def _(d): mmw_edit(lambda doc: doc["mmWaveDevices"].append("oops"))(d)


@case("mmwave_devices_reordered", run_args="radar")
def _(d): mmw_edit(lambda doc: doc.__setitem__("mmWaveDevices", doc["mmWaveDevices"][::-1]))(d)


@case("mmwave_rx_disabled", run_args="radar")
def _(d): mmw_edit(all_devs(lambda dev: dev["rfConfig"]["rlChanCfg_t"].__setitem__("rxChannelEn", "0x3")))(d)


# ---- segmentation -------------------------------------------------------------------
@case("seg_invalid_json")
def _(d): truncate(d / "segmentation.json", 200)


@case("seg_rle_bad_char")
def _(d): seg_edit(lambda doc: doc["instances"][0]["mask"].__setitem__("counts", "_?[1en00O1~~~" + doc["instances"][0]["mask"]["counts"][12:]))(d)


@case("seg_rle_truncated")
def _(d): seg_edit(lambda doc: doc["instances"][0]["mask"].__setitem__("counts", doc["instances"][0]["mask"]["counts"][:-5]))(d)


@case("seg_rle_list_wrong_sum")
def _(d): seg_edit(lambda doc: doc["instances"][0]["mask"].__setitem__("counts", [1000, 50, 200]))(d)


@case("seg_rle_list_negative")
def _(d): seg_edit(lambda doc: doc["instances"][0]["mask"].__setitem__("counts", [1024 * 1224 + 10, -10]))(d)


@case("seg_mask_size_mismatch")
def _(d): seg_edit(lambda doc: doc["instances"][2]["mask"].__setitem__("size", [1224, 1024]))(d)


@case("seg_unknown_label", run_args=["--objects", "1"])
def _(d): seg_edit(lambda doc: doc["instances"][0].__setitem__("label", "spaceship"))(d)


@case("seg_duplicate_ids")
def _(d): seg_edit(lambda doc: doc["instances"][1].__setitem__("id", doc["instances"][0]["id"]))(d)


@case("seg_id_string")
def _(d): seg_edit(lambda doc: doc["instances"][0].__setitem__("id", "9"))(d)


@case("seg_score_above_1")
def _(d): seg_edit(lambda doc: doc["instances"][0].__setitem__("score", 1.5))(d)


@case("seg_missing_file")
def _(d): (d / "segmentation.json").unlink()


@case("seg_empty_instances", run_args=["--no-figures"])
def _(d): jedit(d / "segmentation.json", lambda doc: {"instances": []})


# ---- mono depth ---------------------------------------------------------------------
@case("depth_wrong_shape")
def _(d): npsave(d / "mono_depth.npy", depth()[::2, ::2].copy())


@case("depth_transposed")
def _(d): npsave(d / "mono_depth.npy", depth().T.copy())


@case("depth_float64")
def _(d): npsave(d / "mono_depth.npy", depth().astype(np.float64))


@case("depth_3d")
def _(d): npsave(d / "mono_depth.npy", depth()[..., None])


@case("depth_all_nan", run_args=["--objects", "1"])
def _(d): npsave(d / "mono_depth.npy", np.full_like(depth(), np.nan))


@case("depth_negative", run_args=["--objects", "1"])
def _(d): npsave(d / "mono_depth.npy", -depth())


@case("depth_inf_object1", run_args=["--objects", "1"])
def _(d):
    seg = json.loads((BASE / "segmentation.json").read_text())
    from pycocotools import mask as cm
    inst = next(i for i in seg["instances"] if i["id"] == 1)
    m = cm.decode({"size": inst["mask"]["size"], "counts": inst["mask"]["counts"].encode()}).astype(bool)
    a = depth()
    a[m] = np.inf
    npsave(d / "mono_depth.npy", a)


@case("depth_pickle_object")
def _(d): npsave(d / "mono_depth.npy", np.array([{"a": 1}, None], dtype=object), allow_pickle=True)


@case("depth_not_npy")
def _(d): (d / "mono_depth.npy").unlink(); (d / "mono_depth.npy").write_bytes(b"garbage" * 10)


@case("depth_truncated")
def _(d): truncate(d / "mono_depth.npy", -1000)


# ---- image --------------------------------------------------------------------------
@case("image_corrupt")
def _(d): truncate(d / "image.png", 5000)


@case("image_garbage")
def _(d): (d / "image.png").unlink(); (d / "image.png").write_bytes(b"\x89PNG not really")


@case("image_other_size")
def _(d):
    im = Image.open(BASE / "image.png").resize((612, 512))
    (d / "image.png").unlink()
    im.save(d / "image.png")


@case("image_rgba")
def _(d):
    im = Image.open(BASE / "image.png").convert("RGBA")
    (d / "image.png").unlink()
    im.save(d / "image.png")


@case("image_16bit_gray")
def _(d):
    a = (np.asarray(Image.open(BASE / "image.png").convert("L"), dtype=np.uint16) * 256)
    (d / "image.png").unlink()
    Image.fromarray(a).save(d / "image.png")


@case("image_missing_but_named")
def _(d): (d / "image.png").unlink()


# ---- lidar / truth / calibration ----------------------------------------------------
@case("lidar_Nx4")
def _(d): npsave(d / "lidar.npy", np.zeros((10, 4), np.float32))


@case("lidar_flat")
def _(d): npsave(d / "lidar.npy", np.load(BASE / "lidar.npy").ravel())


@case("lidar_float64")
def _(d): npsave(d / "lidar.npy", np.load(BASE / "lidar.npy").astype(np.float64))


@case("truth_malformed")
def _(d): jedit(d / "truth.json", lambda doc: doc["objects"][0].__setitem__("depth_m", "far"))


@case("truth_invalid_json")
def _(d): truncate(d / "truth.json", 30)


def _calib(d, fn):
    shutil.copy("/tmp/audit/calib_good.json", d / "radar_calibration.json")
    jedit(d / "radar_calibration.json", fn)
    jedit(d / "capture.json", set_key(["radar", "calibration"], "radar_calibration.json"))


@case("calib_missing_file")
def _(d): jedit(d / "capture.json", set_key(["radar", "calibration"], "radar_calibration.json"))


@case("calib_wrong_shape")
def _(d): _calib(d, lambda doc: doc.__setitem__("range_bin", doc["range_bin"][:8]))


@case("calib_wrong_format")
def _(d): _calib(d, lambda doc: doc.__setitem__("format", "metamoran.capture"))


@case("calib_peak_not_pairs")
def _(d): _calib(d, lambda doc: doc["peak_value"][0].__setitem__(0, 1.0))


@case("calib_interp_zero")
def _(d): _calib(d, lambda doc: doc.__setitem__("interp", 0))


@case("calib_board_other", run_args=["--objects", "1", "--no-figures"])
def _(d): _calib(d, lambda doc: doc.__setitem__("board", "awr1843"))


@case("calib_slope_mismatch", run_args=["--objects", "1", "--no-figures"])
def _(d): _calib(d, lambda doc: doc.__setitem__("slope_hz_per_s", 7.9e13))


@case("calib_negative_bin")
def _(d): _calib(d, lambda doc: doc["range_bin"][0].__setitem__(0, -1))


# ---- folders ------------------------------------------------------------------------
@case("empty_folder")
def _(d):
    for p in list(d.iterdir()):
        shutil.rmtree(p) if p.is_dir() else p.unlink()


def run_case(name, fn, run_args, note, cmd_kind="run"):
    d = fresh(name)
    fn(d)
    out = WORK / f"{name}.out"
    if out.exists():
        shutil.rmtree(out)
    out.mkdir()
    (out / "result.json").write_text(SENTINEL)
    (out / "keep_me.txt").write_text("user file\n")
    if run_args == "radar":
        cmd = MM + ["radar", str(d), "--json"]
    else:
        extra = run_args or []
        cmd = MM + ["run", str(d), "--out", str(out)] + extra
    t0 = time.time()
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=400, env=ENV)
        rc, so, se = p.returncode, p.stdout, p.stderr
    except subprocess.TimeoutExpired as e:
        rc, so, se = "timeout", e.stdout or "", e.stderr or ""
    dt = time.time() - t0
    err_lines = [l for l in se.splitlines() if not l.startswith("metamoran run: ")]
    rj = out / "result.json"
    res = {
        "case": name, "cmd": " ".join(cmd), "rc": rc, "secs": round(dt, 1),
        "traceback": "Traceback" in se,
        "stderr_nonprogress": err_lines[-6:] if "Traceback" in se else err_lines,
        "stdout_tail": so.splitlines()[-3:],
        "prev_result_intact": rj.exists() and rj.read_text() == SENTINEL,
        "keep_me_present": (out / "keep_me.txt").exists(),
        "out_listing": sorted(p.name for p in out.iterdir()) if out.exists() else None,
        "leftover_tmp": sorted(p.name for p in WORK.iterdir() if p.name.startswith(".")),
    }
    if run_args == "radar":
        res["radar_json_head"] = so[:300]
    if rj.exists() and rj.read_text() != SENTINEL:
        doc = json.loads(rj.read_text())
        res["result_summary"] = [(o["id"], o["label"], o["status"], o["depth_m"]) for o in doc["objects"]]
        res["mode"] = doc["mode"]
    return res


if __name__ == "__main__":
    WORK.mkdir(exist_ok=True)
    names = sys.argv[1:] or list(CASES)
    log = Path("/tmp/audit/sweep_results.jsonl")
    for name in names:
        fn, run_args, note = CASES[name]
        r = run_case(name, fn, run_args, note)
        with log.open("a") as f:
            f.write(json.dumps(r) + "\n")
        print(name, r["rc"], r["secs"], r["traceback"], (r["stderr_nonprogress"] or [""])[-1][:200], flush=True)
        # free disk: drop the case folder (hard links, cheap) but keep outputs
        shutil.rmtree(WORK / name, ignore_errors=True)
