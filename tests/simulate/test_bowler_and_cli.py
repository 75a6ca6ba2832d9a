"""The bowler file, the anatomical-angle conversion (Table 9.1) and the simulate command."""

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from fastbowl.bowler import load_bowler
from fastbowl.cli import main
from fastbowl.errors import InputError
from fastbowl.simulate import simulate

BUILTIN = Path(load_bowler("felton2014").path).read_text()


def test_initial_state_reproduces_table_9_1_matched(felton):
    """Comparison with a published table: the Appendix 9/11 initial q-values converted with the
    Appendix 12 formulas give Table 9.1 'Matched' (deg, printed to 0.1).

    The stand-in pelvis/shoulder functions were anchored on the FRONT hip and FRONT shoulder
    (conventions.md worked check), so those two are consistency checks; the back hip and the
    bowling shoulder are then independent predictions. The back hip differs by 0.2 deg in the
    thesis itself (205.5 computed vs 205.7 printed), hence its 0.25 deg tolerance. The built-in
    bowler's own initial state and functions were then moved inside section 8.2 by the match
    (docs/match.md), so this runs on its values before the match (sim_variants.pre_match).
    """
    from sim_variants import pre_match, variant

    r = simulate(variant(felton, pre_match), "torque", muscles=False, t_max=0.002, release=False)
    a = {k: math.degrees(v[0]) for k, v in r.joint_angles.items()}
    assert a["trunk"] == pytest.approx(93.6, abs=0.05)
    assert a["front_ankle"] == pytest.approx(146.5, abs=0.05)
    assert a["front_knee"] == pytest.approx(170.5, abs=0.05)
    assert a["front_hip"] == pytest.approx(138.9, abs=0.06)
    assert a["front_shoulder"] == pytest.approx(322.7, abs=0.06)
    assert a["bowling_shoulder"] == pytest.approx(71.8, abs=0.06)
    assert a["back_hip"] == pytest.approx(205.7, abs=0.25)
    # the COM velocity at FFC is the Appendix 11 value by construction of the initial state
    assert r.summary["com_velocity_ffc_mps"] == pytest.approx([5.28, -1.41], abs=1e-9)


def _bad_file(tmp_path, old, new):
    text = BUILTIN.replace(old, new, 1)
    assert text != BUILTIN
    p = tmp_path / "bad.toml"
    p.write_text(text)
    return p


@pytest.mark.parametrize("old,new,field,reason", [
    ("[segments.front_shank]\nmass = 1.1496", "[segments.front_shank]\nmass = -1.1496",
     "segments.front_shank.mass", "positive"),
    ("[segments.front_thigh]\nmass = 1.2378", "[segments.front_thigh]\nmass = nan",
     "segments.front_thigh.mass", "finite"),
    ("[segments.bowling_hand]\nmass = 0.3950\nlength = 0.196", "[segments.bowling_hand]\nmass = 0.3950\nlength = 0.0",
     "segments.bowling_hand.length", "positive"),
    ("[segments.back_toes]\nmass = 0.209\nlength = 0.071\ncom = 0.0299\ninertia = 0.0001",
     "[segments.back_toes]\nmass = 0.209\nlength = 0.071\ncom = 0.0299\ninertia = inf",
     "segments.back_toes.inertia", "finite"),
    ("[segments.front_toes]", "[segments.front_tooes]", "segments.front_tooes", "unknown name"),
    ("[drivers.back_knee]", "[drivers.back_kneee]", "drivers.back_kneee", "unknown name"),
    ("[ball]\nmass = 0.163", "[ball]\nmass = 0.163\ncolour = 1", "ball.colour", "unknown key"),
    # the [torque] table is validated when the file is loaded, its option names included
    ('differential_activation_velocity = "contractile"', 'differential_activation_velocity = "cc"',
     "torque.differential_activation_velocity", '"contractile" or "joint"'),
    ('\nfront_mtp_model = "locked"', '\nfront_mtp_model = "glued"', "torque.passive.front_mtp_model",
     '"spring" or "locked"'),
    ("[torque.generators.front_knee_flexion]\nT0 = 188.0",
     "[torque.generators.front_knee_flexion]\nT0 = -188.0",
     "torque.generators.front_knee_flexion.T0", "positive"),
    ('differential_activation_velocity = "contractile"',
     'differential_activation_velocity = "contractile"\nstrength = 1.0', "torque.strength",
     "unknown key"),
])
def test_bad_bowler_file_is_a_clear_error_and_writes_nothing(tmp_path, capsys, old, new, field, reason):
    bad = _bad_file(tmp_path, old, new)
    with pytest.raises(InputError) as exc:
        load_bowler(bad)
    assert field in str(exc.value) and reason in str(exc.value) and str(bad) in str(exc.value)
    out = tmp_path / "run"
    rc = main(["simulate", "--bowler", str(bad), "--out", str(out)])
    assert rc == 2
    err = capsys.readouterr().err
    assert field in err and str(bad) in err
    assert not out.exists()
    assert not any(p.name.startswith(".run") for p in tmp_path.iterdir())


def test_simulate_command_writes_run_folder(tmp_path):
    out = tmp_path / "run"
    rc = main(["simulate", "--bowler", "felton2014", "--mode", "angle", "--out", str(out)])
    assert rc == 0
    s = json.loads((out / "summary.json").read_text())
    for key in ("ball_release_speed_mps", "ball_release_velocity_mps", "release_time_s",
                "com_velocity_ffc_mps", "com_velocity_release_mps", "impulse_Ns", "net_impulse_Ns",
                "peak_grf_N", "penalties", "rhs_evaluations", "wall_time_s", "fastbowl_version", "status"):
        assert key in s, key
    assert s["status"] == "ok"
    for stem in ("coordinates", "joint_angles", "joint_torques", "grf", "points", "energy"):
        assert (out / f"{stem}.csv").exists() and (out / f"{stem}.sto").exists()
    sto = (out / "grf.sto").read_text().splitlines()
    assert sto[1] == "version=1" and "endheader" in sto
    data = np.loadtxt(out / "grf.csv", delimiter=",", skiprows=1)
    assert data.shape[0] > 50 and np.isfinite(data).all()


def test_diverging_simulation_reports_diverged(felton):
    from sim_variants import variant

    def explode(d):
        d["wobbling"]["trunk"]["stiffness"] = 1e300
        d["wobbling"]["trunk"]["damping"] = 0.0
    b = variant(felton, explode)
    y0 = None
    r = simulate(b, "torque", muscles=False, release=False, t_max=0.05)
    s = r.summary
    assert s["status"] == "diverged"
    assert s["diverged_at_s"] is not None and 0.0 <= s["diverged_at_s"] < 0.05


def test_every_command_has_help():
    from fastbowl.cli import COMMAND_MODULES, build_parser

    build_parser()
    for name in COMMAND_MODULES:
        cmd = name.replace("_", "-")
        p = subprocess.run([sys.executable, "-m", "fastbowl.cli", cmd, "--help"], capture_output=True, text=True)
        assert p.returncode == 0, (cmd, p.stderr)
        assert "usage" in p.stdout
