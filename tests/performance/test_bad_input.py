"""Bad input: each case gives a clear error naming the file and what is wrong, exit status 2,
no traceback and no output folder (or, for short marker gaps, documented gap filling)."""

from __future__ import annotations

import json
import shutil
import struct
from pathlib import Path

import ezc3d
import numpy as np
import pytest

from kinematic_trial import kinematic_result
from perf_cli import cli
from fastbowl.errors import InputError
from fastbowl.performance.c3d_read import read_c3d


def _run_fails(argv, out: Path, capsys, *expect: str) -> str:
    status = cli(argv)
    err = capsys.readouterr().err
    assert status == 2, err
    assert "Traceback" not in err
    for e in expect:
        assert e in err, err
    assert not out.exists()
    assert not [p for p in out.parent.iterdir() if p.name.startswith(f".{out.name}.")]
    return err


def _process(trial, out):
    return ["process", str(trial), "--bowler", "felton2014", "--out", str(out)]


def _edit_points(src: Path, dst: Path, label: str, frames: slice, value) -> None:
    c = ezc3d.c3d(str(src))
    labels = [s.strip() for s in c["parameters"]["POINT"]["LABELS"]["value"]]
    pts = c["data"]["points"]
    pts[:3, labels.index(label), frames] = value
    c["data"]["points"] = pts
    c.write(str(dst))


def test_not_a_c3d(tmp_path, capsys):
    f = tmp_path / "notes.c3d"
    f.write_text("this is not a motion capture file\n" * 40)
    _run_fails(["c3d-info", str(f)], tmp_path / "none", capsys, str(f), "not a C3D")


