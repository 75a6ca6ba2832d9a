"""The quintic ramp profile (eqs 4.13-4.15) and the Table 8.1 bounds."""

import numpy as np
import pytest

from fastbowl.errors import InputError
from fastbowl.muscles.activation import (
    A0, A1, A2, TR1, TR2, TS1, TS2, activation_level, check_activation_bounds, quintic,
)
from fastbowl.muscles.layout import ACTIONS
from fastbowl.muscles.pack import pack_activations

import _muscle_reference as ref


def _d(f, x, h=1e-5):
    return (f(x + h) - f(x - h)) / (2 * h)


def _dd(f, x, h=1e-4):
    return (f(x + h) - 2 * f(x) + f(x - h)) / h**2


def test_quintic_ends_have_zero_velocity_and_acceleration():
    assert quintic(0.0) == 0.0 and quintic(1.0) == 1.0
    for z in (0.0, 1.0):
        assert abs(_d(quintic, z)) < 1e-8
        assert abs(_dd(quintic, z)) < 1e-3   # S'' ~ 60 z, so h^1 accuracy at the ends
    z = np.linspace(0, 1, 1001)
    s = np.array([quintic(x) for x in z])
    assert np.all(np.diff(s) > 0)


@pytest.mark.parametrize("i", range(len(ACTIONS)))
def test_each_ramp_smooth_at_its_ends_and_monotone(packed, i):
    row = packed[1][i]
    f = lambda t: activation_level(t, row)  # noqa: E731
    t1, t1e = row[TS1], row[TS1] + row[TR1]
    t2 = t1e + row[TS2]
    t2e = t2 + row[TR2]
    for t in (t1, t1e, t2, t2e):
        assert abs(_d(f, t, 1e-6)) < 1e-4           # zero velocity at every ramp end
        assert abs(_dd(f, t, 1e-5)) < 0.5           # zero acceleration (O(h) one-sided)
    for (ta, tb, a, b) in ((t1, t1e, row[A0], row[A1]), (t2, t2e, row[A1], row[A2])):
        ts = np.linspace(ta, tb, 401)
        v = np.array([f(t) for t in ts])
        dv = np.diff(v) * np.sign(b - a)
        assert np.all(dv >= -1e-15)                 # monotone towards the new level
        assert v[0] == pytest.approx(a) and v[-1] == pytest.approx(b)


@pytest.mark.parametrize("i", range(len(ACTIONS)))
def test_profile_continuous_and_matches_reference(packed, i):
    row = packed[1][i]
    ts = np.linspace(-0.1, 0.9, 4001)
    v = np.array([activation_level(t, row) for t in ts])
    assert np.max(np.abs(np.diff(v))) < 0.01       # no jumps on a 0.25 ms grid
    r = np.array([ref.ramp_profile(t, *row) for t in ts])
    np.testing.assert_allclose(v, r, atol=1e-13)


def test_ts2_is_a_delay_after_ramp_one():
    # a0 a1 ts1 tr1 a2 ts2 tr2: ramp 2 starts at 0.05 + 0.18 + 0.13 = 0.36 s
    row = np.array([0.44, 0.75, 0.05, 0.18, 0.57, 0.13, 0.09])
    assert activation_level(0.3599, row) == pytest.approx(0.75)
    assert activation_level(0.36 + 0.045, row) == pytest.approx(0.5 * (0.75 + 0.57))
    assert activation_level(0.45, row) == pytest.approx(0.57)


def test_appendix_11_is_within_table_8_1(thesis_table):
    pack_activations(thesis_table)   # raises if any profile is out of bounds


def test_out_of_bounds_names_action_and_parameter(thesis_table):
    vals = dict(thesis_table["activations"]["front_knee_flexion"])
    vals["tr1"] = 0.03
    with pytest.raises(InputError) as e:
        check_activation_bounds("front_knee_flexion", vals, source="x.toml")
    assert e.value.field == "torque.activations.front_knee_flexion.tr1"
    assert "front_knee_flexion" in str(e.value) and "x.toml" in str(e.value)
    assert len(check_activation_bounds("front_knee_flexion", vals, allow_out_of_bounds=True)) == 1
    # co-contraction bound on a0 for the front leg, a0 <= 0.5 and ts1 <= 0.2 s for the bowling shoulder
    vals = dict(thesis_table["activations"]["front_hip_extension"], a0=0.1)
    with pytest.raises(InputError, match="a0"):
        check_activation_bounds("front_hip_extension", vals)
    vals = dict(thesis_table["activations"]["bowling_shoulder_extension"], ts1=0.22)
    with pytest.raises(InputError, match="ts1"):
        check_activation_bounds("bowling_shoulder_extension", vals)
    check_activation_bounds("back_hip_extension", dict(thesis_table["activations"]["back_hip_extension"], ts1=0.22))
