"""MMWCAS writer/reader: round trip, TI's readBinFile layout, index files, bad input."""

import json

import numpy as np
import pytest

from metamoran.errors import InputError
from metamoran.io.mmwcas import (
    CHIP_NAMES,
    frame_bytes_per_chip,
    mmwave_json_dict,
    open_mmwcas,
    quantize_to_int16,
    read_idx_file,
    write_mmwave_json,
    write_mmwcas,
)
from metamoran.radar.config import PRESETS, read_mmwave_json

# Small but complete cascade configuration: 12 TX in a scrambled order, 16 RX.
SMALL = PRESETS["ti-default"].with_(
    n_samples=8, n_loops=3, tx_order=(11, 3, 7, 0, 9, 1, 5, 10, 2, 8, 4, 6), n_frames=5
)


def assert_same_config(read, written):
    """Equal, floats to within one unit in the last place.

    mmWave Studio JSON holds us/GHz/ksps/ms; ``read_mmwave_json`` multiplies by powers
    of ten, which can land one ulp away from the SI value that was written.
    """
    for name, want in vars(written).items():
        got = getattr(read, name)
        if isinstance(want, float):
            assert abs(got - want) <= np.spacing(abs(want)), (name, got, want)
        else:
            assert got == want, (name, got, want)


def _random_frames(config, n_frames, *, seed=0):
    rng = np.random.default_rng(seed)
    shape = (n_frames, config.n_loops, config.n_chirps_per_loop, 16, config.n_samples)
    real = rng.integers(-32768, 32768, size=shape)
    imag = rng.integers(-32768, 32768, size=shape)
    return (real + 1j * imag).astype(np.complex128)


# --- an independent, literal transcription of TI's MATLAB readBinFile -----------------


def _ti_read_bin_file(path, frame_idx, n_samples, n_chirps, n_loops, n_rx_per_device=4):
    """TI ``readBinFile`` (4chip_cascade_MIMO_example) statement by statement.

    frameIdx is 1-based as in MATLAB. Returns (samples, loops, rx, chirps).
    """
    expected_num_samples_per_frame = n_samples * n_chirps * n_loops * n_rx_per_device * 2
    with open(path, "rb") as fp:
        fp.seek((frame_idx - 1) * expected_num_samples_per_frame * 2)  # fseek(.., 'bof')
        adc = np.fromfile(fp, dtype="<u2", count=expected_num_samples_per_frame)
    adc = adc.astype(np.float64)
    neg = (adc.astype(np.uint32) >> 15) & 1 == 1  # bitget(adcData1, 16)
    adc[neg] = adc[neg] - 2**16
    adc = adc[0::2] + 1j * adc[1::2]  # adcData1(1:2:end) + sqrt(-1)*adcData1(2:2:end)
    cube = np.reshape(adc, (n_rx_per_device, n_samples, n_chirps, n_loops), order="F")
    return np.transpose(cube, (1, 3, 0, 2))  # permute(.., [2 4 1 3])


def _ti_read_frame_tx_id_order(folder, frame_idx, config):
    """Devices concatenated along RX, then chirp slot k assigned to TX TxToEnable(k)."""
    per_device = [
        _ti_read_bin_file(folder / f"{name}_0000_data.bin", frame_idx, config.n_samples,
                          config.n_chirps_per_loop, config.n_loops)
        for name in CHIP_NAMES
    ]
    radar_data = np.concatenate(per_device, axis=2)  # (samples, loops, 16, chirps)
    tx_to_enable = [t + 1 for t in config.tx_order]  # TI's 1-based TX numbers
    by_tx = np.zeros_like(radar_data)
    for k in range(config.n_chirps_per_loop):
        by_tx[:, :, :, tx_to_enable[k] - 1] = radar_data[:, :, :, k]
    return by_tx


# --- tests ------------------------------------------------------------------------------


