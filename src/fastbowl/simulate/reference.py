"""The full-coordinate reference path: kinematics, mass matrix and forcing of all 33 coordinates.

Kane's method, numerically: for every body b with mass m, moment of inertia I, COM velocity
v = J_b u and angular velocity w = j_b u, the generalised mass matrix is
M = sum_b (m J_b^T J_b + I j_b^T j_b) and the forcing F = sum_b J_b^T (m g - m a_b) - I j_b^T alpha_b
+ sum_p J_p^T f_p + tau, where a_b and alpha_b are the accelerations at zero generalised
acceleration ("bias") and f_p the forces at points p. M udot = F.

Positions are built from the root point P1 by adding vectors L * d(theta) along absolute angles;
the Jacobians are propagated with the known sparsity of each point (which coordinates it depends
on), so a right-hand side touches only the non-zero entries.

This path is the readable reference (as pycma keeps its readable reference beside the fast one):
the oracle tests, fastbowl.simulate.dynamics and the reduction to given driven joints
(reduce_system, driving_torques) use it. Simulations run on the free path
(fastbowl.simulate.free), which assembles the same equations in the free coordinates directly;
tests/simulate/test_free_path.py checks the two agree. The force laws are fastbowl.forces'.
"""

from __future__ import annotations

import math

from numba import njit

from fastbowl.forces.contact import contact_force
from fastbowl.forces.grip import grip_force
from fastbowl.forces.wobbling import spring_force
from fastbowl.model import layout as L
from fastbowl.simulate.kinematics import ANGLE_J, BALL_ALONG, BALL_PERP, J0, NA, NB, NP, NQ, TRUNK


@njit(cache=True)
def kinematics(kd, w):
    """Angles, points, their velocities, bias accelerations and sparse Jacobians (needs fv/fd/fdd)."""
    q = w.q
    u = w.u
    u3 = u[TRUNK]
    for k in range(NA):
        for c in range(NQ):
            w.Ja[k, c] = 0.0
        p = kd.ang_parent[k]
        if p >= 0:
            th = w.th[p]
            thb = w.thb[p]
            for a in range(kd.ang_nnz[p]):
                c = kd.ang_nz[p, a]
                w.Ja[k, c] = w.Ja[p, c]
        else:
            th = 0.0
            thb = 0.0
        th += kd.ang_const[k]
        c = kd.ang_coord[k]
        if c >= 0:
            th += kd.ang_csign[k] * q[c]
            w.Ja[k, c] += kd.ang_csign[k]
        f = kd.ang_func[k]
        if f >= 0:
            s = kd.ang_fsign[k]
            th += s * w.fv[f]
            w.Ja[k, TRUNK] += s * w.fd[f]
            thb += s * w.fdd[f] * u3 * u3
        thd = 0.0
        for a in range(kd.ang_nnz[k]):
            c = kd.ang_nz[k, a]
            thd += w.Ja[k, c] * u[c]
        w.th[k] = th
        w.cth[k] = math.cos(th)
        w.sth[k] = math.sin(th)
        w.thd[k] = thd
        w.thb[k] = thb

    # root point P1 = (q1, q2)
    w.pos[0, 0] = q[0]
    w.pos[0, 1] = q[1]
    w.vel[0, 0] = u[0]
    w.vel[0, 1] = u[1]
    w.bias[0, 0] = 0.0
    w.bias[0, 1] = 0.0
    w.Jp[0, 0, 0] = 1.0
    w.Jp[0, 1, 0] = 0.0
    w.Jp[0, 0, 1] = 0.0
    w.Jp[0, 1, 1] = 1.0
    for p in range(1, NP):
        par = kd.pt_parent[p]
        k = kd.pt_angle[p]
        ex = w.cth[k]
        ey = w.sth[k]
        if kd.pt_perp[p] == 1:
            ex, ey = -ey, ex
        nx = -ey  # d(direction)/d(theta)
        ny = ex
        kind = kd.pt_lkind[p]
        lc = -1
        dl = 0.0
        ldd = 0.0
        if kind == 0:
            ln = kd.pt_lconst[p]
            ld = 0.0
        elif kind == 1:
            f = kd.pt_lidx[p]
            ln = kd.pt_lscale[p] * w.fv[f]
            dl = kd.pt_lscale[p] * w.fd[f]
            lc = TRUNK
            ld = dl * u3
            ldd = kd.pt_lscale[p] * w.fdd[f] * u3 * u3
        else:
            lc = kd.pt_lidx[p]
            ln = kd.pt_lscale[p] * q[lc]
            dl = kd.pt_lscale[p]
            ld = dl * u[lc]
        for a in range(kd.pt_nnz[p]):
            c = kd.pt_nz[p, a]
            w.Jp[p, 0, c] = 0.0
            w.Jp[p, 1, c] = 0.0
        for a in range(kd.pt_nnz[par]):
            c = kd.pt_nz[par, a]
            w.Jp[p, 0, c] = w.Jp[par, 0, c]
            w.Jp[p, 1, c] = w.Jp[par, 1, c]
        for a in range(kd.ang_nnz[k]):
            c = kd.ang_nz[k, a]
            g = ln * w.Ja[k, c]
            w.Jp[p, 0, c] += g * nx
            w.Jp[p, 1, c] += g * ny
        if lc >= 0:
            w.Jp[p, 0, lc] += dl * ex
            w.Jp[p, 1, lc] += dl * ey
        thd = w.thd[k]
        w.pos[p, 0] = w.pos[par, 0] + ln * ex
        w.pos[p, 1] = w.pos[par, 1] + ln * ey
        w.vel[p, 0] = w.vel[par, 0] + ln * thd * nx + ld * ex
        w.vel[p, 1] = w.vel[par, 1] + ln * thd * ny + ld * ey
        tang = ln * w.thb[k] + 2.0 * ld * thd
        radl = ldd - ln * thd * thd
        w.bias[p, 0] = w.bias[par, 0] + tang * nx + radl * ex
        w.bias[p, 1] = w.bias[par, 1] + tang * ny + radl * ey


