"""The section-10.3 studies: JSON keys on tiny budgets, repeatability with the seed, the local
sensitivities against an independent finite-difference check, and checkpoint/resume."""

import json
import math

import numpy as np
import pytest

from fastbowl.cli import main
from fastbowl.simulate.simulator import IC_NAMES, N_IC
from fastbowl.studies import questions as Q

COMMON_KEYS = {"question", "bowler", "bowler_sha256", "landing_distance_m", "seed", "samples",
               "inputs", "results", "runs", "wall_time_s", "fastbowl_version", "command"}


def _study(tmp_path, name, *extra):
    out = tmp_path / name
    assert main(["study", name, "--out", str(out), "--workers", "1", *extra]) == 0
    return json.loads((out / "study.json").read_text())


def test_initial_conditions_keys_and_seed(tmp_path):
    a = _study(tmp_path, "initial-conditions", "--samples", "4", "--seed", "3")
    assert COMMON_KEYS <= set(a)
    res = a["results"]
    names = [r["input"] for r in res["local_sensitivities"]]
    assert {"com_vx", "com_vy", "trunk_angle", "front_knee_angle"} <= set(names)
    assert [r["rank"] for r in res["local_sensitivities"]] == list(range(1, len(names) + 1))
    assert res["sample"]["n"] == 4 and a["runs"] == 1 + 4 * len(names) + 4
    b = _study(tmp_path / "again", "initial-conditions", "--samples", "4", "--seed", "3")
    assert a["results"] == b["results"]
    c = _study(tmp_path / "other", "initial-conditions", "--samples", "4", "--seed", "4")
    assert c["results"]["sample"] != a["results"]["sample"]


def test_sensitivities_equal_an_independent_finite_difference(tmp_path):
    """The study's central differences against differences computed here directly on the
    simulator, at the study's two steps, and the study's flag of whether the two steps agree."""
    a = _study(tmp_path, "initial-conditions", "--samples", "2")
    ctx = Q.context("felton2014")
    by = {r["input"]: r for r in a["results"]["local_sensitivities"]}
    for name, rng, unit in (("com_vx", Q.COM_VELOCITY_RANGE, 1.0),
                            ("front_knee_angle", Q.ANGLE_RANGE, math.radians(1.0))):
        for h in (1.0, 0.5):
            x = np.zeros(N_IC)
            x[IC_NAMES.index(name)] = h * rng
            fp = ctx.sim.run(initial=x).summary["ball_release_speed_mps"]
            fm = ctx.sim.run(initial=-x).summary["ball_release_speed_mps"]
            fd = (fp - fm) / (2 * h * rng / unit)
            assert by[name]["sensitivity_at_steps"][str(h)] == pytest.approx(fd, rel=1e-9, abs=1e-12)
        s = by[name]["sensitivity_at_steps"]
        agree = abs(s["1.0"] - s["0.5"]) <= Q.STEP_AGREEMENT * max(abs(s["1.0"]), abs(s["0.5"])) + 1e-9
        assert by[name]["steps_agree"] == agree


def test_activation_noise_keys(tmp_path):
    a = _study(tmp_path, "activation-noise", "--samples", "6", "--timing-sd-ms", "0,5")
    assert COMMON_KEYS <= set(a)
    m = a["results"]["matched"]
    assert [r["timing_sd_ms"] for r in m["sweep"]] == [0.0, 5.0]
    assert m["sweep"][1]["n"] == 6
    # zero timing noise with level noise still moves the speed; the nominal is the bowler's
    assert math.isfinite(m["nominal_ball_speed_mps"])


def test_noisy_activations_keep_their_structure():
    act = np.tile(np.array([0.3, 0.8, 0.05, 0.1, 0.4, 0.05, 0.08]), (13, 1))
    X = Q.noisy_activations(act, np.random.default_rng(1), 0.005, 0.02, 500)
    assert X.shape == (500, 13, 7)
    assert X[:, :, [0, 1, 4]].min() >= 0 and X[:, :, [0, 1, 4]].max() <= 1
    assert X[:, :, 5].min() >= 0 and X[:, :, [3, 6]].min() >= 1e-3
    # onset noise has the requested SD
    assert np.std(X[:, :, 2] - 0.05) == pytest.approx(0.005, rel=0.05)


