"""fastbowl.provenance: what every output JSON records about how it was made."""

from __future__ import annotations

import hashlib
import subprocess
import sys

from fastbowl.bowler import builtin_path
from fastbowl.provenance import LIBRARIES, inputs, provenance, version_text, without_volatile


def test_inputs_hash_files_folders_and_builtin_names(tmp_path):
    (tmp_path / "perf").mkdir()
    (tmp_path / "perf" / "b.csv").write_text("time\n0\n")
    (tmp_path / "perf" / "a.json").write_text("{}")
    (tmp_path / "t.toml").write_bytes(b"x = 1\n")
    got = inputs({"bowler": "felton2014", "trials": [tmp_path / "perf"], "targets": tmp_path / "t.toml",
                  "bounds": None})
    assert set(got) == {"bowler", "trials", "targets"}
    assert got["bowler"] == [{"path": str(builtin_path("felton2014")),
                              "sha256": hashlib.sha256(builtin_path("felton2014").read_bytes()).hexdigest()}]
    assert [e["path"].rsplit("/", 1)[1] for e in got["trials"]] == ["a.json", "b.csv"]   # sorted
    assert got["targets"][0]["sha256"] == hashlib.sha256(b"x = 1\n").hexdigest()


def test_two_runs_differ_only_in_the_volatile_keys():
    a = {"x": 1, "provenance": provenance({"bowler": "felton2014"}, seed=3, argv=["match", "--out", "a"])}
    b = {"x": 1, "provenance": provenance({"bowler": "felton2014"}, seed=3, argv=["match", "--out", "b"])}
    assert a != b and without_volatile(a) == without_volatile(b)
    assert a["provenance"]["command"] == "fastbowl match --out a" and a["provenance"]["seed"] == 3


def test_version_prints_every_library():
    out = subprocess.run([sys.executable, "-m", "fastbowl.cli", "--version"], capture_output=True,
                         text=True, check=True).stdout
    assert out.startswith("fastbowl ") and all(f" {lib} " in out + " " for lib in LIBRARIES)
    assert out.strip() == version_text()