def test_write_then_open_is_bit_exact(tmp_path):
    frames = _random_frames(SMALL, 4)
    write_mmwcas(tmp_path / "radar", frames, SMALL)
    source = open_mmwcas(tmp_path / "radar")
    assert_same_config(source.config, SMALL)  # read back from radar.mmwave.json
    assert source.n_frames == 4
    for i in range(4):
        cube = source.frame(i)
        assert cube.dtype == np.complex64 and cube.shape == (3, 12, 16, 8)
        np.testing.assert_array_equal(cube, frames[i])


def test_reader_matches_literal_ti_readbinfile(tmp_path):
    frames = _random_frames(SMALL, 3, seed=1)
    folder = write_mmwcas(tmp_path / "radar", frames, SMALL)
    source = open_mmwcas(folder)
    for i in range(3):
        ti = _ti_read_frame_tx_id_order(folder, i + 1, SMALL)  # MATLAB frameIdx = i + 1
        ours = source.frame(i).transpose(3, 0, 2, 1)  # -> (samples, loops, rx, tx)
        np.testing.assert_array_equal(ours, ti)


def test_file_layout_rx_fastest_then_sample_chirp_loop(tmp_path):
    config = SMALL.with_(n_loops=2, n_samples=4)
    frames = np.zeros((1, 2, 12, 16, 4), dtype=np.complex64)
    loop, tx, rx, sample = 1, 7, 6, 3  # slave1 RX 7 (index 6 -> chip 1, local RX 2)
    frames[0, loop, tx, rx, sample] = 123 - 45j
    folder = write_mmwcas(tmp_path / "radar", frames, config)
    values = np.fromfile(folder / "slave1_0000_data.bin", dtype="<i2")
    slot = config.tx_order.index(tx)
    complex_index = ((loop * 12 + slot) * 4 + sample) * 4 + (rx - 4)
    assert values[2 * complex_index] == 123 and values[2 * complex_index + 1] == -45
    assert np.count_nonzero(values) == 2
    for other in ("master", "slave2", "slave3"):
        assert not np.any(np.fromfile(folder / f"{other}_0000_data.bin", dtype="<i2"))


def test_iq_swap_writes_q_first_and_reads_back(tmp_path):
    config = SMALL.with_(iq_swap=True)
    frames = _random_frames(config, 2, seed=2)
    folder = write_mmwcas(tmp_path / "radar", frames, config)
    values = np.fromfile(folder / "master_0000_data.bin", dtype="<i2")
    first = frames[0, 0, config.tx_order[0], 0, 0]
    assert (values[0], values[1]) == (first.imag, first.real)
    source = open_mmwcas(folder)
    assert source.config.iq_swap
    np.testing.assert_array_equal(source.frame(1), frames[1])


def test_rollover_at_frame_boundaries_and_index_records(tmp_path):
    frame_bytes = frame_bytes_per_chip(SMALL)
    frames = _random_frames(SMALL, 5, seed=3)
    folder = write_mmwcas(tmp_path / "radar", frames, SMALL,
                          max_file_bytes=2 * frame_bytes + frame_bytes // 2,
                          timestamp_start_us=1_000)
    names = sorted(p.name for p in folder.iterdir())
    assert [n for n in names if n.startswith("master")] == [
        f"master_{i:04d}_{kind}.bin" for i in range(3) for kind in ("data", "idx")]
    for i, n_expected in enumerate((2, 2, 1)):
        for chip in CHIP_NAMES:
            data = folder / f"{chip}_{i:04d}_data.bin"
            assert data.stat().st_size == n_expected * frame_bytes
            header, records = read_idx_file(folder / f"{chip}_{i:04d}_idx.bin")
            assert header["num_idx"] == n_expected
            assert header["data_file_size"] == n_expected * frame_bytes
            assert (folder / f"{chip}_{i:04d}_idx.bin").stat().st_size == 24 + 48 * n_expected
            assert records["size"].tolist() == [frame_bytes] * n_expected
            assert records["offset"].tolist() == [k * frame_bytes for k in range(n_expected)]
            first_global = 2 * i
            assert records["timestamp"].tolist() == [
                1_000 + 100_000 * (first_global + k) for k in range(n_expected)]
    raw = (folder / "master_0001_idx.bin").read_bytes()  # byte offsets as TI documents
    assert int.from_bytes(raw[12:16], "little") == 2
    assert int.from_bytes(raw[16:24], "little") == 2 * frame_bytes
    assert int.from_bytes(raw[24 + 28:24 + 32], "little") == frame_bytes
    assert int.from_bytes(raw[24 + 48 + 40:24 + 48 + 48], "little") == frame_bytes
    source = open_mmwcas(folder)
    assert source.n_frames == 5
    assert source.timestamps_us.tolist() == [1_000 + 100_000 * k for k in range(5)]
    for i in range(5):
        np.testing.assert_array_equal(source.frame(i), frames[i])


