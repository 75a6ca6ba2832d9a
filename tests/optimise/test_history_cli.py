"""``fastbowl history RUN.sqlite``: table of the best score over time, PNG plot, best parameters."""

from __future__ import annotations

import argparse
import json

import numpy as np
import pytest

from fastbowl.cli import history
from fastbowl.errors import InputError
from fastbowl.optimise import minimize

# Short SA runs on purpose: the "too few temperature stages" warning is expected here.
pytestmark = pytest.mark.filterwarnings("ignore:max_evaluations=.*temperature stages:RuntimeWarning")


def _parser():
    parser = argparse.ArgumentParser(prog="fastbowl")
    history.register(parser.add_subparsers(dest="command"))
    return parser


def _run(argv):
    args = _parser().parse_args(argv)
    return args.func(args)


def test_history_summarises_a_run(tmp_path, capsys):
    run = tmp_path / "fit.sqlite"

    def scored(x):
        return float(np.sum((x - 0.25) ** 2)), {"rms": float(abs(x[0])), "unused": float("inf")}

    r = minimize(scored, [(-1, 1)] * 3, method="ga", seed=0, max_evaluations=500, workers=1, population=20,
                 checkpoint=run)
    assert _run(["history", str(run), "--rows", "5"]) == 0
    out = capsys.readouterr().out
    table = [line.split() for line in out.splitlines() if line[:1] == " " and line.split()[0].isdigit()]
    assert len(table) == 5 and int(table[-1][0]) == r.nit and float(table[-1][3]) == pytest.approx(r.fun)
    best = json.loads((tmp_path / "fit-best.json").read_text())
    assert best["x"] == r.x.tolist() and best["fun"] == r.fun and best["nfev"] == 500
    assert best["components"] == {"rms": r.components["rms"], "unused": None} and best["method"] == "ga"
    png = (tmp_path / "fit-history.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    assert not (tmp_path / "fit.sqlite-wal").exists()  # the run file is one self-contained file


def test_history_options_and_bad_input(tmp_path):
    run = tmp_path / "r.sqlite"
    minimize(lambda x: float(x[0] ** 2), [(-1, 1)], method="sa", seed=0, max_evaluations=200, workers=1, n_t=2,
             checkpoint=run)
    out_json = tmp_path / "sub" / "best.json"
    assert _run(["history", str(run), "--no-plot", "--json", str(out_json), "--rows", "0"]) == 0
    assert json.loads(out_json.read_text())["nfev"] == 200
    assert not (tmp_path / "r-history.png").exists()
    with pytest.raises(InputError, match="not found"):
        _run(["history", str(tmp_path / "missing.sqlite")])
    (tmp_path / "junk.sqlite").write_text("junk" * 400)
    with pytest.raises(InputError, match="not a readable"):
        _run(["history", str(tmp_path / "junk.sqlite")])


def test_history_help(capsys):
    with pytest.raises(SystemExit) as exc:
        _parser().parse_args(["history", "--help"])
    assert exc.value.code == 0 and "RUN.sqlite" in capsys.readouterr().out


def test_through_the_fastbowl_command(tmp_path, capsys):
    """The registered command: ``fastbowl history``; bad input exits 2 with a one-line error."""
    from fastbowl.cli import main

    run = tmp_path / "r.sqlite"
    minimize(lambda x: float(x[0] ** 2), [(-1, 1)], method="ga", seed=0, max_evaluations=60, workers=1,
             population=10, checkpoint=run)
    assert main(["history", str(run), "--no-plot"]) == 0
    assert '"nfev": 60' in capsys.readouterr().out
    assert main(["history", str(tmp_path / "missing.sqlite")]) == 2
    assert "fastbowl: error:" in capsys.readouterr().err
