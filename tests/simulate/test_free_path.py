"""The free-coordinate fast path (kernel.free_system, used by the integrator's right-hand side)
against the full-coordinate path (kinematics + assemble + reduce_system + cholesky_solve), which
the Kane oracle checks.

At seeded random states (joint, wobbling and ball offsets, speeds, times along the driver
histories, touchdown positions, hand-ball springs on or off), in angle mode and torque mode with
the muscles, for the built-in bowler and for a scrambled copy with the back-foot contact springs
on: the accelerations and the whole dy/dt must agree to <= 1e-10 relative. And with every
coordinate free (what the output uses) free_system gives the full M and F to <= 1e-12.
"""

from __future__ import annotations

import copy
import tomllib

import numpy as np
import pytest

from fastbowl.bowler import load_bowler
from fastbowl.model import build_model
from fastbowl.simulate import api
from fastbowl.simulate import integrator as I
from fastbowl.simulate.kernel import (NQ, assemble, cholesky_solve, free_system, free_tables,
                                      full_from_free, kinematics, new_work, reduce_system)

TOLERANCE = 1e-10
N_STATES = 24


def _scrambled(tmp_path):
    """The built-in bowler with its masses, lengths, inertias, springs and dampers scaled by
    U(0.85, 1.15) and the back-foot contact springs switched on."""
    import tomli_w

    import fastbowl.bowlers
    from pathlib import Path

    path = Path(fastbowl.bowlers.__file__).resolve().parent / "felton2014.toml"
    data = tomllib.loads(path.read_text())
    data = copy.deepcopy(data)
    rng = np.random.default_rng(11)

    def scale(tab, keys):
        for k in keys:
            if k in tab and isinstance(tab[k], (int, float)) and tab[k] != 0:
                tab[k] = float(tab[k]) * rng.uniform(0.85, 1.15)

    for tab in data["segments"].values():
        scale(tab, ["mass", "length", "com", "inertia", "mtp_heel", "com_along_heel", "com_normal"])
    for tab in data["wobbling"].values():
        scale(tab, ["mass", "length", "com", "inertia", "stiffness", "damping"])
    scale(data["ball"], ["mass", "stiffness", "damping"])
    for where in ("toe", "mtp", "heel"):
        front, back = data["contact"]["front"][where], data["contact"]["back"][where]
        for k in ("vertical_stiffness", "vertical_damping", "horizontal_stiffness",
                  "horizontal_damping"):
            back[k] = front[k] * rng.uniform(0.85, 1.15)
    out = tmp_path / "scrambled.toml"
    out.write_bytes(tomli_w.dumps(data).encode())
    return load_bowler(out)


def _full_path_dydt(model, sim, w, t, y, x0, ball_on, dydt_fast):
    """dy/dt from the full-coordinate functions at the state rhs() just left in w (w.tau holds
    the joint torques rhs used, muscles included)."""
    kd = model.kd
    nf = sim.free.shape[0]
    I.set_state(kd, sim, w, t, y)
    kinematics(kd, w)
    assemble(kd, w, x0, ball_on, sim.contact_on)
    reduce_system(w, sim.free, nf, sim.driven, sim.driven.shape[0])
    assert cholesky_solve(w.Mr, w.Fr, nf, w.x)
    out = dydt_fast.copy()
    out[nf:2 * nf] = w.x[:nf]
    out[2 * nf:2 * nf + 2] = w.grf[:3].sum(axis=0)
    out[2 * nf + 2:2 * nf + 4] = w.grf[3:].sum(axis=0)
    return out


