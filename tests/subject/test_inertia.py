"""``fastbowl inertia`` on the three yeadon sample files (tests/data/yeadon, BSD, yeadon project).

Physical verification: our planar segments are compared with yeadon's own Segment objects (an
independent summation inside the package), masses add up to the measured mass, and the
rigid + wobbling elements reassemble the whole segment. Bad input: clear errors, nothing written.
"""

import tomllib
import warnings

import numpy as np
import pytest

from conftest import SAMPLES, YEADON
from fastbowl.subject.measurements import read_measurements
from fastbowl.subject.segments import SEGMENT_NAMES, WOBBLING_NAMES
from fastbowl.subject.yeadon_bridge import build_human, combine_solids, mirrored, yeadon_body


def _values(name):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return read_measurements(YEADON / name).values


@pytest.mark.parametrize("name", SAMPLES)
def test_inertia_command_writes_a_complete_fragment(cli, tmp_path, name):
    out = tmp_path / "inertia.toml"
    rc, stdout, stderr = cli(["inertia", YEADON / name, "--mass", "85", "--body-fat", "7.7",
                              "--out", out])
    assert rc == 0, stderr
    frag = tomllib.loads(out.read_text())
    assert set(frag["segments"]) == set(SEGMENT_NAMES)
    assert set(frag["wobbling"]) == set(WOBBLING_NAMES)
    total = sum(s["mass"] for s in frag["segments"].values()) + \
        sum(w["mass"] for w in frag["wobbling"].values())
    assert total == pytest.approx(85.0, abs=1e-3)  # scaled to the measured mass
    for name_, seg in frag["segments"].items():
        assert seg["mass"] > 0 and seg["inertia"] > 0 and seg["length"] > 0, name_
        if "foot" not in name_:
            assert 0 < seg["com"] < seg["length"], name_
    for w in frag["wobbling"].values():
        assert w["mass"] > 0 and w["inertia"] > 0
    # the wobbling elements carry most of the shank/thigh/trunk mass (75-85% at 7.7% fat)
    for seg in ("front_shank", "front_thigh", "back_shank", "back_thigh"):
        frac = frag["wobbling"][seg]["mass"] / (frag["wobbling"][seg]["mass"] + frag["segments"][seg]["mass"])
        assert 0.7 < frac < 0.9


@pytest.mark.parametrize("name", SAMPLES)
def test_segments_agree_with_yeadons_own_segments(name):
    # yeadon sums its solids into Segments (J1 thigh, J2 shank+foot, A1 upper arm, A2 forearm+hand)
    # with its own code; our planar combination must give the same mass, COM and I_xx.
    values = _values(name)
    human = build_human(values)
    for seg, solids in ((human.J1, human._j_solids[0:3]), (human.J2, human._j_solids[3:9]),
                        (human.A1, human._a_solids[0:2]), (human.A2, human._a_solids[2:7])):
        body = combine_solids(solids, toward_positive_z=False)
        assert body.mass == pytest.approx(seg.mass, rel=1e-12)
        com_from_joint = float(np.linalg.norm(np.ravel(seg.center_of_mass) - np.ravel(seg.pos)))
        assert body.com == pytest.approx(com_from_joint, rel=1e-9)
        assert body.inertia == pytest.approx(float(np.asarray(seg.inertia)[0, 0]), rel=1e-9)
        assert body.length == pytest.approx(seg.length, rel=1e-12)


def test_right_arm_uses_right_arm_measurements():
    # yeadon 2.0.1 builds its right arm from the LEFT arm's stadia; we read each side from a
    # Human's left limbs (the measured one and its mirror image), so a right-arm perimeter counts.
    values = _values("male1.txt")
    base = yeadon_body(values).right.arm["upper_arm"].mass
    fatter = dict(values, Lb1p=values["Lb1p"] * 1.2)
    assert yeadon_body(fatter).right.arm["upper_arm"].mass > base * 1.1
    assert yeadon_body(fatter).left.arm["upper_arm"].mass == pytest.approx(
        yeadon_body(values).left.arm["upper_arm"].mass, rel=1e-12)


def test_handedness_swaps_sides(cli, tmp_path):
    a, b = tmp_path / "r.toml", tmp_path / "l.toml"
    assert cli(["inertia", YEADON / "male1.txt", "--body-fat", "10", "--out", a])[0] == 0
    assert cli(["inertia", YEADON / "male1.txt", "--body-fat", "10", "--out", b,
                "--bowling-arm", "left", "--front-leg", "right"])[0] == 0
    r, l = tomllib.loads(a.read_text()), tomllib.loads(b.read_text())
    assert r["meta"]["bowling_arm"] == "right" and l["meta"]["bowling_arm"] == "left"
    assert r["segments"]["bowling_upper_arm"]["mass"] == pytest.approx(l["segments"]["front_upper_arm"]["mass"])
    assert r["segments"]["front_thigh"]["mass"] == pytest.approx(l["segments"]["back_thigh"]["mass"])
    assert r["segments"]["front_thigh"]["mass"] != pytest.approx(r["segments"]["back_thigh"]["mass"])