def test_rewriting_a_folder_with_fewer_files_removes_stale_rollover_files(tmp_path):
    frame_bytes = frame_bytes_per_chip(SMALL)
    folder = write_mmwcas(tmp_path / "radar", _random_frames(SMALL, 3), SMALL,
                          max_file_bytes=frame_bytes)
    assert (folder / "slave3_0002_idx.bin").exists()
    frames = _random_frames(SMALL, 1, seed=9)
    write_mmwcas(folder, frames, SMALL, max_file_bytes=frame_bytes)
    assert sorted(p.name for p in folder.iterdir() if p.name.startswith("master")) == [
        "master_0000_data.bin", "master_0000_idx.bin"]
    source = open_mmwcas(folder)
    assert source.n_frames == 1
    np.testing.assert_array_equal(source.frame(0), frames[0])


def test_int16_pairs_and_iq_tuple_inputs_write_the_same_bytes(tmp_path):
    frames = _random_frames(SMALL, 1, seed=4)
    pairs, n_clipped = quantize_to_int16(frames)
    assert n_clipped == 0 and pairs.dtype == np.int16 and pairs.shape == frames.shape + (2,)
    write_mmwcas(tmp_path / "a", frames, SMALL, name="x")
    write_mmwcas(tmp_path / "b", pairs, SMALL, name="x")
    write_mmwcas(tmp_path / "c", (pairs[..., 0], pairs[..., 1]), SMALL, name="x")
    for name in ("master_0000_data.bin", "slave3_0000_data.bin", "x.mmwave.json"):
        a = (tmp_path / "a" / name).read_bytes()
        assert a == (tmp_path / "b" / name).read_bytes() == (tmp_path / "c" / name).read_bytes()


def test_quantize_rounds_and_counts_clipped_components():
    pairs, n_clipped = quantize_to_int16(np.array([1.4 - 2.6j, 40000 + 0.5j, -1e6 - 1e6j]))
    assert pairs.tolist() == [[1, -3], [32767, 0], [-32768, -32768]]
    assert n_clipped == 3
    with pytest.raises(ValueError, match="finite"):
        quantize_to_int16(np.array([np.nan + 0j]))


def test_writer_refuses_non_integer_complex_frames(tmp_path):
    frames = _random_frames(SMALL, 1) + 0.25
    with pytest.raises(ValueError, match="quantize_to_int16"):
        write_mmwcas(tmp_path / "r", frames, SMALL)


@pytest.mark.parametrize("name", ["ti-default", "range-20m", "range-60m", "range-120m",
                                  "range-320m"])
def test_mmwave_json_reads_back_to_equal_config(tmp_path, name):
    config = PRESETS[name].with_(
        tx_order=(0, 5, 10, 3, 8, 1, 6, 11, 4, 9, 2, 7), n_frames=7, rx_gain_db=36.0
    )
    path = write_mmwave_json(tmp_path / "c.mmwave.json", config)
    assert_same_config(read_mmwave_json(path), config)
    doc = json.loads(path.read_text())
    profile = doc["mmWaveDevices"][0]["rfConfig"]["rlProfiles"][0]["rlProfileCfg_t"]
    assert profile["idleTimeConst_usec"] == 5.0 and profile["startFreqConst_GHz"] == 77.0
    devices = doc["mmWaveDevices"]
    assert [d["mmWaveDeviceId"] for d in devices] == [0, 1, 2, 3]
    # chirp slot 1 is TX 5 = slave1 (device 1) bit 2; the other devices send nothing
    masks = [d["rfConfig"]["rlChirps"][1]["rlChirpCfg_t"]["txEnable"] for d in devices]
    assert masks == ["0x0", "0x4", "0x0", "0x0"]