def _random_states(model, sim, y0, n, seed, back_foot):
    rng = np.random.default_rng(seed)
    nf = sim.free.shape[0]
    free = [int(c) for c in sim.free]
    w = new_work()
    states = []
    for i in range(n):
        y = y0.copy()
        for a, c in enumerate(free):
            if c == 0:
                y[a] += rng.uniform(-0.05, 0.05)
            elif c == 1:
                y[a] += rng.uniform(-0.03, 0.03)
            elif c < 21:  # trunk, wobbling masses, ball
                y[a] += rng.uniform(-0.02, 0.02)
            else:
                y[a] += rng.uniform(-0.15, 0.15)
            y[nf + a] += rng.normal(0.0, 1.0)
        if y.shape[0] > 2 * nf + I.N_IMPULSE:
            y[2 * nf + I.N_IMPULSE:] += rng.normal(0.0, 0.01, y.shape[0] - 2 * nf - I.N_IMPULSE)
        t = rng.uniform(0.0, 0.12)
        if back_foot and i % 2 == 0:
            # lower or raise the body so that the back toe is within 3 cm of its natural length
            I.set_state(model.kd, sim, w, t, y)
            kinematics(model.kd, w)
            back_toe = model.kd.contact_pt[3]
            y[1] += model.kd.contact_par[3, 0] - w.pos[back_toe, 1] + rng.uniform(-0.03, 0.03)
        I.set_state(model.kd, sim, w, t, y)
        kinematics(model.kd, w)
        x0 = w.pos[model.kd.contact_pt, 0] + rng.uniform(-0.02, 0.02, 6)
        x0[rng.random(6) < 0.3] = np.nan
        states.append((t, y, x0, bool(rng.random() < 0.7)))
    return states


def _compare(bowler, mode, seed, back_foot=False):
    model = build_model(bowler, mode)
    sim = api.make_config(model, mode, None, True)
    w = new_work()
    y0 = api.initial_state(model, sim, w)
    nf = sim.free.shape[0]
    ft = free_tables(model.kd, sim.free, sim.driven)
    ft_all = free_tables(model.kd, np.arange(NQ), np.zeros(0, np.int64))
    worst_acc, worst_dydt, worst_full = 0.0, 0.0, 0.0
    contact_loaded = np.zeros(6, bool)
    for n, (t, y, x0, ball_on) in enumerate(_random_states(model, sim, y0, N_STATES, seed, back_foot)):
        fast = np.zeros_like(y)
        if n % 2:  # the Work left by other tables (the output's all-free evaluation) must not matter
            free_system(ft_all, w, x0, not ball_on, sim.contact_on)
        assert I.rhs(ft, sim, w, t, y, x0, ball_on, fast, 0.0, I.muscles_arg(sim))
        contact_loaded |= np.abs(w.grf[:, 1]) > 0
        # all coordinates free: the full M and F
        free_system(ft_all, w, x0, ball_on, sim.contact_on)
        M_all, F_all = full_from_free(ft_all, w)
        full = _full_path_dydt(model, sim, w, t, y, x0, ball_on, fast)
        worst_full = max(worst_full, np.linalg.norm(M_all - w.M) / np.linalg.norm(w.M),
                         np.linalg.norm(F_all - w.F) / np.linalg.norm(w.F))
        acc_f, acc = fast[nf:2 * nf], full[nf:2 * nf]
        worst_acc = max(worst_acc, np.linalg.norm(acc_f - acc) / np.linalg.norm(acc))
        worst_dydt = max(worst_dydt, np.linalg.norm(fast - full) / np.linalg.norm(full))
    assert worst_full <= 1e-12, worst_full
    return worst_acc, worst_dydt, contact_loaded


@pytest.mark.parametrize("mode", ["angle", "torque"])
def test_free_path_matches_full_path_builtin(felton, mode):
    acc, dydt, loaded = _compare(felton, mode, seed=5)
    print(f"\nfelton2014 {mode}: max relative error accelerations {acc:.2e}, dy/dt {dydt:.2e}")
    assert loaded[:3].any()
    assert acc <= TOLERANCE and dydt <= TOLERANCE


@pytest.mark.parametrize("mode", ["angle", "torque"])
def test_free_path_matches_full_path_scrambled_back_contact(tmp_path, mode):
    acc, dydt, loaded = _compare(_scrambled(tmp_path), mode, seed=17, back_foot=True)
    print(f"\nscrambled {mode}: max relative error accelerations {acc:.2e}, dy/dt {dydt:.2e}")
    assert loaded[3:].any() and loaded[:3].any()
    assert acc <= TOLERANCE and dydt <= TOLERANCE


def test_free_tables_envelope_is_small():
    """The reduced columns are ordered so that the Cholesky factor stays sparse: in angle mode
    (20 free coordinates, the rigid bodies moving with q1..q3 only) far below a dense factor."""
    model = build_model(load_bowler("felton2014"), "angle")
    sim = api.make_config(model, "angle", None, True)
    env = free_tables(model.kd, sim.free, sim.driven).env
    n = env.shape[0]
    assert n == 20
    assert (n * (n + 1) // 2) > 2 * sum(i - env[i] + 1 for i in range(n))
