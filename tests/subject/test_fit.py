"""Torque-surface fitting (``fastbowl fit-strength``) on synthetic dynamometer data generated from
each Table 6.3 column (tests/subject/synthetic.py): 3% noise, 10% of the trials at 85% effort.

Budget: 20,000 annealing evaluations + at most 4,000 for the Powell polish per column (about
2-5 s each here), serial (workers=1). Data seed 2026 for every column; optimiser seed 0.

What is checked (issue 4): the fitted surface is within 3% of Tmax (RMS) of the true surface over
the measured domain; the WRMS is close to the noise level; T0 is within 5% of the truth.
T0 is only weakly identified by this protocol: the data fix T0*a(0) (the isometric peak) and the
Hill curve from 50 deg/s up, and T0 follows by extrapolating the concentric curve to zero speed.
Over other data seeds (1-3) T0 errors of up to ~10% were seen for dorsiflexion and hip flexion
with the surface still within 1.5% of Tmax. For hip extension (omega_1 = +1.56 rad/s, m = 0.77:
a(omega) is still rising at the top test speed of 250 deg/s) T0 is not identifiable at all
(~20-28% low on every seed tried); there the test asserts T0*a(0) instead and says so.
"""

import json

import numpy as np
import pytest

from conftest import run_cli
from fastbowl.subject.dynamometer import read_dynamometer_csv
from fastbowl.subject.fit import FitSettings, WrmsObjective, fit_torque_surface
from fastbowl.subject.torque_surface import isometric_peak, t_mvc_from_params
from synthetic import TABLE_6_3, make_data, write_csv

DATA_SEED = 2026
BUDGET = 20000
T0_NOT_IDENTIFIABLE = {"hip_extension"}


def _vector(p):
    return [p["T0"], p["omega_max"], p["omega_c"] / p["omega_max"], p["a_min"], p["m"],
            p["omega_1"], p["k2"], p["theta_opt"]]


@pytest.fixture(scope="module", params=list(TABLE_6_3))
def fitted(request, tmp_path_factory):
    action = request.param
    rows, truth = make_data(action, seed=DATA_SEED, samples=20)
    path = tmp_path_factory.mktemp(action) / "data.csv"
    write_csv(path, rows)
    data = read_dynamometer_csv(path)
    fit = fit_torque_surface(data, FitSettings(seed=0, max_evaluations=BUDGET, workers=1))
    return action, data, truth, fit


def test_surface_within_3_percent_of_tmax_over_measured_domain(fitted):
    action, data, truth, fit = fitted
    th = np.linspace(data.angle.min(), data.angle.max(), 30)
    w = np.linspace(data.velocity.min(), data.velocity.max(), 30)
    TH, W = np.meshgrid(th, w)
    rms = np.sqrt(np.mean((t_mvc_from_params(TH, W, fit.params) - t_mvc_from_params(TH, W, truth)) ** 2))
    assert 100 * rms / truth["Tmax"] < 3.0


def test_wrms_close_to_noise(fitted):
    action, data, truth, fit = fitted
    noise = 0.03 * np.sqrt(np.mean(data.torque ** 2))  # RMS of the added 3% noise, Nm
    assert 0.6 * noise < fit.wrms_nm < 1.3 * noise
    # the optimiser reached at least the score of the true parameters on these data
    truth_score = WrmsObjective(data.angle, data.velocity, data.torque, 0.25)(_vector(truth))
    assert fit.wrms_nm <= truth_score * 1.02
    # the one-sided weighting keeps most points on or below the surface (Forrester et al.)
    assert fit.fraction_below > 0.5


def test_t0_within_5_percent(fitted):
    action, data, truth, fit = fitted
    iso_fit = isometric_peak(fit.params["T0"], fit.params["a_min"], fit.params["m"], fit.params["omega_1"])
    iso_true = isometric_peak(truth["T0"], truth["a_min"], truth["m"], truth["omega_1"])
    assert iso_fit == pytest.approx(iso_true, rel=0.05)
    if action in T0_NOT_IDENTIFIABLE:
        pytest.skip(f"{action}: T0 is not identifiable from this protocol (see module docstring); "
                    f"fitted {fit.params['T0']:.0f} vs true {truth['T0']} Nm, T0*a(0) asserted instead")
    assert fit.params["T0"] == pytest.approx(truth["T0"], rel=0.05)


def test_parameters_respect_table_6_1_bounds(fitted):
    action, data, truth, fit = fitted
    p = fit.params
    assert p["Tmax"] == pytest.approx(1.4 * p["T0"])
    assert 0.15 - 1e-9 <= p["omega_c"] / p["omega_max"] <= 0.5 + 1e-9
    assert 0.5 <= p["a_min"] <= 0.99 and 0.0 < p["m"] <= 1.0
    assert -3.14 <= p["omega_1"] <= 1.57 and 0.0 <= p["k2"] <= 2.0
    assert p["omega_max"] >= data.velocity.max()


def _csv(tmp_path, action="knee_flexion", seed=7):
    rows, _ = make_data(action, seed=seed, samples=10)
    path = tmp_path / "d.csv"
    write_csv(path, rows)
    return path


def test_cli_same_seed_same_result_and_json_keys(tmp_path):
    data = _csv(tmp_path)
    outs = []
    for i, seed in enumerate((3, 3, 4)):
        out = tmp_path / f"fit{i}.json"
        rc, stdout, stderr = run_cli(["fit-strength", data, "--action", "knee_flexion", "--out", out,
                                      "--seed", seed, "--evaluations", 2000])
        assert rc == 0, stderr
        outs.append(json.loads(out.read_text()))
    assert list(outs[0]) == ["T0", "Tmax", "omega_max", "omega_c", "a_min", "m", "omega_1", "k2",
                             "theta_opt", "wrms_percent_of_tmax", "seed", "evaluations"]
    assert outs[0] == outs[1]
    assert outs[0]["seed"] == 3 and outs[2]["seed"] == 4
    assert outs[0] != outs[2]