def test_truncated_file_is_refused_though_ezc3d_reads_it(tmp_path, c3d_dir, capsys):
    src = (c3d_dir / "Qualisys.c3d").read_bytes()
    f = tmp_path / "cut.c3d"
    f.write_bytes(src[: len(src) // 2])
    short = ezc3d.c3d(str(f))  # the naive read succeeds with fewer frames ...
    assert short["data"]["points"].shape[2] < 340 or short["header"]["points"]["last_frame"] == 1043
    with pytest.raises(InputError, match="truncated"):  # ... fastbowl does not
        read_c3d(str(f))
    _run_fails(["c3d-info", str(f)], tmp_path / "none", capsys, str(f), "truncated")


def test_bit_flip_in_header_marker_count(tmp_path, c3d_dir, capsys):
    raw = bytearray((c3d_dir / "Qualisys.c3d").read_bytes())
    raw[2] ^= 0x01  # header word 2: 55 markers -> 54
    f = tmp_path / "flip.c3d"
    f.write_bytes(bytes(raw))
    _run_fails(["c3d-info", str(f)], tmp_path / "none", capsys, str(f))


def test_bit_flip_in_frame_count_parameter(tmp_path, c3d_dir):
    raw = bytearray((c3d_dir / "Qualisys.c3d").read_bytes())
    c = ezc3d.c3d(str(c3d_dir / "Qualisys.c3d"))
    data = (int(c["parameters"]["POINT"]["DATA_START"]["value"][0]) - 1) * 512
    k = raw.find(b"FRAMES", 512, data)  # POINT:FRAMES: name, offset (2), type (1), ndims (1), int16
    v = k + 6 + 2 + 1 + 1
    assert struct.unpack("<h", raw[v:v + 2])[0] == 340
    bad = bytearray(raw)
    bad[v] ^= 0x01  # 340 -> 341: the header and the file size say 340; ezc3d reads all 340
    f = tmp_path / "flip1.c3d"
    f.write_bytes(bytes(bad))
    tr = read_c3d(str(f))
    assert tr.n_frames == 340
    assert any("POINT:FRAMES" in w for w in tr.warnings)
    bad = bytearray(raw)
    bad[v] ^= 0x40  # 340 -> 276: ezc3d would silently drop 64 frames; fastbowl refuses
    f = tmp_path / "flip2.c3d"
    f.write_bytes(bytes(bad))
    assert ezc3d.c3d(str(f))["data"]["points"].shape[2] == 276
    with pytest.raises(InputError, match="corrupt frame count"):
        read_c3d(str(f))


def test_frames_ending_on_a_block_boundary_are_not_a_corrupt_count(tmp_path):
    """ezc3d pads data that already ends on a 512-byte block with one more whole block: with one
    point (16 bytes a frame) and 32 frames the padding holds 32 more "frames" of zeros. That is
    padding, not a wrong frame count (found with a synthetic delivery of 64 frames x 504 bytes)."""
    import numpy as np

    c = ezc3d.c3d()
    c["parameters"]["POINT"]["RATE"]["value"] = [300.0]
    c["parameters"]["POINT"]["LABELS"]["value"] = ("M1",)
    pts = np.ones((4, 1, 32))
    pts[:3] = np.arange(96, dtype=float).reshape(3, 1, 32)
    c["data"]["points"] = pts
    f = tmp_path / "aligned.c3d"
    c.write(str(f))
    ds = int(ezc3d.c3d(str(f))["parameters"]["POINT"]["DATA_START"]["value"][0])
    assert f.stat().st_size - (ds - 1) * 512 - 32 * 16 >= 512  # the extra block is there
    tr = read_c3d(str(f))
    assert tr.n_frames == 32


def test_header_and_parameter_flipped_together_is_refused(tmp_path, c3d_dir, capsys):
    raw = bytearray((c3d_dir / "Qualisys.c3d").read_bytes())
    c = ezc3d.c3d(str(c3d_dir / "Qualisys.c3d"))
    data = (int(c["parameters"]["POINT"]["DATA_START"]["value"][0]) - 1) * 512
    v = raw.find(b"FRAMES", 512, data) + 10
    raw[v] ^= 0x40  # POINT:FRAMES 340 -> 276
    raw[8:10] = struct.pack("<H", 705 + 276 - 1)  # header last frame agrees: both say 276
    f = tmp_path / "flip.c3d"
    f.write_bytes(bytes(raw))
    _run_fails(["c3d-info", str(f)], tmp_path / "none", capsys, str(f), "corrupt frame count")


def test_whole_frames_fewer_than_declared_is_a_warning(c3d_dir):
    # the real Optotrak file declares 1149 frames (header and POINT:FRAMES) and holds exactly 29
    tr = read_c3d(str(c3d_dir / "Optotrak.c3d"))
    assert tr.n_frames == 29
    assert tr.warnings and "declares 1149 frames but holds exactly 29" in tr.warnings[0]


def test_bit_flip_in_magic_byte(tmp_path, c3d_dir, capsys):
    raw = bytearray((c3d_dir / "Optotrak.c3d").read_bytes())
    raw[1] ^= 0x08
    f = tmp_path / "flip.c3d"
    f.write_bytes(bytes(raw))
    _run_fails(["c3d-info", str(f)], tmp_path / "none", capsys, "not a C3D")


def test_bit_flip_in_float_data_exponent(tmp_path, synth_trial, capsys):
    raw = bytearray(synth_trial.read_bytes())
    c = ezc3d.c3d(str(synth_trial))
    start = (int(c["parameters"]["POINT"]["DATA_START"]["value"][0]) - 1) * 512
    # find a marker coordinate whose float exponent bit 0x20 (of the top byte) is clear
    k = next(i for i in range(start, start + 400, 4) if raw[i + 3] & 0x7F and not raw[i + 3] & 0x20)
    raw[k + 3] ^= 0x20  # multiplies the value by 2**64
    f = tmp_path / "flip.c3d"
    f.write_bytes(bytes(raw))
    _run_fails(_process(f, tmp_path / "out"), tmp_path / "out", capsys, str(f), "corrupt")


def test_inconsistent_point_rate(tmp_path, synth_trial, capsys):
    raw = bytearray(synth_trial.read_bytes())
    assert struct.unpack("<f", raw[20:24])[0] == 300.0  # header word 11-12: point rate
    raw[20:24] = struct.pack("<f", 250.0)
    f = tmp_path / "rate.c3d"
    f.write_bytes(bytes(raw))
    _run_fails(_process(f, tmp_path / "out"), tmp_path / "out", capsys, str(f), "rate")


def test_analog_rate_not_a_multiple_of_point_rate(tmp_path, synth_trial, capsys):
    raw = bytearray(synth_trial.read_bytes())
    c = ezc3d.c3d(str(synth_trial))
    data = (int(c["parameters"]["POINT"]["DATA_START"]["value"][0]) - 1) * 512
    needle = struct.pack("<f", 1500.0)
    k = raw.find(needle, 512, data)  # ANALOG:RATE in the parameter section
    assert k > 0
    raw[k:k + 4] = struct.pack("<f", 1400.0)
    f = tmp_path / "arate.c3d"
    f.write_bytes(bytes(raw))
    _run_fails(_process(f, tmp_path / "out"), tmp_path / "out", capsys, str(f), "ANALOG:RATE")


def test_missing_marker_label(tmp_path, c3d_dir, capsys):
    out = tmp_path / "out"
    _run_fails(_process(c3d_dir / "Qualisys.c3d", out) + ["--plate", "1"], out, capsys,
               "Qualisys.c3d", "front_toe", "LTOE")


def test_missing_label_from_user_map(tmp_path, synth_trial, capsys):
    m = tmp_path / "map.toml"
    m.write_text('[points]\nfront_knee = [["LKNE", "LKNM"]]\n')
    out = tmp_path / "out"
    _run_fails(_process(synth_trial, out) + ["--markers", str(m)], out, capsys, "front_knee", "LKNE+LKNM")


def test_user_map_with_unknown_point(tmp_path, synth_trial, capsys):
    m = tmp_path / "map.toml"
    m.write_text('[points]\nfront_kneee = ["LKJC"]\n')
    out = tmp_path / "out"
    _run_fails(_process(synth_trial, out) + ["--markers", str(m)], out, capsys, str(m), "front_kneee")


@pytest.mark.parametrize("value", [np.nan, 0.0], ids=["nan", "zeros"])
def test_long_gap_in_needed_marker_is_refused(tmp_path, synth_trial, capsys, value):
    f = tmp_path / "gap.c3d"
    _edit_points(synth_trial, f, "LKJC", slice(20, 32), value)
    out = tmp_path / "out"
    _run_fails(_process(f, out), out, capsys, str(f), "LKJC", "gap of 12 frames")


def test_short_gap_is_filled_and_reported(tmp_path, synth_trial, capsys):
    f = tmp_path / "gap.c3d"
    _edit_points(synth_trial, f, "LKJC", slice(20, 23), np.nan)
    out = tmp_path / "out"
    assert cli(_process(f, out)) == 0
    err = capsys.readouterr().err
    assert "filled marker LKJC (front_knee) in frames 20-22" in err
    perf = json.loads((out / "performance.json").read_text())
    assert perf["source"]["gap_fills"] == [
        {"point": "front_knee", "label": "LKJC", "first_frame": 20, "last_frame": 22}]


def test_no_force_plate(tmp_path, c3d_dir, capsys):
    out = tmp_path / "out"
    _run_fails(_process(c3d_dir / "Vicon.c3d", out), out, capsys, "Vicon.c3d", "no force plate")


def test_force_never_above_25N(tmp_path, capsys):
    from fastbowl.performance.synth import write_synthetic_c3d

    res = kinematic_result()
    res.grf = {"front_total": res.grf["front_total"] * 0.005}  # peak ~ 17 N
    f = tmp_path / "light.c3d"
    write_synthetic_c3d(str(f), res, seed=1)
    out = tmp_path / "out"
    _run_fails(_process(f, out), out, capsys, str(f), "ever exceeds 25 N")


def test_failed_run_keeps_previous_output(tmp_path, synth_trial, c3d_dir, capsys):
    out = tmp_path / "out"
    assert cli(_process(synth_trial, out)) == 0
    before = (out / "performance.json").read_text()
    assert cli(_process(c3d_dir / "Vicon.c3d", out)) == 2
    assert (out / "performance.json").read_text() == before
    shutil.rmtree(out)
