"""Parameter tables: the vector -> Simulator.run arguments mapping."""

import numpy as np
import pytest

from fastbowl.errors import InputError
from fastbowl.simulate.simulator import IC_NAMES, Simulator
from fastbowl.studies.parameters import Parameter, ParameterTable


@pytest.fixture(scope="module")
def sim():
    return Simulator("felton2014", "torque")


def test_kwargs_write_each_entry_and_keep_the_rest(sim):
    t = ParameterTable([
        Parameter("knee_ext_a1", "-", 0.0, 1.0, "activations", (3, 1)),
        Parameter("com_vx", "m/s", -0.1, 0.1, "initial", (IC_NAMES.index("com_vx"),)),
        Parameter("release", "rad", 2.0, 3.5, "release"),
        Parameter("toe_kv", "N/m", 1e4, 1e6, "contact", (0, 1)),
    ])
    x = np.array([0.5, 0.05, 2.9, 2e5])
    kw = t.kwargs(x, sim)
    act = sim.config.act
    assert kw["activations"][3, 1] == 0.5
    mask = np.ones(act.shape, bool)
    mask[3, 1] = False
    assert np.array_equal(kw["activations"][mask], sim._base["act"][mask])
    assert kw["initial"][0] == 0.05 and not kw["initial"][1:].any()
    assert kw["release"] == 2.9 and kw["contact"][0, 1] == 2e5
    base = t.base_values(sim)
    assert base[0] == sim._base["act"][3, 1] and base[1] == 0.0
    # the bowler's own values reproduce the bowler's run
    r = sim.run(**t.kwargs(base, sim))
    assert r.summary["ball_release_speed_mps"] == sim.run().summary["ball_release_speed_mps"]


def test_trial_parameters_apply_to_their_trial_only(sim):
    t = ParameterTable([
        Parameter("release_1", "rad", 2.0, 3.5, "release", trial=0),
        Parameter("release_2", "rad", 2.0, 3.5, "release", trial=1),
        Parameter("toe_kv", "N/m", 1e4, 1e6, "contact", (0, 1)),
    ])
    x = np.array([2.5, 2.6, 3e5])
    assert t.kwargs(x, sim, trial=0)["release"] == 2.5
    assert t.kwargs(x, sim, trial=1)["release"] == 2.6
    assert t.kwargs(x, sim, trial=1)["contact"][0, 1] == 3e5


def test_bad_tables_are_refused():
    with pytest.raises(InputError, match="bounds"):
        Parameter("a", "-", 1.0, 0.0, "release")
    with pytest.raises(InputError, match="unknown run argument"):
        Parameter("a", "-", 0.0, 1.0, "nothing")
    with pytest.raises(InputError, match="duplicate"):
        ParameterTable([Parameter("a", "-", 0, 1, "release"), Parameter("a", "-", 0, 1, "release")])
