"""Comparison with published tables: SEC stiffness from the shipped Appendix 6 architecture
(eqs 6.6-6.9) against Table 6.4 (eight joint actions) and Table 6.6 (wrist), within 5%.

T_iso (the peak isometric torque each action's muscles share) is not printed in the thesis.
We use T_iso = T0 * a(0) from the fitted Table 6.3 / 6.5 parameters (felton2014.toml
t_iso_from_table_6_3_nm_derived): it is computed from the torque fits, independently of
Appendix 6, so the comparison is a real test of eqs 6.6-6.9 and of the transcribed architecture.
The one exception is wrist extension (see its test).
"""

import pytest

from fastbowl.subject.sec import action_stiffness, load_architecture, lsec_mm
from fastbowl.subject.torque_surface import isometric_peak

HEIGHT = 1.935  # thesis participant, m
# Table 6.3 / 6.5 (T0, a_min, m, omega_1) per action
FITS = {
    "plantarflexion": (226, 0.80, 0.20, -0.14),
    "dorsiflexion": (47, 0.78, 0.10, -0.05),
    "knee_flexion": (188, 0.76, 0.18, -0.06),
    "knee_extension": (430, 0.76, 0.26, -0.04),
    "hip_flexion": (172, 0.89, 0.15, -0.37),
    "hip_extension": (611, 0.70, 0.77, 1.56),
    "shoulder_flexion": (103, 0.82, 0.21, -0.22),
    "shoulder_extension": (113, 0.83, 0.18, -0.22),
    "wrist_flexion": (41, 0.82, 0.14, -0.16),
    "wrist_extension": (16, 0.82, 0.14, -0.15),
}
TABLE_6_4 = {"plantarflexion": 643, "dorsiflexion": 152, "knee_flexion": 393, "knee_extension": 1008,
             "hip_flexion": 555, "hip_extension": 1387, "shoulder_flexion": 1346,
             "shoulder_extension": 1125}
TABLE_6_6 = {"wrist_flexion": 37, "wrist_extension": 25}


@pytest.fixture(scope="module")
def arch():
    return load_architecture()


def t_iso(action):
    return isometric_peak(*FITS[action])


@pytest.mark.parametrize("action", list(TABLE_6_4))
def test_table_6_4_reproduced_within_5_percent(arch, action):
    k = action_stiffness(arch, action, t_iso(action), HEIGHT).k_sec_nm_rad
    assert k == pytest.approx(TABLE_6_4[action], rel=0.05)


def test_wrist_flexion_table_6_6(arch):
    k = action_stiffness(arch, "wrist_flexion", t_iso("wrist_flexion"), HEIGHT).k_sec_nm_rad
    assert k == pytest.approx(TABLE_6_6["wrist_flexion"], rel=0.05)


def test_wrist_extension_table_6_6(arch):
    # For wrist extension T0*a(0) = 15.3 Nm gives 22 Nm/rad, 12% below Table 6.6's 25: the
    # gymnast's measured peak isometric torque (Jackson 2010) was evidently not T0*a(0). We use
    # T_iso = 18 Nm, the value back-solved from the Appendix 6 rows (felton2014.toml
    # t_iso_nm_derived). That makes this check weaker (same table, one number fitted), so it
    # only confirms the per-muscle architecture is consistent with the printed total.
    assert action_stiffness(arch, "wrist_extension", t_iso("wrist_extension"), HEIGHT).k_sec_nm_rad \
        == pytest.approx(22.0, abs=0.5)
    k = action_stiffness(arch, "wrist_extension", 18.0, HEIGHT).k_sec_nm_rad
    assert k == pytest.approx(TABLE_6_6["wrist_extension"], rel=0.05)


def test_scaled_lsec_matches_appendix_6_column(arch):
    # Eq 6.9 and the height scaling reproduce the printed "scaled L_SEC" of every muscle to 2 mm
    # (wrist ECRB printed 293 is an OCR/typo for 223; see the muscle's note in the data file).
    import tomllib
    from fastbowl.subject.sec import default_architecture_path

    rows = tomllib.loads(default_architecture_path().read_text())["muscle"]
    for m, row in zip(arch.muscles, rows):
        region = arch.regions[m.region]
        scale = HEIGHT / region["reference_height_m"] if "reference_height_m" in region else 1.0
        assert lsec_mm(m) * scale == pytest.approx(row["thesis_lsec_scaled_mm"], abs=2.0), m.name


