"""The OpenSim bridge (docs/opensim.md): the matched delivery exported, loaded in opensim 4.6, its
markers equal to points.csv, and OpenSim's own inverse dynamics (Simbody) agreeing with fastbowl's
joint torques, spring forces and zero root forces -- an independent check of the mechanics.

Skipped when the opensim package is missing (pip install 'fastbowl[opensim]'); with
FASTBOWL_REQUIRE_OPENSIM=1 (set by .ci/run, which installs it) a missing opensim is a failure.
"""

import os
import re
import shutil

import numpy as np
import pytest

try:
    import opensim as osim
except ImportError:  # pragma: no cover - the skip/fail below reports it
    osim = None

from fastbowl.cli import main
from fastbowl.export import check as C
from fastbowl.export import opensim as X
from fastbowl.export.delivery import delivery_from_run
from fastbowl.model import layout as L

pytestmark = pytest.mark.slow

FILES = ("model.osim", "motion.mot", "external_loads.xml", "grf.mot", "setup_id.xml",
         "markers.trc", "setup_ik.xml", "README.md")


@pytest.fixture(scope="module", autouse=True)
def _need_opensim():
    if osim is None:
        reason = "the opensim package is not installed (pip install 'fastbowl[opensim]')"
        if os.environ.get("FASTBOWL_REQUIRE_OPENSIM") == "1":
            pytest.fail(reason + " - FASTBOWL_REQUIRE_OPENSIM=1 requires it")
        pytest.skip(reason)


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    """The matched delivery as `fastbowl simulate` writes it."""
    out = tmp_path_factory.mktemp("export") / "matched"
    assert main(["simulate", "--bowler", "felton2014", "--mode", "torque", "--out", str(out)]) == 0
    return out


@pytest.fixture(scope="module")
def exported(run_dir, tmp_path_factory):
    out = tmp_path_factory.mktemp("export") / "opensim"
    assert main(["export", "opensim", str(run_dir), "--out", str(out)]) == 0
    d = delivery_from_run(run_dir)
    return d, out


@pytest.fixture(scope="module")
def checked(exported):
    d, out = exported
    return C.compare(d, out)


def test_files_and_model_load(exported):
    d, out = exported
    for f in FILES:
        assert (out / f).is_file(), f
    m = osim.Model(str(out / "model.osim"))
    m.initSystem()
    cs = m.getCoordinateSet()
    assert sorted(cs.get(i).getName() for i in range(cs.getSize())) == sorted(X.COORDINATES)
    ms = m.getMarkerSet()
    assert sorted(ms.get(i).getName() for i in range(ms.getSize())) == \
        sorted(n for n, _ in L.PUBLIC_POINTS)
    # mass of the bowler as fastbowl's kernel tables hold it
    total = sum(m.getBodySet().get(i).getMass() for i in range(m.getBodySet().getSize()))
    assert total == pytest.approx(d.model.total_mass, rel=1e-12)
    # every fastbowl joint is a joint of the same name with the coordinate of that name
    for j in L.JOINTS:
        assert m.getJointSet().get(j).get_coordinates(0).getName() == j


def test_markers_from_motion_equal_points(checked):
    assert checked["marker_max_diff_m"] <= 1e-6
    assert checked["com_max_diff_m"] <= 1e-6


def test_inverse_dynamics_agrees(checked):
    """OpenSim's generalised forces: every joint torque (driving torques for the driven joints),
    wobbling spring and grip force within 0.5 % RMS of its peak, root residuals likewise."""
    bad = [r for r in checked["rows"] if not r["ok"]]
    assert not bad, C.format_table(checked)
    kinds = {r["kind"] for r in checked["rows"]}
    assert kinds == {"joint torque", "driving torque", "wobbling spring", "grip spring",
                     "root residual"}
    assert len(checked["rows"]) == L.N_JOINTS + (L.JOINT0 - 3) + 3
    assert checked["passed"]


def test_trc_holds_the_points(exported):
    d, out = exported
    table = osim.TimeSeriesTableVec3(str(out / "markers.trc"))
    labels = list(table.getColumnLabels())
    assert table.getNumRows() == d.time.size
    worst = 0.0
    for k, name in enumerate(labels):
        col = table.getDependentColumnAtIndex(k)
        xy = np.array([[col[i].get(0), col[i].get(1)] for i in range(table.getNumRows())])
        worst = max(worst, float(np.max(np.abs(xy - d.points[name]))))
    assert worst <= 1e-6


