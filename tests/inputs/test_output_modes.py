"""Outputs get the user's permissions: under umask 022 every file a command writes is -rw-r--r--
and every folder drwxr-xr-x (a temporary file or folder renamed into place would otherwise keep
mkstemp's 0600 / mkdtemp's 0700), for each command that writes; the atomic replacement stays.

Each command runs on the smallest input that reaches its writer (one or two evaluations); the
output check walks every file and folder written."""

from __future__ import annotations

import contextlib
import io
import os
import re
import stat
import time
from pathlib import Path

import pytest

from fastbowl.cli import main
from fastbowl.io import atomic_output_dir, atomic_write_text, mkstemp_beside, umask

SRC = Path(__file__).resolve().parents[2] / "src" / "fastbowl"


@contextlib.contextmanager
def user_umask(mask: int):
    old = os.umask(mask)
    try:
        yield
    finally:
        os.umask(old)


def modes(path: Path) -> dict[str, str]:
    """Every path under ``path`` (itself included) -> its permission bits, as ls shows them."""
    items = [path] + (sorted(path.rglob("*")) if path.is_dir() else [])
    return {str(p.relative_to(path.parent)): stat.filemode(p.stat().st_mode) for p in items}


def check(path: Path, mask: int = 0o022):
    assert path.exists(), path
    bad = {}
    for name, mode in modes(path).items():
        p = path.parent / name
        want = (0o777 if p.is_dir() else 0o666) & ~mask
        if stat.S_IMODE(p.stat().st_mode) != want:
            bad[name] = mode
    assert not bad, f"not the umask's modes: {bad}"


# (command, argv with {good} and {out}, the output path relative to {out})
COMMANDS = [
    ("simulate", ["simulate", "--bowler", "felton2014", "--mode", "angle", "--out", "{out}/run"], "run"),
    ("synth", ["synth", "--bowler", "felton2014", "--mode", "angle", "--out", "{out}/t.c3d"], "t.c3d"),
    ("process", ["process", "{out}/t.c3d", "--bowler", "felton2014", "--out", "{out}/perf"], "perf"),
    ("fourier", ["fourier", "{out}/perf", "--out", "{out}/trunk.toml"], "trunk.toml"),
    ("inertia", ["inertia", "{good}/measurements.txt", "--body-fat", "10", "--out", "{out}/inertia.toml"],
     "inertia.toml"),
    ("fit-strength", ["fit-strength", "{good}/dynamometer.csv", "--action", "knee_extension",
                      "--evaluations", "200", "--plot", "--out", "{out}/fit.json"], "fit.json"),
    ("sec-stiffness", ["sec-stiffness", "--height", "1.85", "--thesis-t-iso", "--out", "{out}/sec.json"],
     "sec.json"),
    ("build-bowler", ["build-bowler", "--out", "{out}/b.toml"], "b.toml"),
    ("match", ["match", "--bowler", "felton2014", "--targets", "{good}/targets.toml", "--evaluations", "2",
               "--checkpoint", "{out}/m.sqlite", "--out", "{out}/matched"], "matched"),
    ("history", ["history", "{out}/m.sqlite", "--json", "{out}/h.json", "--plot", "{out}/h.png"], "h.json"),
    ("determine", ["determine", "--bowler", "felton2014", "--trials", "{out}/perf", "--evaluations", "2",
                   "--out", "{out}/det"], "det"),
    ("optimise", ["optimise", "technique", "--bowler", "felton2014", "--evaluations", "2",
                  "--out", "{out}/opt"], "opt"),
    ("study", ["study", "initial-conditions", "--bowler", "felton2014", "--samples", "1",
               "--out", "{out}/q"], "q"),
    ("report", ["report", "{good}/out/match", "--out", "{out}/report.html"], "report.html"),
]


