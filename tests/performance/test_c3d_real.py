"""The C3D reader, force plates and contact detection on real third-party files (ezc3d test data).

Checks against ezc3d's own header, parameters and force-platform module (an independent
implementation of the FORCE_PLATFORM conventions).
"""

from __future__ import annotations

import json

import ezc3d
import numpy as np
import pytest

from perf_cli import cli as main
from fastbowl.performance.c3d_read import read_c3d
from fastbowl.performance.forceplates import first_above, plate_forces
from fastbowl.performance.info import c3d_info

FILES = ["Qualisys.c3d", "Vicon.c3d", "Optotrak.c3d"]


@pytest.mark.parametrize("name", FILES)
def test_c3d_info_agrees_with_ezc3d_header_and_parameters(c3d_dir, name):
    path = str(c3d_dir / name)
    info = c3d_info(path)
    c = ezc3d.c3d(path)
    h, p = c["header"], c["parameters"]
    assert info["point_rate_hz"] == h["points"]["frame_rate"] == p["POINT"]["RATE"]["value"][0]
    assert info["n_frames"] == h["points"]["last_frame"] - h["points"]["first_frame"] + 1
    assert info["n_frames"] == c["data"]["points"].shape[2]
    assert info["first_frame"] == h["points"]["first_frame"]
    assert info["marker_labels"] == [s.strip() for s in p["POINT"]["LABELS"]["value"]]
    assert info["analog_labels"] == [s.strip() for s in p["ANALOG"]["LABELS"]["value"]]
    if h["analogs"]["size"]:
        assert info["analog_rate_hz"] == h["analogs"]["frame_rate"] == p["ANALOG"]["RATE"]["value"][0]
    n_fp = int(np.atleast_1d(p["FORCE_PLATFORM"]["USED"]["value"])[0]) if "FORCE_PLATFORM" in p else 0
    assert info["force_plates"]["count"] == n_fp


def test_qualisys_force_plates_match_ezc3d_platform_module(c3d_dir):
    path = str(c3d_dir / "Qualisys.c3d")
    ours = plate_forces(read_c3d(path))
    theirs = ezc3d.c3d(path, extract_forceplat_data=True)["data"]["platform"]
    assert [pf.type for pf in ours] == [2, 2]
    for pf, ref in zip(ours, theirs):
        np.testing.assert_allclose(pf.force, ref["force"].T, atol=1e-6)
        assert not pf.flipped
        np.testing.assert_allclose(pf.normal_up, [0, 0, 1])
        # plausible magnitudes for a person of 60-100 kg walking/landing: peak 1-2.5 body weights
        assert 500.0 < pf.vertical.max() < 2500.0
        assert np.abs(pf.force[:, :2]).max() < 0.5 * pf.vertical.max()


def test_qualisys_contact_fires_where_vertical_force_crosses_25N(c3d_dir):
    path = str(c3d_dir / "Qualisys.c3d")
    info = c3d_info(path)
    ref = ezc3d.c3d(path, extract_forceplat_data=True)["data"]["platform"]
    for plate, r in zip(info["force_plates"]["plates"], ref):
        fz = r["force"][2]
        j = plate["contact_analog_sample"]
        assert j is not None and j > 0
        assert fz[j] > 25.0 and np.all(fz[:j] <= 25.0)
        assert plate["contact_frame_index"] == j // 10  # 2000 Hz analog / 200 Hz points
        assert plate["contact_time_s"] == pytest.approx(j / 2000.0)
    assert first_above(np.array([0.0, 10.0, 20.0])) is None


def test_c3d_info_cli_prints_json(c3d_dir, capsys):
    assert main(["c3d-info", str(c3d_dir / "Optotrak.c3d")]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["n_frames"] == 29 and out["point_rate_hz"] == 30.0
    assert out["force_plates"] == {"count": 0, "types": [], "plates": []}


def test_real_marker_units_are_metres(c3d_dir):
    tr = read_c3d(str(c3d_dir / "Qualisys.c3d"))
    assert tr.points.shape == (340, 55, 3)
    finite = tr.points[np.isfinite(tr.points)]
    assert 0.1 < np.abs(finite).max() < 20.0  # a lab volume in metres, not millimetres
