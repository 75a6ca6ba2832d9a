"""Physical verification of the Kane oracle itself (before it is trusted to judge the core).

Each test checks the sympy derivation against a law it must obey, computed a different way:
the mass matrix is the Hessian of the kinetic energy, static generalised forces are minus the
gradient of the potential plus the joint torques, contact forces enter as J^T R, total energy is
conserved when nothing dissipates, and in flight the COM follows a parabola while the angular
momentum about it stays constant.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import kane_model
from oracle_states import IDX, random_states

N_STATES = 20
JOINT_SLOTS = [IDX[name] for name in kane_model.JOINTS]
POINTS = kane_model.CONTACT_POINTS


def _no_contact(model):
    return model.with_constants(**{f"{k}_{p}": 0.0 for p in POINTS for k in ("kv", "cv")})


def _central_ball_spring(model):
    """The hand's reaction to the ball spring-damper at the hand point under the ball: collinear,
    so with damping on it has no net moment either (at the spec's anchor the damping part has)."""
    return model.with_constants(ball_reaction_anchor=0.0, ball_reaction_at_ball=1.0)


def _no_damping(model):
    changes = {f"cw_{w}": 0.0 for w in kane_model.WOBBLING}
    changes["c_ball"] = 0.0
    return model.with_constants(**changes)


def test_mass_matrix_symmetric_positive_definite(oracle):
    for q, u, tau, x0 in random_states(oracle, N_STATES, seed=11):
        M, _ = oracle.mass_matrix_forcing(q, u, tau, x0)
        assert np.allclose(M, M.T, rtol=0, atol=1e-12 * np.abs(M).max())
        assert np.linalg.eigvalsh(M).min() > 0


def test_kinetic_energy_is_half_u_M_u(oracle):
    """M from Kane's method against KE = sum 1/2 m v^2 + 1/2 I w^2 computed from the velocities."""
    for q, u, tau, x0 in random_states(oracle, N_STATES, seed=12):
        M, _ = oracle.mass_matrix_forcing(q, u, tau, x0)
        ke, _ = oracle.energy(q, u)
        assert 0.5 * u @ M @ u == pytest.approx(ke, rel=1e-12)


def test_static_forcing_is_minus_potential_gradient_plus_torques(oracle):
    """At u = 0 with contact off: F = -dV/dq (gravity, wobbling and ball springs, central
    differences) + tau on the 13 joint coordinates (tau[j] is the generalised force)."""
    model = _central_ball_spring(_no_contact(oracle))
    h = 1e-6
    for q, _, tau, x0 in random_states(model, 5, seed=13):
        u = np.zeros_like(q)
        _, F = model.mass_matrix_forcing(q, u, tau, x0)
        grad = np.empty_like(q)
        for i in range(len(q)):
            dq = np.zeros_like(q)
            dq[i] = h
            grad[i] = (model.energy(q + dq, u)[1] - model.energy(q - dq, u)[1]) / (2 * h)
        expected = -grad
        expected[JOINT_SLOTS] += tau
        assert np.linalg.norm(F - expected) <= 1e-7 * np.linalg.norm(expected)


def _contact_forces(model, kin, x0):
    """Eqs 4.2-4.4 written again in numpy: (6, 2) horizontal and vertical force per point."""
    c = model.constants
    out = np.zeros((len(POINTS), 2))
    for i, p in enumerate(POINTS):
        x, y, xd, yd = kin[i]
        delta = c[f"rho_{p}"] - y
        if delta > 0:
            ry = max(0.0, c[f"kv_{p}"] * delta - c[f"cv_{p}"] * delta * yd)
            out[i] = ((-c[f"kh_{p}"] * (x - x0[i]) - c[f"ch_{p}"] * xd) * ry, ry)
    return out


def test_contact_enters_as_jacobian_transpose(oracle):
    """F(contact on) - F(contact off) = sum_i J_i^T R_i, J_i = d(x_i, y_i)/dq by differences.
    Uses a variant with the back-foot springs switched on (the thesis bowler has them at 0)."""
    c = oracle.constants
    back = {f"{k}_{b}": c[f"{k}_{f}"] for f, b in [("P1", "P22"), ("P2", "P21"), ("P4", "P20")]
            for k in ("kv", "cv", "kh", "ch")}
    model = oracle.with_constants(**back)
    h = 1e-6
    loaded = 0
    for q, u, tau, x0 in random_states(model, 8, seed=14):
        kin = model.contact_kinematics(q, u)
        # raise the back foot's natural lengths to its current heights +-2 cm so it is loaded
        rho = {f"rho_{p}": kin[i, 1] + 0.02 * (-1) ** i for i, p in enumerate(POINTS) if i >= 3}
        on = model.with_constants(**rho)
        off = _no_contact(on)
        R = _contact_forces(on, kin, x0)
        assert np.allclose(on.contact_forces(q, u, x0), R, rtol=1e-12, atol=1e-9)
        loaded += int((R[:, 1] > 0).sum())
        J = np.empty((len(POINTS), 2, len(q)))
        for j in range(len(q)):
            dq = np.zeros_like(q)
            dq[j] = h
            J[:, :, j] = (on.contact_kinematics(q + dq, u)[:, :2]
                          - on.contact_kinematics(q - dq, u)[:, :2]) / (2 * h)
        expected = np.einsum("pk,pkj->j", R, J)
        dF = on.mass_matrix_forcing(q, u, tau, x0)[1] - off.mass_matrix_forcing(q, u, tau, x0)[1]
        assert np.linalg.norm(dF - expected) <= 1e-7 * max(np.linalg.norm(expected), 1.0)
    assert loaded >= 8  # both branches of the contact law were exercised


def _integrate(model, q0, u0, tau, t_end, n_out=11):
    n = len(q0)
    x0 = np.zeros(len(POINTS))

    def rhs(_t, y):
        M, F = model.mass_matrix_forcing(y[:n], y[n:], tau, x0)
        return np.concatenate([y[n:], np.linalg.solve(M, F)])

    t_eval = np.linspace(0.0, t_end, n_out)
    sol = solve_ivp(rhs, (0.0, t_end), np.concatenate([q0, u0]), method="DOP853",
                    rtol=1e-11, atol=1e-12, t_eval=t_eval)
    assert sol.success, sol.message
    return sol.t, sol.y[:n].T, sol.y[n:].T


def _energy_drift(model, seed=15, t_end=0.05):
    """max |E(t) - E(0)| / max KE over a free motion (tau = 0) from a random state."""
    q0, u0, _, _ = random_states(model, 1, seed=seed)[0]
    _, qs, us = _integrate(model, q0, u0, np.zeros(len(kane_model.JOINTS)), t_end)
    energies = np.array([model.energy(q, u) for q, u in zip(qs, us)])
    total = energies.sum(axis=1)
    # and it is not conserved trivially: energy moves between kinetic and potential
    assert np.ptp(energies[:, 0]) > 1e-3 * energies[:, 0].max()
    return np.abs(total - total[0]).max() / energies[:, 0].max()


@pytest.mark.parametrize("reading", [(1.0, 0.0), (0.0, 1.0)], ids=["anchor", "under-ball"])
def test_energy_conserved_without_damping_contact_or_torques(oracle, reading):
    """Damping off, contact off, tau = 0: KE + gravity + k s^4/4 + ball spring is constant over
    0.05 s to 1e-8 of the largest kinetic energy along the way -- with the hand's reaction to the
    ball spring at its anchor on the hand (the spec) or at the hand point under the ball."""
    model = _no_damping(_no_contact(oracle)).with_constants(
        ball_reaction_anchor=reading[0], ball_reaction_at_ball=reading[1])
    assert _energy_drift(model) <= 1e-8


def test_ball_spring_reaction_at_P17_is_not_conservative(oracle):
    """Why the spec was corrected to the anchor: with the ball's rest point
    q19_0 = -(lj - distance from wrist) != 0, a reaction at P17 makes the spring pair
    non-collinear, and the energy is not conserved (orders of magnitude above the tolerance)."""
    model = _no_damping(_no_contact(oracle)).with_constants(
        ball_reaction_anchor=0.0, ball_reaction_at_ball=0.0)
    assert _energy_drift(model) > 1e-6


def test_flight_parabola_and_angular_momentum(oracle):
    """Contact off, damping ON, constant joint torques (all internal), trunk functions frozen: the
    COM follows the parabola of its initial velocity and the angular momentum about the COM is
    constant."""
    q0, u0, tau, _ = random_states(oracle, 1, seed=16)[0]
    # the pelvis/shoulder orientation and the segment lengths are functions of the ABSOLUTE trunk
    # angle q3, which breaks rotational invariance: hold them at their q3(0) values here
    model = _central_ball_spring(_no_contact(oracle)).with_frozen_trunk(q0[IDX["q3"]])
    # ~10 Nm torques, none at the MTPs (their 1e-4 kg m2 toes would spin up and cost steps);
    # the dampers make the problem stiff for DOP853, hence the short 0.02 s
    tau = 0.1 * tau
    tau[[kane_model.JOINTS.index("q21"), kane_model.JOINTS.index("AXM")]] = 0.0
    ts, qs, us = _integrate(model, q0, u0, tau, 0.02)
    mass, g = model.total_mass(), model.constants["g"]
    mom = np.array([model.momentum(q, u) for q, u in zip(qs, us)])
    c0, v0 = mom[0, :2], mom[0, 2:4] / mass
    parabola = c0 + np.outer(ts, v0) + 0.5 * np.outer(ts**2, [0.0, g])
    assert np.abs(mom[:, :2] - parabola).max() <= 1e-9
    h_com = mom[:, 4] - (mom[:, 0] * mom[:, 3] - mom[:, 1] * mom[:, 2])  # H_O - c x p
    assert np.abs(h_com - h_com[0]).max() <= 1e-8 * np.abs(h_com).max()