def test_id_tool_runs_on_setup(exported, tmp_path):
    """OpenSim's InverseDynamicsTool on setup_id.xml: it loads every file and writes a moment or
    force for every coordinate (its figures, which include its own differentiation of the
    samples, are in docs/opensim.md; the check above is the exact one)."""
    d, out = exported
    work = tmp_path / "tool"
    shutil.copytree(out, work)
    r = C.run_id_tool(d, work)
    names = {re.sub(r"_(moment|force)$", "", c) for c in r["columns"]}
    assert names == set(X.COORDINATES)
    assert all(np.isfinite(r[j]) for j in L.JOINTS)


def test_check_fails_on_a_wrong_model(exported, tmp_path):
    """The check can fail: the trunk+head 10 % heavier in model.osim is caught (its weight in the root residual, its
    inertia in the joint torques; the whole-body COM moves)."""
    d, out = exported
    bad = tmp_path / "bad"
    shutil.copytree(out, bad)
    text = (bad / "model.osim").read_text()
    m = re.search(r'(<Body name="trunk_head">.*?<mass>)([^<]+)(</mass>)', text, re.S)
    text = text[:m.start(2)] + repr(float(m.group(2)) * 1.1) + text[m.end(2):]
    (bad / "model.osim").write_text(text)
    c = C.compare(d, bad)
    assert not c["passed"]
    failed = {r["coordinate"] for r in c["rows"] if not r["ok"]}
    print(sorted(failed))
    assert "toe_y" in failed and c["com_max_diff_m"] > 1e-6, failed


def test_cli_check_angle_mode(tmp_path, capsys):
    """`fastbowl export opensim --bowler B --mode angle --check`: every joint driven."""
    out = tmp_path / "angle"
    rc = main(["export", "opensim", "--bowler", "felton2014", "--mode", "angle", "--out", str(out),
               "--check"])
    text = capsys.readouterr().out
    assert rc == 0, text
    assert "PASSED" in text
    assert text.count("driving torque") == L.N_JOINTS


def test_cli_bad_input(tmp_path, capsys):
    out = tmp_path / "x"
    assert main(["export", "opensim", str(tmp_path / "missing"), "--out", str(out)]) == 2
    assert main(["export", "opensim", "--out", str(out)]) == 2
    empty = tmp_path / "empty"
    empty.mkdir()
    assert main(["export", "opensim", str(empty), "--out", str(out)]) == 2
    assert not out.exists()
    err = capsys.readouterr().err
    assert "no such run folder" in err and "bowler.toml" in err


def test_coupler_splines_follow_the_trunk_functions(exported):
    """The coupler constraints (the GUI's and IK's assembly) give the extra coordinates of
    motion.mot from its trunk angle."""
    d, out = exported
    m = osim.Model(str(out / "model.osim"))
    m.initSystem()
    cols, data, _deg = C.read_mot(out / "motion.mot")
    q3 = np.radians(data[:, cols.index("trunk")])
    cset = m.getConstraintSet()
    assert cset.getSize() == len(X.AUX)
    worst = 0.0
    for k in range(cset.getSize()):
        cc = osim.CoordinateCouplerConstraint.safeDownCast(cset.get(k))
        name = cc.getDependentCoordinateName()
        f = cc.getFunction()
        want = data[:, cols.index(name)]
        if X.AUX[name][2]:
            want = np.radians(want)
        got = np.array([f.calcValue(osim.Vector(1, float(x))) for x in q3])
        worst = max(worst, float(np.max(np.abs(got - want))))
    assert worst <= 1e-6


def test_unreproducible_run_is_refused(run_dir, tmp_path, capsys):
    """A folder whose bowler and options do not give its points.csv back: exit 2, no output."""
    import json

    bad = tmp_path / "run"
    shutil.copytree(run_dir, bad)
    s = json.loads((bad / "summary.json").read_text())
    s["mode"] = "angle"
    s.pop("integrator")
    (bad / "summary.json").write_text(json.dumps(s))
    out = tmp_path / "out"
    assert main(["export", "opensim", str(bad), "--out", str(out)]) == 2
    assert not out.exists()
    assert "not reproduced" in capsys.readouterr().err