@njit(cache=True, inline="always")
def _point_force(F, Jp, pt_nz, pt_nnz, p, fx, fy):
    """Add J_p^T f to the forcing (arrays passed explicitly: called many times per evaluation)."""
    for a in range(pt_nnz[p]):
        c = pt_nz[p, a]
        F[c] += Jp[p, 0, c] * fx + Jp[p, 1, c] * fy


@njit(cache=True)
def assemble(kd, w, x0, ball_on, contact_on):
    """Full mass matrix M and forcing F (M udot = F) at the state in w (after kinematics).

    ``x0`` [6]: touchdown x of each contact point (NaN: not yet touched down, the horizontal
    spring then acts from the current x). ``ball_on``: the hand-ball springs are on (before
    release). ``contact_on``: the foot-ground forces are on. Joint torques come from w.tau.
    """
    M = w.M
    F = w.F
    Jp = w.Jp
    nz = kd.pt_nz
    nnz = kd.pt_nnz
    for i in range(NQ):
        F[i] = 0.0
        for j in range(NQ):
            M[i, j] = 0.0
    g = kd.gravity
    for b in range(NB):
        p = kd.body_point[b]
        k = kd.body_angle[b]
        m = kd.body_mass[b]
        inertia = kd.body_inertia[b]
        npn = kd.pt_nnz[p]
        fx = -m * w.bias[p, 0]
        fy = m * g - m * w.bias[p, 1]
        for a in range(npn):
            ca = kd.pt_nz[p, a]
            jxa = w.Jp[p, 0, ca]
            jya = w.Jp[p, 1, ca]
            F[ca] += jxa * fx + jya * fy
            if k >= 0:
                jta = w.Ja[k, ca]
                F[ca] -= inertia * jta * w.thb[k]
                for bb in range(a, npn):
                    cb = kd.pt_nz[p, bb]
                    M[ca, cb] += m * (jxa * w.Jp[p, 0, cb] + jya * w.Jp[p, 1, cb]) + inertia * jta * w.Ja[k, cb]
            else:
                for bb in range(a, npn):
                    cb = kd.pt_nz[p, bb]
                    M[ca, cb] += m * (jxa * w.Jp[p, 0, cb] + jya * w.Jp[p, 1, cb])
    # nz lists are sorted, so only M[ca, cb] with ca <= cb was filled: mirror it
    for i in range(NQ):
        for j in range(i + 1, NQ):
            M[j, i] = M[i, j]

    # wobbling masses (fastbowl.forces.wobbling)
    for s in range(kd.spring_p.shape[0]):
        pp = kd.spring_p[s]
        pw = kd.spring_w[s]
        on, fx, fy = spring_force(kd.spring_k[s], kd.spring_c[s],
                                  w.pos[pw, 0] - w.pos[pp, 0], w.pos[pw, 1] - w.pos[pp, 1],
                                  w.vel[pw, 0] - w.vel[pp, 0], w.vel[pw, 1] - w.vel[pp, 1])
        if on:
            _point_force(F, Jp, nz, nnz, pw, fx, fy)
            _point_force(F, Jp, nz, nnz, pp, -fx, -fy)

    # hand-ball springs (fastbowl.forces.grip), switched off at release
    if ball_on:
        th = w.th[ANGLE_J]
        fx, fy = grip_force(kd.ball_k, kd.ball_c, kd.ball_q0, w.q[BALL_ALONG], w.q[BALL_PERP],
                            w.u[BALL_ALONG], w.u[BALL_PERP], math.cos(th), math.sin(th))
        _point_force(F, Jp, nz, nnz, kd.ball_pt, fx, fy)
        _point_force(F, Jp, nz, nnz, kd.hand_pt, -fx, -fy)

    # foot-ground contact (fastbowl.forces.contact)
    cp = kd.contact_par
    for i in range(L.N_CONTACT):
        w.grf[i, 0] = 0.0
        w.grf[i, 1] = 0.0
        if not contact_on:
            continue
        p = kd.contact_pt[i]
        on, rx, ry = contact_force(cp[i, 0], cp[i, 1], cp[i, 2], cp[i, 3], cp[i, 4], w.pos[p, 0],
                                   w.pos[p, 1], w.vel[p, 0], w.vel[p, 1], x0[i])
        if on:
            w.grf[i, 0] = rx
            w.grf[i, 1] = ry
            _point_force(F, Jp, nz, nnz, p, rx, ry)

    for j in range(L.N_JOINTS):
        F[J0 + j] += w.tau[j]


