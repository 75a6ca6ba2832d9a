"""The torque-driven bowler (issue "The torque-driven bowler"): wiring, bad input, and the thesis's
matched trial."""

import copy
import math

import numpy as np
import pytest

from fastbowl.bowler import Bowler, load_bowler
from fastbowl.cli import main
from fastbowl.simulate import simulate
from pinned import pinned, pinned_count

ACTS = load_bowler("felton2014")["torque"]["activations"]


def test_muscles_move_the_torque_driven_joints(felton):
    """Generators on vs off from the same initial state: the joint torques differ and are finite."""
    on = simulate(felton, "torque", t_max=0.02, release=False)
    off = simulate(felton, "torque", t_max=0.02, release=False, muscles=False)
    assert on.summary["status"] == "ok"
    dk = np.abs(on.joint_angles["front_knee"][-1] - off.joint_angles["front_knee"][-1])
    assert dk > math.radians(0.1)
    assert on.activations is not None and set(on.activations) >= {"bowling_shoulder_extension"}
    # the bowler's profiles (matched inside Table 8.1 from Appendix 11's): back hip flexion holds
    # a0 until its first ramp starts after t = 0; the bowling shoulder's first ramp started before
    # t = 0 (ts1 < 0), so at t = 0 it is -ts1/tr1 into that ramp
    bh, bs = ACTS["back_hip_flexion"], ACTS["bowling_shoulder_extension"]
    assert bh["ts1"] > 0 and on.activations["back_hip_flexion"][0] == pytest.approx(bh["a0"])
    assert bs["ts1"] < 0
    z = -bs["ts1"] / bs["tr1"]
    assert on.activations["bowling_shoulder_extension"][0] == pytest.approx(
        bs["a0"] + (bs["a1"] - bs["a0"]) * z**3 * (6 * z**2 - 15 * z + 10))
    assert "penalties" in on.summary and "front_ankle_beyond_range_deg" in on.summary["penalties"]
    # the output's joint torques are the torques that moved the joints: the bowling shoulder has
    # only its extensor, T = 71 Nm x A(t) on q29 (section 6.2.3), no passive torque
    a0 = on.activations["bowling_shoulder_extension"][0]
    assert on.joint_torques["bowling_shoulder"][0] == pytest.approx(71.0 * a0, rel=1e-9)
    assert np.abs(on.joint_torques["front_knee"]).max() > 1.0


def test_out_of_bounds_activation_is_a_clear_error(tmp_path, capsys):
    acts = {k: dict(v) for k, v in ACTS.items()}
    acts["front_knee_extension"]["tr1"] = 0.01  # Table 8.1: ramp time 0.07-0.25 s
    lines = []
    for action, vals in acts.items():
        lines.append(f"[activations.{action}]")
        lines += [f"{k} = {v}" for k, v in vals.items() if k != "source"]
    p = tmp_path / "acts.toml"
    p.write_text("\n".join(lines) + "\n")
    out = tmp_path / "run"
    rc = main(["simulate", "--mode", "torque", "--activations", str(p), "--out", str(out)])
    err = capsys.readouterr().err
    assert rc == 2 and "front_knee_extension" in err and "tr1" in err
    assert not out.exists()


def test_torque_mode_without_generators_is_a_clear_error(felton):
    from sim_variants import variant

    b = variant(felton, lambda d: d.pop("torque"))
    from fastbowl.errors import InputError
    with pytest.raises(InputError) as exc:
        simulate(b, "torque", muscles=True, t_max=0.01)
    assert "torque" in str(exc.value)


@pytest.fixture(scope="module")
def matched():
    return simulate(load_bowler("felton2014"), "torque")


