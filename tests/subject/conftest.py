"""Shared helpers for the subject-specific parameter tests."""

import argparse
import contextlib
import importlib
import io
from pathlib import Path

import pytest

from fastbowl.errors import InputError

DATA = Path(__file__).resolve().parents[1] / "data"
YEADON = DATA / "yeadon"
SAMPLES = ("male1.txt", "male2.txt", "female1.txt")


def run_cli(argv, modules=("inertia", "fit_strength", "sec_stiffness", "build_bowler")):
    """Run one of this part's commands as ``fastbowl.cli.main`` does (InputError -> exit 2).

    Only this part's command modules are registered, so the test does not depend on commands
    other engineers are still writing. Returns (exit code, stdout, stderr).
    """
    parser = argparse.ArgumentParser(prog="fastbowl")
    sub = parser.add_subparsers(dest="command", required=True)
    for name in modules:
        try:
            importlib.import_module(f"fastbowl.cli.{name}").register(sub)
        except ModuleNotFoundError:
            continue
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        args = parser.parse_args([str(a) for a in argv])
        try:
            rc = int(args.func(args) or 0)
        except InputError as exc:
            err.write(f"fastbowl: error: {exc}\n")
            rc = 2
    return rc, out.getvalue(), err.getvalue()


@pytest.fixture
def cli():
    return run_cli