def test_segments_and_com_direction_keys(tmp_path):
    s = _study(tmp_path, "segments", "--step", "0.05")
    rows = s["results"]["sensitivities"]
    assert len(rows) == len(Q.SEGMENTS) * len(Q.PROPERTIES)
    assert s["runs"] == 1 + 2 * len(rows)
    c = _study(tmp_path, "com-direction", "--directions-deg=-20,-15,-10")
    assert [r["direction_deg"] for r in c["results"]["rows"]] == [-20.0, -15.0, -10.0]
    # constant speed: only the direction changes
    from fastbowl.bowler import load_bowler

    v0 = load_bowler("felton2014")["initial"]["com_velocity"]
    assert c["inputs"][0]["speed_mps"] == pytest.approx(math.hypot(*v0))


def test_scaled_bowler_keeps_the_model_consistent():
    from fastbowl.bowler import load_bowler

    b = load_bowler("felton2014")
    m = Q.scaled_bowler(b, "front_thigh", "mass", 1.05)
    for part in ("segments", "wobbling"):
        assert m[part]["front_thigh"]["mass"] == pytest.approx(1.05 * b[part]["front_thigh"]["mass"])
        assert m[part]["front_thigh"]["inertia"] == pytest.approx(1.05 * b[part]["front_thigh"]["inertia"])
    L_ = Q.scaled_bowler(b, "front_foot", "length", 0.95)
    assert L_["segments"]["front_foot"]["mtp_heel"] == pytest.approx(0.95 * b["segments"]["front_foot"]["mtp_heel"])
    assert L_["segments"]["front_foot"]["inertia"] == pytest.approx(0.95 ** 2 * b["segments"]["front_foot"]["inertia"])


def test_resume_gives_the_uninterrupted_result(tmp_path):
    ck = tmp_path / "run.sqlite"
    a = _study(tmp_path, "com-direction", "--directions-deg=-20,-15", "--checkpoint", str(ck))
    b = _study(tmp_path / "resumed", "com-direction", "--directions-deg=-20,-15",
               "--checkpoint", str(ck), "--resume")
    assert a["results"] == b["results"]
    # another study's checkpoint is refused
    assert main(["study", "com-direction", "--out", str(tmp_path / "x"), "--workers", "1",
                 "--directions-deg=-20,-10", "--checkpoint", str(ck), "--resume"]) == 2
    assert not (tmp_path / "x").exists()


def test_bad_input_is_named(tmp_path, capsys):
    assert main(["study", "segments", "--out", str(tmp_path / "o"), "--step", "0.9"]) == 2
    assert "--step" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()
    assert main(["study", "activation-noise", "--out", str(tmp_path / "o"), "--from",
                 str(tmp_path)]) == 2
    assert "bowler.toml" in capsys.readouterr().err


def test_strength_and_robust_optimum_keys(tmp_path):
    """Tiny budgets: the structure of the strength ranking and of the robust-optimum comparison
    (the budgets that answer the questions are the defaults, docs/beyond-the-thesis.md)."""
    s = _study(tmp_path, "strength", "--evaluations", "4", "--scales", "1.05")
    cases = s["results"]["cases"]
    assert cases[0]["joint"] == "baseline" and len(cases) == 1 + 7 + 1
    assert {r["joint"] for r in s["results"]["ranking"]} >= {"front_knee", "bowling_shoulder",
                                                             "all joints"}
    # the start (the bowler's technique) is always a candidate: no case ends below it unless
    # its strength changed
    base = Q.context("felton2014").sim.run().summary["ball_release_speed_mps"]
    assert cases[0]["ball_speed_mps"] >= base - 1e-9
    a = _study(tmp_path, "activation-noise", "--samples", "4", "--timing-sd-ms", "5",
               "--evaluations", "4", "--robust-draws", "2")
    r = a["results"] and a["robust_optimum"]
    for k in ("nominal", "robust"):
        assert r[k]["under_noise_ball_speed_mps"]["n"] == 4
        assert np.array(r[k]["activations"]).shape == (13, 7)
    assert {"top_speed_traded_mps", "mean_speed_change_under_noise_mps", "method"} <= set(r)