def test_mmwave_json_of_default_order_matches_ti_tx_to_enable():
    doc = mmwave_json_dict(PRESETS["ti-default"])  # TxToEnable = [12 11 ... 1]
    slot0 = [d["rfConfig"]["rlChirps"][0]["rlChirpCfg_t"]["txEnable"]
             for d in doc["mmWaveDevices"]]
    assert slot0 == ["0x0", "0x0", "0x0", "0x4"]  # TX12 = slave3 bit 2
    frame = doc["mmWaveDevices"][0]["rfConfig"]["rlFrameCfg_t"]
    assert (frame["chirpStartIdx"], frame["chirpEndIdx"], frame["numLoops"]) == (0, 11, 64)


# --- bad input: one test per case --------------------------------------------------------


@pytest.fixture
def capture_dir(tmp_path):
    return write_mmwcas(tmp_path / "radar", _random_frames(SMALL, 3, seed=5), SMALL)


def test_missing_chip_file(capture_dir):
    (capture_dir / "slave2_0000_data.bin").unlink()
    with pytest.raises(InputError, match=r"slave2_0000_data\.bin: chip data file "
                                         r"\(expected present, found missing\)"):
        open_mmwcas(capture_dir)


def test_truncated_data_file(capture_dir):
    path = capture_dir / "slave1_0000_data.bin"
    path.write_bytes(path.read_bytes()[:-1000])
    size = 3 * frame_bytes_per_chip(SMALL)
    with pytest.raises(InputError, match=rf"slave1_0000_data\.bin: data file size \(truncated\)"
                                         rf" \(expected {size} bytes .*found {size - 1000} bytes"):
        open_mmwcas(capture_dir)


def test_data_size_not_a_multiple_of_frame_size(capture_dir):
    wrong = SMALL.with_(n_loops=2)  # 3 frames of 3 loops = 4.5 frames of 2 loops
    with pytest.raises(InputError, match=r"master_0000_data\.bin: data file size \(expected a "
                                         r"multiple of the frame size"):
        open_mmwcas(capture_dir, config=wrong)


@pytest.mark.parametrize(("name", "field", "value", "message"), [
    ("slave3_0000_idx.bin", slice(12, 16), 2,
     r"slave3_0000_idx\.bin: idx header numIdx \(expected 3 frames .*found 2\)"),
    ("master_0000_idx.bin", slice(16, 24), 1234,
     r"master_0000_idx\.bin: idx header dataFileSize \(expected \d+ bytes .*found 1234 bytes\)"),
], ids=["numIdx", "dataFileSize"])
def test_idx_header_disagrees_with_data_file(capture_dir, name, field, value, message):
    path = capture_dir / name
    raw = bytearray(path.read_bytes())
    raw[field] = value.to_bytes(field.stop - field.start, "little")
    path.write_bytes(bytes(raw))
    with pytest.raises(InputError, match=message):
        open_mmwcas(capture_dir)


def test_frame_index_out_of_range(capture_dir):
    source = open_mmwcas(capture_dir)
    with pytest.raises(InputError, match=r"radar: frame index \(expected 0\.\.2, found 3\)"):
        source.frame(3)
    with pytest.raises(InputError, match="frame index"):
        source.frame(-1)


def test_missing_or_ambiguous_mmwave_json(capture_dir):
    (capture_dir / "radar.mmwave.json").rename(capture_dir / "radar.json")
    with pytest.raises(InputError, match=r"exactly one \*\.mmwave\.json, found none"):
        open_mmwcas(capture_dir)