def test_matched_trial_reproduces_the_recorded_delivery(matched):
    """Regression: the built-in bowler was matched to these figures by `fastbowl match`, so
    passing shows the match still holds, not that the model predicts them.

    The built-in bowler, torque-driven with its matched activations and initial conditions
    (`fastbowl match --targets`, docs/match.md; the tight regression is
    tests/studies/test_match_builtin.py), against the recorded trial 1 with the issue's first
    tolerances: ball 35.3 m/s +-3% (thesis section 8.4: S4 0.03 %), COM velocity at
    release (2.99, 0.50) m/s +-0.3 m/s per component (Table 5.4), net impulse (-195, +166) N s
    +-15 % per component (Table 5.5, measured by the force plate)."""
    s = matched.summary
    assert s["status"] == "ok" and s["released"]
    assert s["ball_release_speed_mps"] == pytest.approx(35.3, rel=0.03)
    assert s["com_velocity_release_mps"][0] == pytest.approx(2.99, abs=0.3)
    assert s["com_velocity_release_mps"][1] == pytest.approx(0.50, abs=0.3)
    assert s["net_impulse_Ns"][0] == pytest.approx(-195.0, rel=0.15)
    assert s["net_impulse_Ns"][1] == pytest.approx(166.0, rel=0.15)
    # the thesis's contact phase (FFC to release) of fast bowlers is about 0.1 s (Figure 8.11)
    assert 0.08 < s["release_time_s"] < 0.16


def test_matched_trial_figures_are_pinned(matched):
    """Regression: the matched trial's figures as the simulator gives them today (default
    tolerances, ark436), pinned at the tolerance any x86-64 install under the lock holds
    (tests/pinned.py; FASTBOWL_PINS=exact: to the bit): a change in the model, the force laws,
    the tables or the integrator shows here first. Update only with the reason in the commit."""
    s = matched.summary
    assert s["ball_release_speed_mps"] == pinned(35.36458071590064)
    assert s["com_velocity_release_mps"] == pinned([2.987915774618173, 0.5007899910776102])
    assert s["net_impulse_Ns"] == pinned([-188.6321069278996, 162.67703899851577])
    assert s["release_time_s"] == pinned(0.11583487282131649)
    assert s["peak_grf_N"] == pinned([-4755.118812469493, 5941.604380653679])
    assert s["rhs_evaluations"] == pinned_count(1426)


def test_matched_trial_incurs_no_penalties(matched):
    """Thesis section 8.4: none of the penalties was incurred by the matched simulation."""
    assert not matched.summary["penalties_incurred"], matched.summary["penalties"]


def test_front_foot_contact_starts_at_first_contact(matched):
    """The thesis's FFC is the first frame with the ground reaction force above 25 N (section
    5.5.1): the built-in bowler's matched initial state (Appendix 9/11 within the 8.2.1 offsets)
    with its foot (docs/front-foot.md) carries less than that at t = 0 (the match penalises more:
    fastbowl.scoring.foot_contact_rows)."""
    grf0 = matched.grf["front_total"][0]
    assert matched.time[0] == 0.0
    assert 0.0 <= grf0[1] < 25.0, grf0


def test_locked_front_mtp_is_the_stiff_spring_limit(matched):
    """The built-in bowler holds the front MTP at its initial angle (front_mtp_model = "locked",
    the limit of the thesis's 95868 Nm/rad spring that 'prevented the angle of the MTP joint from
    changing', section 6.3.2). The spring itself must give the same delivery: tolerances 100x
    below the matching tolerances of the issue (ball 0.03 %, COM velocity 3 mm/s, net impulse
    0.15 %, release 0.1 ms); measured 2e-5, 8e-4 m/s, 4e-4, 3e-6 s."""
    b = load_bowler("felton2014")
    data = copy.deepcopy(b.data)
    data["torque"]["passive"]["front_mtp_model"] = "spring"
    spring = simulate(Bowler(data=data, path="spring", name="spring"), "torque")
    s, m = spring.summary, matched.summary
    assert s["status"] == "ok" and s["released"]
    assert s["ball_release_speed_mps"] == pytest.approx(m["ball_release_speed_mps"], rel=3e-4)
    assert np.allclose(s["com_velocity_release_mps"], m["com_velocity_release_mps"], atol=3e-3)
    assert np.allclose(s["net_impulse_Ns"], m["net_impulse_Ns"], rtol=1.5e-3)
    assert s["release_time_s"] == pytest.approx(m["release_time_s"], abs=1e-4)
    # the spring lets the MTP move; locked, it stays at the initial angle exactly
    assert np.ptp(matched.joint_angles["front_mtp"]) == 0.0
    assert 0.0 < np.ptp(spring.joint_angles["front_mtp"]) < np.radians(0.5)