@njit(cache=True)
def reduce_system(w, free, nfree, driven, ndriven):
    """Reduce M udot = F to the free coordinates (driven accelerations known).

    u_full = T u_free + known, with T a selection matrix plus, for a driven joint that follows a
    trunk function, d q_j / d q3 in the trunk column. Then (T^T M T) udot_f = T^T (F - M a_known).
    """
    M = w.M
    G = w.G
    for i in range(NQ):
        s = w.F[i]
        for a in range(ndriven):
            c = driven[a]
            s -= M[i, c] * w.adrv[c]
        G[i] = s
    # extra trunk-column terms from driven joints that depend on q3
    Mr = w.Mr
    for a in range(nfree):
        ia = free[a]
        for b in range(nfree):
            Mr[a, b] = M[ia, free[b]]
    itr = -1
    for a in range(nfree):
        if free[a] == TRUNK:
            itr = a
    if itr >= 0:
        for d in range(ndriven):
            c = driven[d]
            cj = w.cdrv[c]
            if cj != 0.0:
                # columns then rows (T^T M T)
                for a in range(nfree):
                    Mr[a, itr] += cj * M[free[a], c]
                for b in range(nfree):
                    Mr[itr, b] += cj * M[c, free[b]]
                Mr[itr, itr] += cj * cj * M[c, c]
                for d2 in range(ndriven):
                    c2 = driven[d2]
                    if c2 != c and w.cdrv[c2] != 0.0:
                        Mr[itr, itr] += cj * w.cdrv[c2] * M[c, c2]
    Fr_tr = 0.0
    if itr >= 0:
        for d in range(ndriven):
            c = driven[d]
            Fr_tr += w.cdrv[c] * G[c]
    for a in range(nfree):
        w.Fr[a] = G[free[a]]
    if itr >= 0:
        w.Fr[itr] += Fr_tr


@njit(cache=True)
def driving_torques(w, driven, ndriven, udot_full, out):
    """Generalised torques the driven joints need: (M udot - F)_j (thesis: Kane's auxiliary speeds)."""
    for a in range(ndriven):
        c = driven[a]
        s = -w.F[c]
        for i in range(NQ):
            s += w.M[c, i] * udot_full[i]
        out[a] = s