@pytest.fixture(scope="module")
def written(good, tmp_path_factory):
    """Every command of COMMANDS run once under umask 022, in order (history reads match's run)."""
    out = tmp_path_factory.mktemp("written")
    status = {}
    with user_umask(0o022):
        for name, argv, _ in COMMANDS:
            err = io.StringIO()
            t0 = time.perf_counter()
            with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(err):
                status[name] = (main([a.format(good=good, out=out) for a in argv]), err.getvalue())
            print(f"{name}: {time.perf_counter() - t0:.1f} s")
    return out, status


@pytest.mark.parametrize("name,argv,rel", COMMANDS, ids=[c[0] for c in COMMANDS])
def test_output_has_the_umask_mode(written, name, argv, rel):
    out, status = written
    code, err = status[name]
    assert code in (0, 3), f"{name}: exit {code}\n{err}"   # 3: a run that diverged still writes
    check(out / rel)
    if name == "fit-strength":
        check(out / "fit.png")


def test_helpers_follow_umask_027_and_replace_atomically(tmp_path):
    with user_umask(0o027):
        assert umask() == 0o027
        with atomic_output_dir(tmp_path / "d") as d:
            (d / "a.txt").write_text("1")
        atomic_write_text(tmp_path / "f.txt", "one")
        atomic_write_text(tmp_path / "f.txt", "two")    # replaced, mode still the umask's
        fd, tmp = mkstemp_beside(tmp_path / "g.bin")
        os.close(fd)
        with atomic_output_dir(tmp_path / "d") as d:     # an existing folder replaced whole
            (d / "b.txt").write_text("2")
    check(tmp_path / "d", 0o027)
    check(tmp_path / "f.txt", 0o027)
    check(Path(tmp), 0o027)
    assert (tmp_path / "f.txt").read_text() == "two"
    assert sorted(p.name for p in (tmp_path / "d").iterdir()) == ["b.txt"]
    assert not [p for p in tmp_path.iterdir() if p.name.startswith((".d.", ".f.txt."))]


def test_no_writer_renames_a_private_temporary_into_place():
    """Every temporary file or folder that becomes an output comes from fastbowl.io (which gives
    it the umask's mode): no other module calls mkstemp or mkdtemp."""
    offenders = [str(p.relative_to(SRC)) for p in SRC.rglob("*.py") if p.name != "io.py"
                 and re.search(r"\bmk[sd]temp\(", p.read_text())]
    assert not offenders, offenders


PROVENANCE_KEYS = {"fastbowl_version", "command", "inputs", "seed", "date_utc", "platform", "versions"}


@pytest.mark.parametrize("rel,role", [("run/summary.json", "bowler"), ("perf/performance.json", "c3d"),
                                      ("matched/match.json", "targets"), ("det/determine.json", "trials"),
                                      ("opt/study.json", "bowler"), ("q/study.json", "bowler")])
def test_every_output_json_carries_provenance(written, good, rel, role):
    """provenance = {fastbowl version, command line, SHA-256 of every input file, seed, UTC date,
    platform, numpy/scipy/numba/llvmlite versions} (fastbowl.provenance)."""
    import hashlib
    import json

    out, _ = written
    p = json.loads((out / rel).read_text())["provenance"]
    assert set(p) == PROVENANCE_KEYS
    assert set(p["versions"]) == {"numpy", "scipy", "numba", "llvmlite"} and all(p["versions"].values())
    assert p["command"].startswith("fastbowl ") or p["command"] == "fastbowl"
    assert re.fullmatch(r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d\+00:00", p["date_utc"])
    files = p["inputs"][role]
    assert files and all(re.fullmatch(r"[0-9a-f]{64}", f["sha256"]) for f in files)
    for f in files:   # the recorded hash is the file's
        assert hashlib.sha256(Path(f["path"]).read_bytes()).hexdigest() == f["sha256"]
    if role == "trials":   # a performance folder: every file in it
        assert {Path(f["path"]).name for f in files} == {q.name for q in (out / "perf").iterdir()}
    if rel.startswith(("matched", "det", "opt", "q")):
        assert isinstance(p["seed"], int)