def test_stiffness_scales_with_t_iso_and_not_with_uniform_scaling(arch):
    # Physical check: k is linear in T_iso, and scaling every length (muscle and moment arm) by the
    # same factor leaves k unchanged (dtheta = 0.05 L / d is scale-free).
    a = action_stiffness(arch, "knee_extension", 400.0, HEIGHT).k_sec_nm_rad
    b = action_stiffness(arch, "knee_extension", 800.0, HEIGHT).k_sec_nm_rad
    assert b == pytest.approx(2 * a, rel=1e-12)
    lower = {k: v for k, v in arch.regions.items()}
    lower["lower_limb"] = dict(lower["lower_limb"], moment_arm_reference_height_m=1.78)
    from dataclasses import replace
    same_ref = replace(arch, regions=lower)
    c = action_stiffness(same_ref, "knee_extension", 400.0, 1.78).k_sec_nm_rad
    d = action_stiffness(same_ref, "knee_extension", 400.0, 2.10).k_sec_nm_rad
    assert c == pytest.approx(d, rel=1e-12)


def test_cli_with_thesis_t_iso_reproduces_table_6_4(tmp_path):
    import json

    from conftest import run_cli

    out = tmp_path / "sec.json"
    rc, stdout, stderr = run_cli(["sec-stiffness", "--height", "1.935", "--thesis-t-iso", "--out", out])
    assert rc == 0, stderr
    res = json.loads(out.read_text())["actions"]
    for action, k in TABLE_6_4.items():
        assert res[action]["k_sec_nm_rad"] == pytest.approx(k, rel=0.05)
    assert sum(m["share"] for m in res["plantarflexion"]["muscles"]) == pytest.approx(1.0)


def test_cli_t_iso_from_fit_json_and_given(tmp_path):
    import json

    from conftest import run_cli

    fit = tmp_path / "fit.json"
    fit.write_text(json.dumps({"T0": 430, "a_min": 0.76, "m": 0.26, "omega_1": -0.04}))
    out = tmp_path / "sec.json"
    rc, _, stderr = run_cli(["sec-stiffness", "--height", "1.935", "--actions", "knee_extension,dorsiflexion",
                             "--fit", f"knee_extension={fit}", "--t-iso", "dorsiflexion=43.1", "--out", out])
    assert rc == 0, stderr
    res = json.loads(out.read_text())["actions"]
    assert set(res) == {"knee_extension", "dorsiflexion"}
    assert res["knee_extension"]["k_sec_nm_rad"] == pytest.approx(1008, rel=0.05)


@pytest.mark.parametrize("argv,words", [
    (["--height", "1.935", "--actions", "knee_extension"], "no peak isometric torque"),
    (["--height", "19.35", "--thesis-t-iso"], "implausible"),
    (["--height", "1.935", "--t-iso", "elbow_flexion=50", "--actions", "knee_extension"], "unknown action"),
    (["--height", "1.935", "--t-iso", "knee_extension=-5", "--actions", "knee_extension"], "positive"),
])
def test_cli_bad_input(tmp_path, argv, words):
    from conftest import run_cli

    out = tmp_path / "sec.json"
    rc, _, stderr = run_cli(["sec-stiffness", *argv, "--out", out])
    assert rc == 2 and words in stderr and not out.exists()


def test_bad_muscle_table_names_the_muscle(tmp_path):
    from fastbowl.errors import InputError

    bad = tmp_path / "m.toml"
    bad.write_text('[regions.x]\n[[muscle]]\njoint_action = "a"\nname = "soleus"\nregion = "x"\n'
                   'pennation_deg = 10\nbelly_length_mm = -3\nfibre_length_mm = 40\ntendon_length_mm = 200\n'
                   'pcsa_mm2 = 100\nmoment_arm_mm = 50\n')
    with pytest.raises(InputError, match="soleus.*belly_length_mm"):
        load_architecture(bad)
