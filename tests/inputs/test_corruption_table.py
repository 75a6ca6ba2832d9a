"""The corruption table: every kind of file a command reads, damaged in several ways, given to
every command that reads it. Each must stop with exit status 2, a message naming the damaged
file, no traceback, and nothing written (no output, no temporary file left beside it).

Each kind lists: the file (relative to the ``good`` fixture's folder), the damages (a function of
the file's bytes, or of a copy of a folder), and the commands that read it (argv with ``{f}`` for
the damaged file or folder, ``{out}`` for the output). The commands stop at their input checks,
before any simulation, so the table runs in seconds.
"""

from __future__ import annotations

import contextlib
import io
import re
import shutil

import pytest

from fastbowl.cli import main


# ---- damages of a file's bytes ------------------------------------------------------------------

def truncated(b: bytes) -> bytes:
    """Cut just after the first comma past the half-way point (so that a CSV row is cut short:
    a cut exactly at a line end would leave a valid, shorter table); no comma: at the half."""
    comma = b.find(b",", len(b) // 2)
    return b[: comma + 1] if comma >= 0 else b[: len(b) // 2]


def binary(b: bytes) -> bytes:
    return bytes(range(256)) * 8


def empty(b: bytes) -> bytes:
    return b""


def latin1(b: bytes) -> bytes:
    """One non-UTF-8 byte (0xe9, 'é' in Latin-1) on the second line."""
    i = b.index(b"\n") + 1
    return b[:i] + b"\xe9" + b[i:]


def subst(pattern: str, repl: str, count: int = 1):
    """Replace the first ``count`` matches of the regular expression ``pattern``."""
    def f(b: bytes) -> bytes:
        t, n = re.subn(pattern, repl, b.decode(), count=count, flags=re.M)
        assert n, f"damage pattern {pattern!r} not found"
        return t.encode()
    f.__name__ = f"subst({pattern!r}, {repl!r})"
    return f


def csv_cell(row: int, col: int, value: str):
    """Set one cell of a CSV (row 0 = the header)."""
    def f(b: bytes) -> bytes:
        lines = b.decode().splitlines()
        cells = lines[row].split(",")
        cells[col] = value
        lines[row] = ",".join(cells)
        return ("\n".join(lines) + "\n").encode()
    f.__name__ = f"csv_cell({row}, {col}, {value!r})"
    return f


def csv_drop_column(name: str):
    def f(b: bytes) -> bytes:
        lines = b.decode().splitlines()
        i = [h.strip() for h in lines[0].split(",")].index(name)
        return ("\n".join(",".join(c for j, c in enumerate(ln.split(",")) if j != i)
                          for ln in lines) + "\n").encode()
    f.__name__ = f"csv_drop_column({name!r})"
    return f


def csv_swap_rows(a: int, b_: int):
    def f(b: bytes) -> bytes:
        lines = b.decode().splitlines()
        lines[a], lines[b_] = lines[b_], lines[a]
        return ("\n".join(lines) + "\n").encode()
    f.__name__ = f"csv_swap_rows({a}, {b_})"
    return f


TEXT = [truncated, binary, empty, latin1]

# ---- the kinds, their damages and their readers -------------------------------------------------

BOWLER_DAMAGES = TEXT + [
    subst(r"^mass = [0-9.]+", "mass = nan"),                      # non-finite
    subst(r"^mass = [0-9.]+", 'mass = "heavy"'),                  # wrong type
    subst(r"^mass = [0-9.]+", "mass = -1.0"),                     # out of range
    subst(r"^length = [0-9.]+", "length = 0.0"),                  # out of range
    subst(r"^mass = [0-9.]+\n", ""),                              # missing key
]
TARGETS_DAMAGES = TEXT + [
    subst(r"value = 35\.3", "value = nan"),
    subst(r"value = 35\.3", 'value = "fast"'),
    subst(r"value = 35\.3", "value = -35.3"),
    subst(r"value = \[2\.99, 0\.50\]", "value = [2.99]"),
]
PERF_JSON_DAMAGES = TEXT + [
    subst(r'"contact_time_s": [0-9.e-]+', '"contact_time_s": NaN'),
    subst(r'"contact_time_s": [0-9.e-]+', '"contact_time_s": 1e999'),
    subst(r'"contact_time_s": [0-9.e-]+', '"contact_time_s": "soon"'),
    subst(r'"contact_time_s": [0-9.e-]+', '"contact_time_s": -0.1'),
    subst(r'"contact_time_s": [0-9.e-]+,\n', ""),
    subst(r'"trunk_angle": [0-9.e-]+', '"trunk_angle": null'),
]
PERF_CSV_DAMAGES = TEXT + [
    csv_cell(3, 1, "nan"),
    csv_cell(3, 1, "inf"),
    csv_cell(3, 1, "abc"),
    csv_cell(3, 1, "1,2"),           # one cell too many on a row
    csv_swap_rows(3, 4),              # time not increasing
    csv_drop_column("trunk"),
]
GRF_DAMAGES = TEXT + [csv_cell(5, 2, "nan"), csv_drop_column("fy"), csv_swap_rows(2, 3)]
MEASUREMENT_DAMAGES = [truncated, binary, empty, latin1,
                       subst(r"^(\w+)\s*[:=]\s*[0-9.]+", r"\1 : nan"),
                       subst(r"^(\w+)\s*[:=]\s*[0-9.]+", r"\1 : -0.3"),
                       subst(r"^(\w+)\s*[:=]\s*[0-9.]+", r"\1 : tall")]
DYN_DAMAGES = [truncated, binary, empty, latin1, csv_cell(3, 2, "inf"), csv_cell(3, 0, "abc"),
               csv_drop_column("torque_Nm"), csv_cell(3, 2, "99999")]
TORQUES_DAMAGES = TEXT + [csv_cell(1, 1, "nan"), csv_cell(2, 1, "x"), csv_cell(0, 1, "nose"),
                          csv_swap_rows(1, 2), csv_cell(1, 0, "0.0,1")]
ACT_DAMAGES = TEXT + [subst(r"a0 = 0\.3", "a0 = nan"), subst(r"a0 = 0\.3", 'a0 = "on"'),
                      subst(r"a0 = 0\.3", "a0 = 7.0"), subst(r"a0 = 0\.3\n", "")]
BOUNDS_DAMAGES = TEXT + [subst(r"\[0\.2, 0\.5\]", "[nan, 0.5]"), subst(r"\[0\.2, 0\.5\]", '"wide"'),
                         subst(r"\[0\.2, 0\.5\]", "[0.5, 0.2]")]
MARKERS_DAMAGES = TEXT + [subst(r'\["LTOE"\]', "3"), subst(r"front_toe", "front_nose")]
C3D_DAMAGES = [truncated, binary, empty]
REPORT_JSON_DAMAGES = [truncated, binary, empty, latin1]

# argv templates of the commands that read each kind
BOWLER_READERS = [
    ["simulate", "--bowler", "{f}", "--out", "{out}"],
    ["process", "{good}/trial.c3d", "--bowler", "{f}", "--out", "{out}"],
    ["match", "--bowler", "{f}", "--targets", "{good}/targets.toml", "--out", "{out}"],
    ["determine", "--bowler", "{f}", "--trials", "{good}/perf", "--out", "{out}"],
    ["optimise", "technique", "--bowler", "{f}", "--out", "{out}"],
    ["study", "initial-conditions", "--bowler", "{f}", "--out", "{out}"],
    ["synth", "--bowler", "{f}", "--out", "{out}"],
    ["build-bowler", "--base", "{f}", "--out", "{out}"],
]
PERF_READERS = [
    ["simulate", "--mode", "angle", "--performance", "{f}", "--out", "{out}"],
    ["match", "--bowler", "felton2014", "--performance", "{f}", "--out", "{out}"],
    ["determine", "--bowler", "felton2014", "--trials", "{f}", "--out", "{out}"],
    ["fourier", "{f}", "--out", "{out}"],
]

#: (kind, file inside the good folder, the file damaged (inside a copied folder for folders),
#:  damages, readers)
TABLE = [
    ("bowler TOML", "bowler.toml", None, BOWLER_DAMAGES, BOWLER_READERS),
    ("targets TOML", "targets.toml", None, TARGETS_DAMAGES,
     [["match", "--bowler", "felton2014", "--targets", "{f}", "--out", "{out}"]]),
    ("performance.json", "perf", "performance.json", PERF_JSON_DAMAGES, PERF_READERS),
    ("performance angles.csv", "perf", "angles.csv", PERF_CSV_DAMAGES, PERF_READERS),
    ("performance grf.csv", "perf", "grf.csv", GRF_DAMAGES, PERF_READERS),
    ("performance markers.csv", "perf", "markers.csv", [truncated, latin1, csv_cell(4, 3, "nan")],
     PERF_READERS[:1]),
    ("measurement file", "measurements.txt", None, MEASUREMENT_DAMAGES,
     [["inertia", "{f}", "--body-fat", "10", "--out", "{out}"]]),
    ("dynamometer CSV", "dynamometer.csv", None, DYN_DAMAGES,
     [["fit-strength", "{f}", "--action", "front_knee_extension", "--out", "{out}"]]),
    ("torques CSV", "torques.csv", None, TORQUES_DAMAGES,
     [["simulate", "--mode", "torque", "--torques", "{f}", "--out", "{out}"]]),
    ("activations TOML", "activations.toml", None, ACT_DAMAGES,
     [["simulate", "--mode", "torque", "--activations", "{f}", "--out", "{out}"]]),
    ("bounds TOML", "bounds.toml", None, BOUNDS_DAMAGES,
     [["match", "--bowler", "felton2014", "--targets", "{good}/targets.toml", "--bounds", "{f}",
       "--out", "{out}"]]),
    ("marker map TOML", "markers.toml", None, MARKERS_DAMAGES,
     [["process", "{good}/trial.c3d", "--bowler", "felton2014", "--markers", "{f}", "--out", "{out}"]]),
    ("C3D", "trial.c3d", None, C3D_DAMAGES,
     [["process", "{f}", "--bowler", "felton2014", "--out", "{out}"], ["c3d-info", "{f}"]]),
    ("summary.json", "out/run", "summary.json", REPORT_JSON_DAMAGES, [["report", "{f}", "--out", "{out}"]]),
    ("run grf.csv", "out/run", "grf.csv", [truncated, latin1, csv_cell(3, 1, "nan"), csv_swap_rows(2, 3)],
     [["report", "{f}", "--out", "{out}"]]),
    ("determine.json", "out/determine", "determine.json", REPORT_JSON_DAMAGES,
     [["report", "{f}", "--out", "{out}"]]),
    ("match.json", "out/match", "match.json", REPORT_JSON_DAMAGES, [["report", "{f}", "--out", "{out}"]]),
    ("study.json", "out/technique", "study.json", REPORT_JSON_DAMAGES,
     [["report", "{f}", "--out", "{out}"],
      ["optimise", "strength", "--bowler", "felton2014", "--from", "{f}", "--out", "{out}"]]),
]

def _cases():
    """Every damage of a kind through its first reader; every other reader of the kind through
    two of them (a non-UTF-8 byte and the kind's first damage of content), which reach the
    same shared check (fastbowl.schema) by that reader's own path."""
    for kind, rel, inner, damages, readers in TABLE:
        content = [d for d in damages if d not in (truncated, binary, empty, latin1)]
        few = [d for d in (latin1, content[0] if content else truncated) if d in damages]
        for i, argv in enumerate(readers):
            for damage in damages if i == 0 else few:
                name = argv[0] + ("-" + argv[1] if argv[0] in ("optimise", "study") else "")
                yield pytest.param(kind, rel, inner, damage, argv,
                                   id=f"{kind}-{damage.__name__}-{name}")


CASES = list(_cases())


@pytest.mark.parametrize("kind,rel,inner,damage,argv", CASES)
def test_damaged_input_is_refused(good, tmp_path, kind, rel, inner, damage, argv):
    src = good / rel
    work = tmp_path / "in"
    work.mkdir()
    if src.is_dir():
        target = work / src.name
        shutil.copytree(src, target)
        damaged = target / inner
    else:
        target = damaged = work / src.name
        shutil.copy(src, target)
    damaged.write_bytes(damage(damaged.read_bytes()))
    out = tmp_path / "outdir" / ("out.toml" if argv[0] in ("inertia", "fourier", "build-bowler")
                                 else "out.json" if argv[0] == "fit-strength"
                                 else "out.c3d" if argv[0] == "synth"
                                 else "report.html" if argv[0] == "report" else "out")
    out.parent.mkdir()
    args = [a.format(f=target, out=out, good=good) for a in argv]
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        try:
            status = main(args)
        except SystemExit as exc:   # argparse
            status = exc.code
    msg = err.getvalue()
    assert status == 2, f"{kind} / {damage.__name__} / {' '.join(args)}: exit {status}\n{msg}"
    assert "Traceback" not in msg, msg
    assert str(damaged) in msg, f"the message does not name {damaged}:\n{msg}"
    assert list(out.parent.iterdir()) == [], f"written: {list(out.parent.iterdir())}"


def test_the_undamaged_inputs_pass_the_checks(good):
    """The control: each reader of the table accepts the undamaged file (so each refusal above
    is the damage's)."""
    from fastbowl.bowler import load_bowler
    from fastbowl.cli.match import _read_bounds
    from fastbowl.cli.simulate import _read_activations, _read_torques
    from fastbowl.performance.c3d_read import read_c3d
    from fastbowl.performance.labelmap import load_map
    from fastbowl.report.folders import read_folder as read_output
    from fastbowl.scoring import read_recording, read_targets
    from fastbowl.subject.dynamometer import read_dynamometer_csv

    load_bowler(good / "bowler.toml")
    read_targets(good / "targets.toml")
    read_recording(good / "perf")
    read_c3d(str(good / "trial.c3d"))
    read_dynamometer_csv(good / "dynamometer.csv")
    assert _read_torques(str(good / "torques.csv")).shape == (3, 14)
    assert "front_knee_extension" in _read_activations(str(good / "activations.toml"))
    assert _read_bounds(str(good / "bounds.toml"))
    load_map(str(good / "markers.toml"))
    for kind in ("run", "determine", "match", "technique"):
        read_output(good / "out" / kind)
    with contextlib.redirect_stdout(io.StringIO()):
        assert main(["fourier", str(good / "perf"), "--out", str(good / "scratch" / "trunk.toml")]) == 0
        assert main(["inertia", str(good / "measurements.txt"), "--body-fat", "10",
                     "--out", str(good / "scratch" / "inertia.toml")]) == 0


def test_every_number_of_the_bowler_file_is_checked():
    """Each of the built-in bowler file's ~2,000 numbers, replaced by NaN and by a string, is
    refused with an InputError naming its key (no number is read unchecked)."""
    import math
    import tomllib

    from fastbowl.bowler import builtin_path, validate
    from fastbowl.errors import InputError

    data = tomllib.loads(builtin_path("felton2014").read_text())
    leaves = []

    def walk(d, path):
        items = d.items() if isinstance(d, dict) else enumerate(d) if isinstance(d, list) else ()
        for k, v in items:
            if isinstance(v, (dict, list)):
                walk(v, path + [k])
            elif isinstance(v, (int, float)) and not isinstance(v, bool):
                leaves.append((d, k, ".".join(map(str, path + [k]))))

    walk(data, [])
    assert len(leaves) > 1500
    unchecked = []
    for parent, key, name in leaves:
        old = parent[key]
        for bad in (math.nan, "x"):
            parent[key] = bad
            try:
                validate(data, "b.toml")
                unchecked.append(f"{name} = {bad!r}")
            except InputError as exc:
                assert exc.source == "b.toml" and exc.field, exc
        parent[key] = old
    validate(data, "b.toml")
    assert not unchecked, unchecked
