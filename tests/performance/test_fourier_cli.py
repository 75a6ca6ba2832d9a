"""``fastbowl fourier`` across three processed synthetic trials whose pelvis/shoulder orientations
and variable lengths are known Fourier series of the trunk angle (kinematic_trial.TRUE_FUNCTIONS).
Physical verification: the fitted functions reproduce the known ones over the data's range,
and the output is a valid bowler-file fragment."""

from __future__ import annotations

import copy
import tomllib

import numpy as np

from kinematic_trial import kinematic_result
from perf_cli import cli
from fastbowl.bowler import validate
from fastbowl.performance.fourier import FourierFit
from fastbowl.performance.synth import write_synthetic_c3d
from kinematic_trial import true_function


def test_fourier_across_trials(tmp_path, bowler, capsys):
    dirs = []
    for i, rate in enumerate((-250.0, -320.0, -390.0)):  # three trunk rotation speeds
        f = tmp_path / f"t{i}.c3d"
        write_synthetic_c3d(str(f), kinematic_result(trunk_rate_deg=rate), noise_mm=0.5,
                            force_noise_n=5.0, seed=10 + i)
        d = tmp_path / f"p{i}"
        assert cli(["process", str(f), "--bowler", "felton2014", "--out", str(d)]) == 0
        dirs.append(str(d))
    out = tmp_path / "tf.toml"
    assert cli(["fourier", *dirs, "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "pelvis_orientation" in printed and "R2 %" in printed
    doc = tomllib.loads(out.read_text())["trunk_functions"]
    q3 = np.radians(np.linspace(45.0, 93.0, 50))  # inside the trials' trunk range
    for name, tab in doc.items():
        fit = FourierFit(a0=tab["a0"], a=tab["a"], b=tab["b"], omega=tab["omega"], rmse=tab["rmse"],
                         r2=tab["r2"], n_samples=tab["n_samples"])
        err = np.max(np.abs(fit(q3) - true_function(name, q3)))
        tol = np.radians(0.5) if name.endswith("orientation") else 0.002
        assert err < tol, (name, err)
        assert tab["r2"] > 0.99 and tab["n_samples"] > 60 and tab["trials"] == dirs
    data = copy.deepcopy(bowler.data)
    data["trunk_functions"] = doc
    validate(data, str(out))  # a valid bowler-file fragment


def test_fourier_refuses_a_folder_that_is_not_one(tmp_path, capsys):
    assert cli(["fourier", str(tmp_path), "--out", str(tmp_path / "x.toml")]) == 2
    assert "not a performance folder" in capsys.readouterr().err
    assert not (tmp_path / "x.toml").exists()
