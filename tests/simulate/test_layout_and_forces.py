"""The one name table (fastbowl.model.layout), the force laws (fastbowl.forces) and the JIT cache
discovery (fastbowl.simulate.jitcache)."""

import math

import numpy as np
import pytest

from fastbowl.forces import (contact_energy, contact_force, grip_energy, grip_force,
                             spring_energy, spring_force)
from fastbowl.model import layout as L


def test_anatomical_table_inverts_and_matches_appendix_12():
    """joint_coordinate undoes anatomical_angle for every joint, and a few Appendix 12 formulas
    read off the table: ACDF = pi - q23, ADRF = ARE + q24 - pi, AHSE = pi + ASE + q29."""
    rng = np.random.default_rng(11)
    for j in L.JOINTS:
        q, f = rng.uniform(-3, 3), rng.uniform(-3, 3)
        assert L.joint_coordinate(j, L.anatomical_angle(j, q, f), f) == pytest.approx(q, abs=1e-14)
        assert L.joint_coordinate(j, L.anatomical_angle(j, q, f) - L.ANATOMICAL[j][1], f,
                                  rate=True) == pytest.approx(q, abs=1e-14)
    assert L.anatomical_angle("front_knee", 0.3) == pytest.approx(math.pi - 0.3, abs=1e-15)
    assert L.anatomical_angle("front_hip", 0.3, 0.2) == pytest.approx(0.2 + 0.3 - math.pi, abs=1e-15)
    assert L.anatomical_angle("bowling_shoulder", 0.3, 0.2) == pytest.approx(math.pi + 0.5, abs=1e-15)
    assert set(L.ANATOMICAL) == set(L.JOINTS) == set(L.MUSCLE_ANGLES)


def test_sizes_and_generator_table_derive_the_muscle_arrays():
    """Sizes are derived from the tables; the muscle kernels' index arrays come from the generator
    table and equal the thesis's pairing (each joint's flexor then extensor, docs/torque-model.md)."""
    from fastbowl.muscles import model as M
    from fastbowl.subject.actions import GENERATORS_OF, GENERATORS

    assert (L.N_JOINTS, L.N_TORQUE_JOINTS, L.N_SEC, L.N_GEN, L.N_ACT_PAR, L.N_CONTACT) == (
        13, 9, 12, 13, 7, 6)
    assert M.GEN_ANGLE.tolist() == [1, 1, 2, 2, 3, 3, 4, 4, 5, 5, 8, 8]
    assert M.GEN_TAU.tolist() == [1, 1, 2, 2, 3, 3, 4, 4, 5, 5, 6, 6]
    assert M.GEN_SIGN.tolist() == [1.0, -1.0] * 6
    assert M.BOWLING_SHOULDER_TAU == L.TORQUE_JOINTS.index("bowling_shoulder")
    assert sorted(g for gens in GENERATORS_OF.values() for g in gens) == sorted(GENERATORS)


def test_kernel_anatomical_angles_are_the_table():
    """The compiled anatomical angles (the torque generators' input) equal layout.anatomical_angle
    at a random state, with their rates."""
    from fastbowl.simulate.kernel import anatomical_angles, new_work
    from numba import njit

    @njit
    def run(w):
        anatomical_angles(w)

    rng = np.random.default_rng(3)
    w = new_work()
    w.q[:] = rng.uniform(-2, 2, L.NQ)
    w.u[:] = rng.uniform(-5, 5, L.NQ)
    w.fv[:] = rng.uniform(-2, 2, w.fv.shape)
    w.fd[:] = rng.uniform(-2, 2, w.fd.shape)
    run(w)
    u3 = w.u[L.CI["trunk"]]
    for k, j in enumerate(L.MUSCLE_ANGLES):
        s, _, f = L.ANATOMICAL[j]
        fi = L.FI[f] if f else None
        a = L.anatomical_angle(j, w.q[L.CI[j]], w.fv[fi] if f else 0.0)
        rate = s * w.u[L.CI[j]] + (w.fd[fi] * u3 if f else 0.0)
        assert w.ang[k] == pytest.approx(a, abs=1e-14), j
        assert w.angvel[k] == pytest.approx(rate, abs=1e-13), j