def test_mirrored_measurements_mirror_the_body():
    values = _values("male2.txt")
    a, b = yeadon_body(values), yeadon_body(mirrored(values))
    assert a.left.leg["thigh"].mass == pytest.approx(b.right.leg["thigh"].mass, rel=1e-12)
    assert a.right.arm["hand"].inertia == pytest.approx(b.left.arm["hand"].inertia, rel=1e-12)


def test_skinfolds_give_yuhasz_body_fat(cli, tmp_path):
    folds = tmp_path / "skinfolds.toml"
    # sum 48.7 mm -> 0.1051 * 48.7 + 2.585 = 7.70% (the thesis bowler's value)
    folds.write_text("triceps = 8.0\nsubscapular = 9.0\nsupraspinale = 6.0\nabdominal = 10.0\n"
                     "thigh = 10.7\ncalf = 5.0\n")
    out = tmp_path / "f.toml"
    rc, stdout, stderr = cli(["inertia", YEADON / "male1.txt", "--skinfolds", folds, "--out", out])
    assert rc == 0, stderr
    assert "body fat 7.70%" in stdout
    assert "Yuhasz" in tomllib.loads(out.read_text())["meta"]["description"]


def test_female1_stadium_warnings_name_the_measurements(cli, tmp_path):
    rc, _, stderr = cli(["inertia", YEADON / "female1.txt", "--body-fat", "20", "--out", tmp_path / "f.toml"])
    assert rc == 0
    assert "Lb4p/Lb4w" in stderr and "circle" in stderr


def _edited(tmp_path, name, old, new):
    text = (YEADON / name).read_text()
    assert old in text
    path = tmp_path / "bad.txt"
    path.write_text(text.replace(old, new, 1))
    return path


@pytest.mark.parametrize("old,new,field,words", [
    ("Lj3p: 35.1", "", "Lj3p", "missing"),
    ("Lj3p: 35.1", "Lj3p: -35.1", "Lj3p", "positive"),
    ("Lj3p: 35.1", "Lj3p: 351", "Lj3p", "perimeter"),
    ("Lj3p: 35.1", "Lj3p: abc", "Lj3p", "not a number"),
    ("Lj3p: 35.1", "Lj3p: 35.1\nLj3q: 2", "Lj3q", "unknown"),
    ("Lj3p: 35.1", "Lj3p: 35.1\nLj3p: 36", "Lj3p", "more than once"),
    ("Lj5L: 81.6", "Lj5L: 40", "Lj5L", "greater than"),
    ("measurementconversionfactor :  .01", "", "measurementconversionfactor", "missing"),
])
def test_bad_measurement_file_is_rejected_by_name(cli, tmp_path, old, new, field, words):
    bad = _edited(tmp_path, "male1.txt", old, new)
    out = tmp_path / "out.toml"
    rc, _, stderr = cli(["inertia", bad, "--body-fat", "8", "--out", out])
    assert rc == 2
    assert field in stderr and words in stderr
    assert not out.exists()


def test_length_over_height_is_rejected(cli, tmp_path):
    out = tmp_path / "out.toml"
    rc, _, stderr = cli(["inertia", YEADON / "male1.txt", "--body-fat", "8", "--height", "0.8", "--out", out])
    assert rc == 2 and "Lj5L" in stderr and "height" in stderr
    assert not out.exists()


def test_bad_skinfolds_are_rejected(cli, tmp_path):
    folds = tmp_path / "s.toml"
    folds.write_text("triceps = 8.0\nsubscapular = 9.0\nsupraspinale = 6.0\nabdominal = -1\n"
                     "thigh = 10.7\ncalf = 5.0\n")
    out = tmp_path / "o.toml"
    rc, _, stderr = cli(["inertia", YEADON / "male1.txt", "--skinfolds", folds, "--out", out])
    assert rc == 2 and "abdominal" in stderr and not out.exists()
    folds.write_text("triceps = 8.0\n")
    rc, _, stderr = cli(["inertia", YEADON / "male1.txt", "--skinfolds", folds, "--out", out])
    assert rc == 2 and "subscapular" in stderr and not out.exists()


def test_implausible_mass_is_rejected(cli, tmp_path):
    out = tmp_path / "o.toml"
    rc, _, stderr = cli(["inertia", YEADON / "male1.txt", "--body-fat", "8", "--mass", "-85", "--out", out])
    assert rc == 2 and "--mass" in stderr and not out.exists()


def test_fragment_is_accepted_by_the_bowler_loader(cli, tmp_path):
    # Integration: the fragment's [segments]/[wobbling] replace the built-in bowler's and the
    # simulator's loader (fastbowl.bowler.validate) accepts the result.
    from fastbowl import bowler

    out = tmp_path / "f.toml"
    assert cli(["inertia", YEADON / "male2.txt", "--mass", "80", "--body-fat", "9", "--out", out])[0] == 0
    frag = tomllib.loads(out.read_text())
    data = tomllib.loads(bowler.builtin_path("felton2014").read_text())
    data.update(segments=frag["segments"], wobbling=frag["wobbling"])
    bowler.validate(data, str(out))
