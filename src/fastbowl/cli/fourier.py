"""``fastbowl fourier TRIAL_DIR... --out FILE``: trunk-angle functions (bowler-file TOML) from
processed trials: third-order Fourier series of the pelvis and shoulder orientations and the
variable lengths against the trunk angle, with RMSE and R² (thesis 5.6.2-5.6.3, Tables 5.1/5.2)."""

from __future__ import annotations

import argparse


def register(subparsers) -> None:
    p = subparsers.add_parser("fourier", help="fit trunk-angle functions across processed trials",
                              description=__doc__)
    p.add_argument("trials", nargs="+", help="performance folders written by `fastbowl process`")
    p.add_argument("--out", required=True, help="TOML file to write ([trunk_functions.<name>] tables)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import numpy as np
    import tomli_w

    from fastbowl.errors import InputError
    from fastbowl.io import atomic_write_text
    from fastbowl.performance.folder import read_folder
    from fastbowl.performance.fourier import FUNCTIONS, fit_trials, trunk_function_samples

    samples = []
    for d in args.trials:
        f = read_folder(d)
        missing = [c for c in ["trunk"] + [v[0] for v in FUNCTIONS.values()] if c not in f["angles"]]
        if missing:
            raise InputError(f"{d}/angles.csv", ", ".join(missing), "missing column")
        samples.append(trunk_function_samples(f["angles"], float(f["performance"]["release_time_s"])))
    try:
        fits = fit_trials(samples)
    except ValueError as exc:
        raise InputError(", ".join(args.trials), None, str(exc)) from None
    src = (f"fastbowl fourier: 3rd-order Fourier series in the trunk angle, fitted across "
           f"{len(args.trials)} trial(s) from front foot contact to ball release: {', '.join(args.trials)}")
    doc = {"trunk_functions": {
        name: {"a0": fit.a0, "a": fit.a, "b": fit.b, "omega": fit.omega, "rmse": fit.rmse,
               "r2": fit.r2, "n_samples": fit.n_samples, "trials": list(args.trials), "source": src}
        for name, fit in fits.items()}}
    atomic_write_text(args.out, tomli_w.dumps(doc))
    print(f"{'function':22s} {'RMSE':>10s} {'R2 %':>7s}")
    for name, fit in fits.items():
        unit = "deg" if name.endswith("orientation") else "m"
        rm = np.degrees(fit.rmse) if unit == "deg" else fit.rmse
        print(f"{name:22s} {rm:8.4f} {unit:3s} {100 * fit.r2:6.1f}")
    print(f"wrote {args.out}")
    return 0
