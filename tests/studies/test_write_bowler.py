"""Writing a study's values into the bowler file: the written bowler runs as the values did."""

import math

import numpy as np
import pytest
import tomlkit

from fastbowl.bowler import load_bowler
from fastbowl.errors import InputError
from fastbowl.simulate.simulator import IC_NAMES, Simulator
from fastbowl.studies.parameters import Parameter, ParameterTable
from fastbowl.studies.write_bowler import bowler_file, write_bowler


def _table():
    return ParameterTable([
        Parameter("knee_ext_a1", "-", 0.0, 1.0, "activations", (3, 1)),
        Parameter("hip_flex_ts1", "s", 0.0, 0.2, "activations", (4, 2)),
        Parameter("com_vx", "m/s", -0.1, 0.1, "initial", (IC_NAMES.index("com_vx"),)),
        Parameter("knee_angle", "rad", -0.02, 0.02, "initial", (IC_NAMES.index("front_knee_angle"),)),
        Parameter("pelvis_shift_h", "rad", -0.035, 0.035, "trunk_shift", (0, 0)),
        Parameter("pelvis_shift_v", "rad", -0.13, 0.13, "trunk_shift", (0, 1)),
        Parameter("ls_shift_v", "m", -0.02, 0.02, "trunk_shift", (3, 1)),
        Parameter("release", "rad", 2.0, 3.5, "release"),
        Parameter("toe_kv", "N/m", 1e4, 1e6, "contact", (0, 1)),
        Parameter("shank_k", "N/m^3", 1e2, 1e5, "wobbling", (0, 0), shared=((1, 0), (6, 0), (7, 0))),
        Parameter("ball", "m", 0.14, 0.17, "ball_distance"),
        Parameter("knee_strength", "-", 0.9, 1.1, "strength", (3,)),
    ])


def test_written_bowler_runs_as_its_values(tmp_path):
    sim = Simulator("felton2014", "torque")
    t = _table()
    x = t.base_values(sim)
    x += np.array([0.02, 0.01, 0.04, math.radians(0.5), 0.01, 0.02, 0.005, -0.02, 5e3, 100.0,
                   0.004, 0.05])
    r = sim.run(**t.kwargs(x, sim))
    out = write_bowler("felton2014", t, x, sim, tmp_path / "b.toml", "test write")
    written = Simulator(load_bowler(out), "torque").run()
    for k in ("ball_release_speed_mps", "release_time_s", "com_velocity_release_mps",
              "impulse_Ns"):
        # the written coefficients round differently from the in-memory rotation (1e-16), which
        # moves the adaptive steps: measured 6e-8 relative on the re-matched built-in bowler
        np.testing.assert_allclose(written.summary[k], r.summary[k], rtol=1e-6, atol=1e-6)
    # comments and the untouched keys stay; the changed tables say how they were found
    text = out.read_text()
    src = bowler_file("felton2014").read_text()
    assert text.splitlines()[0] == src.splitlines()[0]
    doc = tomlkit.parse(text)
    assert doc["contact"]["front"]["toe"]["source"].startswith("test write (vertical_stiffness)")
    assert doc["segments"]["front_shank"]["mass"] == tomlkit.parse(src)["segments"]["front_shank"]["mass"]


def test_invalid_result_is_not_written(tmp_path):
    sim = Simulator("felton2014", "angle")
    t = ParameterTable([Parameter("toe_kv", "N/m", -1e6, 1e6, "contact", (0, 1))])
    with pytest.raises(InputError):
        write_bowler("felton2014", t, np.array([-5.0]), sim, tmp_path / "b.toml", "bad")
    assert not (tmp_path / "b.toml").exists()
    assert not list(tmp_path.iterdir())