def test_cli_plot_writes_png(tmp_path):
    data = _csv(tmp_path)
    out = tmp_path / "fit.json"
    rc, _, stderr = run_cli(["fit-strength", data, "--action", "knee_flexion", "--out", out,
                             "--plot", "--evaluations", 500])
    assert rc == 0, stderr
    assert (tmp_path / "fit.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_crank_offset_converts_to_joint_angles(tmp_path):
    # Crank angle = joint angle + 0.3 rad (the thesis's ankle rule). Fitting crank angles with
    # --crank-offset 0.3 must give the joint-angle optimum: the same fit as without conversion,
    # shifted by -0.3 rad (the theta_opt bounds follow the data, so the annealing path is the
    # same up to rounding).
    rows, _ = make_data("dorsiflexion", seed=11, samples=10)
    crank = tmp_path / "c.csv"
    write_csv(crank, [(a + 0.3, w, t, n) for a, w, t, n in rows])
    data = read_dynamometer_csv(crank)
    from fastbowl.subject.dynamometer import crank_offset

    joint = crank_offset(0.3).apply(data)
    assert np.allclose(joint.angle, data.angle - 0.3) and np.array_equal(joint.velocity, data.velocity)
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    assert run_cli(["fit-strength", crank, "--action", "dorsiflexion", "--out", a, "--evaluations", 1500])[0] == 0
    rc, stdout, stderr = run_cli(["fit-strength", crank, "--action", "dorsiflexion", "--out", b,
                                  "--evaluations", 1500, "--crank-offset", "0.3"])
    assert rc == 0, stderr
    assert "crank -> joint" in stdout
    fa, fb = json.loads(a.read_text()), json.loads(b.read_text())
    assert fb["theta_opt"] == pytest.approx(fa["theta_opt"] - 0.3, abs=0.01)
    assert fb["T0"] == pytest.approx(fa["T0"], rel=0.01)


def test_crank_goniometer_linear_map(tmp_path):
    from fastbowl.subject.dynamometer import crank_from_goniometer

    g = tmp_path / "g.csv"
    g.write_text("crank_angle_rad,joint_angle_rad\n1.0,2.1\n1.5,2.55\n2.0,3.0\n")
    cmap = crank_from_goniometer(g)
    assert cmap.slope == pytest.approx(0.9) and cmap.offset == pytest.approx(1.2)


HEADER = "angle_rad,velocity_rad_s,torque_Nm,trial\n"


def _good_rows():
    rows, _ = make_data("knee_flexion", seed=7, samples=10)
    return [f"{a:.5f},{w:.5f},{t:.3f},{n}" for a, w, t, n in rows]


@pytest.mark.parametrize("mutate,field,words", [
    (lambda h, r: ("angle_rad,velocity_rad_s,trial\n", r), "torque_Nm", "missing column"),
    (lambda h, r: (h, r[:3] + ["2.0,0.5,abc,x"] + r[3:]), "torque_Nm", "line 5"),
    (lambda h, r: (h, [x for x in r if not x.split(",")[1].startswith("-")]), "velocity_rad_s", "eccentric"),
    (lambda h, r: (h, [x for x in r if float(x.split(",")[1]) != 0.0]), "velocity_rad_s", "isometric"),
    (lambda h, r: (h, ["120," + x.split(",", 1)[1] for x in r]), "angle_rad", "degrees"),
    (lambda h, r: (h, r[:5]), None, "usable rows"),
])
def test_bad_dynamometer_csv_is_rejected(tmp_path, mutate, field, words):
    header, rows = mutate(HEADER, _good_rows())
    path = tmp_path / "bad.csv"
    path.write_text(header + "\n".join(rows) + "\n")
    out = tmp_path / "fit.json"
    rc, _, stderr = run_cli(["fit-strength", path, "--action", "knee_flexion", "--out", out, "--evaluations", 200])
    assert rc == 2
    assert words in stderr and (field is None or field in stderr)
    assert not out.exists()


def test_nan_rows_are_dropped_with_a_warning_naming_the_lines(tmp_path):
    rows = _good_rows()
    rows[2] = "nan,0.0,10.0,x"
    rows[9] = rows[9].split(",")[0] + ",,5.0,x"
    path = tmp_path / "d.csv"
    path.write_text(HEADER + "\n".join(rows) + "\n")
    out = tmp_path / "fit.json"
    rc, _, stderr = run_cli(["fit-strength", path, "--action", "knee_flexion", "--out", out, "--evaluations", 200])
    assert rc == 0
    assert "dropped 2 row(s) with an empty or NaN cell (line 4, 11)" in stderr
    assert out.exists()


@pytest.mark.parametrize("extra,words", [
    (["--omega-max-max", "1.0"], "--omega-max-max"),
    (["--theta-opt-bounds", "3", "2"], "LO must be below HI"),
    (["--omega-max-min", "0.5"], "not above the fastest"),
    (["--over-weight", "0"], "--over-weight"),
])
def test_bad_fit_options(tmp_path, extra, words):
    data = _csv(tmp_path)
    out = tmp_path / "fit.json"
    rc, _, stderr = run_cli(["fit-strength", data, "--action", "knee_flexion", "--out", out,
                             "--evaluations", 200, *extra])
    assert rc == 2 and words in stderr and not out.exists()