def test_missing_opensim_is_a_clear_error(tmp_path, monkeypatch, capsys):
    """Without the opensim package: exit 2, the install line, nothing written."""
    import sys

    monkeypatch.setitem(sys.modules, "opensim", None)   # import opensim -> ImportError
    out = tmp_path / "x"
    assert main(["export", "opensim", "--bowler", "felton2014", "--out", str(out)]) == 2
    assert "pip install 'fastbowl[opensim]'" in capsys.readouterr().err
    assert not out.exists()


def test_ik_on_the_markers_recovers_the_coordinates(exported, tmp_path):
    """OpenSim's InverseKinematicsTool (setup_ik.xml, first 10 frames) on markers.trc gives back
    motion.mot's coordinates: every one but the wobbling masses' (no markers on them)."""
    import contextlib

    d, out = exported
    work = tmp_path / "ik"
    shutil.copytree(out, work)
    with contextlib.chdir(work):
        ik = osim.InverseKinematicsTool("setup_ik.xml")
        ik.setEndTime(float(d.time[9]))
        ik.run()
    cols, want, _ = C.read_mot(work / "motion.mot")
    icols, got, _ = C.read_mot(work / "ik.mot")
    assert got.shape[0] == 10
    wob = set(L.COORDS[3:L.CI["ball_along"]])
    worst = {c: float(np.max(np.abs(got[:, icols.index(c)] - want[:10, cols.index(c)])))
             for c in X.COORDINATES if c not in wob}
    rot = {c: v for c, v in worst.items() if c in X.ROTATIONAL}
    lin = {c: v for c, v in worst.items() if c not in X.ROTATIONAL}
    assert max(rot.values()) <= 1e-3, rot          # degrees
    assert max(lin.values()) <= 1e-5, lin          # m


def test_folder_with_a_bowler_toml(exported, tmp_path):
    """A match / optimise / determine folder (bowler.toml, no time series): its bowler simulated
    in torque mode; here the built-in bowler's own file, so the export is the matched one."""
    from fastbowl.bowler import builtin_path

    d, out = exported
    opt = tmp_path / "opt"
    opt.mkdir()
    shutil.copy(builtin_path("felton2014"), opt / "bowler.toml")
    (opt / "study.json").write_text("{}")
    res = tmp_path / "opt-osim"
    assert main(["export", "opensim", str(opt), "--out", str(res)]) == 0
    assert (res / "motion.mot").read_text().split("\n", 1)[1] == \
        (out / "motion.mot").read_text().split("\n", 1)[1]


_BOTH = r"""
import sys
from pathlib import Path
sys.path.insert(0, {perf!r})
from kinematic_trial import kinematic_result
from fastbowl.cli import main
from fastbowl.performance.synth import write_synthetic_c3d
out = Path({out!r})

def c3d(tag):
    write_synthetic_c3d(str(out / f"{{tag}}.c3d"), kinematic_result(), noise_mm=0.5,
                        force_noise_n=5.0, seed=7)
    assert main(["process", str(out / f"{{tag}}.c3d"), "--bowler", "felton2014",
                 "--out", str(out / f"perf{{tag}}")]) == 0

if {c3d_first!r}:
    c3d("a")
assert main(["export", "opensim", "--bowler", "felton2014", "--out", str(out / "osim")]) == 0
c3d("b")
print("both ok")
"""


@pytest.mark.parametrize("c3d_first", [True, False], ids=["c3d-first", "export-first"])
def test_opensim_and_ezc3d_in_one_process(tmp_path, c3d_first):
    """opensim and ezc3d both wrap std::vector<std::string> with SWIG; the wrapper a process uses
    first takes the shared type entry. The export must not pass one (it hands opensim Python
    lists), so C3D writing and processing work before and after an export in one interpreter
    (a fresh one each, since the order is the point)."""
    import subprocess
    import sys
    from pathlib import Path

    perf = str(Path(__file__).resolve().parents[1] / "performance")
    code = _BOTH.format(perf=perf, out=str(tmp_path), c3d_first=c3d_first)
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0 and "both ok" in r.stdout, r.stderr[-3000:]
