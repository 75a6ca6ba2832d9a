"""Fixtures for the performance-data tests: the real C3D samples and one synthetic trial."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

HERE = Path(__file__).parent
DATA = HERE.parent / "data" / "c3d"
sys.path.insert(0, str(HERE))  # kinematic_trial

from kinematic_trial import kinematic_result  # noqa: E402


@pytest.fixture(scope="session")
def c3d_dir() -> Path:
    return DATA


@pytest.fixture(scope="session")
def bowler():
    from fastbowl.bowler import load_bowler

    return load_bowler("felton2014")


@pytest.fixture(scope="session")
def kin():
    """The kinematic stand-in result (known angles, forces and release)."""
    return kinematic_result()


@pytest.fixture(scope="session")
def synth_trial(tmp_path_factory, kin) -> Path:
    """A synthetic C3D from the kinematic stand-in: 0.5 mm marker noise, 5 N force noise, seed 7."""
    from fastbowl.performance.synth import write_synthetic_c3d

    path = tmp_path_factory.mktemp("synth") / "trial.c3d"
    write_synthetic_c3d(str(path), kin, noise_mm=0.5, force_noise_n=5.0, seed=7)
    return path


@pytest.fixture(scope="session")
def processed(synth_trial, bowler):
    """The synthetic trial through the whole pipeline (in memory)."""
    from fastbowl.performance.pipeline import process_trial

    return process_trial(str(synth_trial), bowler.data)


def cli(argv: list[str]) -> int:
    """Run ``fastbowl ARGV`` in-process; returns the exit status.

    Uses ``fastbowl.cli.main``. While another engineer's command module listed in
    COMMAND_MODULES is not there yet (the CLI cannot build), it falls back to a parser with only
    this part's commands and the same error handling as ``main``.
    """
    import argparse
    import importlib

    from fastbowl import cli as fcli

    try:
        for name in fcli.COMMAND_MODULES:
            importlib.import_module(f"fastbowl.cli.{name}")
    except ModuleNotFoundError:
        parser = argparse.ArgumentParser(prog="fastbowl")
        sub = parser.add_subparsers(dest="command", required=True)
        for name in ("c3d_info", "process", "fourier", "synth"):
            try:
                importlib.import_module(f"fastbowl.cli.{name}").register(sub)
            except ModuleNotFoundError:
                pass
        args = parser.parse_args(argv)
        try:
            return int(args.func(args) or 0)
        except fcli.InputError as exc:
            print(f"fastbowl: error: {exc}", file=sys.stderr)
            return 2
    return fcli.main(argv)
