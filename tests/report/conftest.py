"""Shared fixtures: one real torque-driven run of the built-in bowler written as a
``fastbowl simulate --plot`` folder (less the GIF, which the report does not use), and the
hand-written determine/match/optimise folders in fixtures/ (the keys their issues document)."""

import shutil
from pathlib import Path

import pytest

FIXTURES = Path(__file__).parent / "fixtures"


@pytest.fixture(scope="session")
def torque_run(tmp_path_factory):
    """A simulate folder of the built-in bowler, torque mode (one simulation per session)."""
    from fastbowl.report import figures
    from fastbowl.simulate import simulate
    from fastbowl.simulate.output import write_run

    folder = tmp_path_factory.mktemp("runs") / "torque"
    folder.mkdir()
    result = simulate("felton2014", "torque")
    write_run(result, folder)
    figures.activations(result, folder / "activations.png")
    return folder


@pytest.fixture()
def copy_of(tmp_path):
    """Copy a folder into tmp_path under a new name (to damage or vary it)."""
    def copy(src: Path, name: str) -> Path:
        dst = tmp_path / name
        shutil.copytree(src, dst)
        return dst
    return copy


@pytest.fixture(scope="session")
def fixture_folders():
    return {name: FIXTURES / name for name in ("determine", "match", "technique", "runup")}


@pytest.fixture(scope="session")
def full_report(tmp_path_factory, torque_run, fixture_folders):
    """`fastbowl report` of the real run and every fixture folder (rendered once per session)."""
    from fastbowl.cli import main

    out = tmp_path_factory.mktemp("report") / "report.html"
    assert main(["report", str(torque_run), *map(str, fixture_folders.values()), "--out", str(out)]) == 0
    return out