def test_contact_law_eqs_4_2_to_4_4():
    """Ry = kv pen - cv pen vy (>= 0), Rx = (-kh (x - x0) - ch vx) Ry; nothing out of contact; a
    NaN touchdown position acts from the current x; the stored energy is kv pen^2 / 2."""
    par = (0.01, 1e5, 2e3, 50.0, 3.0)
    on, rx, ry = contact_force(*par, 0.3, 0.004, 0.5, -0.2, 0.29)
    pen = 0.006
    assert on and ry == pytest.approx(1e5 * pen - 2e3 * pen * -0.2, rel=1e-14)
    assert rx == pytest.approx((-50.0 * 0.01 - 3.0 * 0.5) * ry, rel=1e-14)
    on, rx, ry = contact_force(*par, 0.3, 0.004, 0.5, 1e3, 0.29)   # leaving fast: no pull
    assert on and ry == 0.0 and rx == 0.0
    on, rx, _ = contact_force(*par, 0.3, 0.004, 0.0, -0.2, math.nan)
    assert on and rx == 0.0
    assert contact_force(*par, 0.3, 0.02, 0.5, -0.2, 0.29) == (False, 0.0, 0.0)
    assert contact_energy(0.01, 1e5, 0.004) == pytest.approx(0.5 * 1e5 * pen ** 2, rel=1e-14)
    assert contact_energy(0.01, 1e5, 0.02) == 0.0


def test_spring_and_grip_forces_are_their_energies_gradients():
    """Without damping each force is minus the gradient of its stored energy (central
    differences), so the observer's energies and the forces are one law."""
    h = 1e-6
    k, rx, ry = 3e6, 0.012, -0.007
    on, fx, fy = spring_force(k, 0.0, rx, ry, 0.0, 0.0)
    assert on
    assert fx == pytest.approx(-(spring_energy(k, rx + h, ry) - spring_energy(k, rx - h, ry)) / (2 * h), rel=1e-6)
    assert fy == pytest.approx(-(spring_energy(k, rx, ry + h) - spring_energy(k, rx, ry - h)) / (2 * h), rel=1e-6)
    assert spring_force(k, 10.0, 0.0, 0.0, 1.0, 1.0) == (False, 0.0, 0.0)
    # damping opposes the stretching rate
    _, fxd, fyd = spring_force(k, 10.0, rx, ry, rx, ry)
    assert fxd * rx + fyd * ry < fx * rx + fy * ry
    kb, rest, along, perp, th = 2e4, -0.05, -0.04, 0.003, 0.7
    fx, fy = grip_force(kb, 0.0, rest, along, perp, 0.0, 0.0, math.cos(th), math.sin(th))
    fa = fx * math.cos(th) + fy * math.sin(th)        # along J1
    fp = -fx * math.sin(th) + fy * math.cos(th)       # along J2
    assert fa == pytest.approx(-(grip_energy(kb, rest, along + h, perp) - grip_energy(kb, rest, along - h, perp)) / (2 * h), rel=1e-6)
    assert fp == pytest.approx(-(grip_energy(kb, rest, along, perp + h) - grip_energy(kb, rest, along, perp - h)) / (2 * h), rel=1e-6)


def test_jitcache_finds_the_compiled_modules_and_what_they_import(tmp_path):
    """Every module with cache=True is hashed, and the package modules those import, the name
    tables frozen into the kernels included (layout.py, bowler.py); a module that only mentions
    the words is not taken for a compiled one."""
    from fastbowl.simulate import jitcache as J

    rel = lambda ps: {str(p.relative_to(J._PKG)) for p in ps}  # noqa: E731
    compiled = J.compiled_modules()
    have = rel(compiled)
    for m in ("simulate/linalg.py", "simulate/free.py", "simulate/reference.py",
              "simulate/kinematics.py", "simulate/integrator.py", "forces/contact.py",
              "forces/wobbling.py", "forces/grip.py", "muscles/model.py"):
        assert m in have, m
    srcs = rel(J._sources(compiled))
    assert {"model/layout.py", "bowler.py", "muscles/layout.py"} <= srcs
    a = tmp_path / "a.py"
    a.write_text('"""cache=True"""\nfrom numba import njit\n\n@njit(cache=True)\ndef f():\n    return 1\n')
    b = tmp_path / "b.py"
    b.write_text('"""mentions cache=True only"""\nX = "cache=True"\n')
    assert J._caches(a) and not J._caches(b)
