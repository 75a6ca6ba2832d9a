"""The compiled core: kinematics, forces, mass matrix and forcing of the planar body.

Kane's method, numerically: for every body b with mass m, moment of inertia I, COM velocity
v = J_b u and angular velocity w = j_b u, the generalised mass matrix is
M = sum_b (m J_b^T J_b + I j_b^T j_b) and the forcing F = sum_b J_b^T (m g - m a_b) - I j_b^T alpha_b
+ sum_p J_p^T f_p + tau, where a_b and alpha_b are the accelerations at zero generalised
acceleration ("bias") and f_p the forces at points p. M udot = F.

Positions are built from the root point P1 by adding vectors L * d(theta) along absolute angles;
the Jacobians are propagated with the known sparsity of each point (which coordinates it depends
on), so a right-hand side touches only the non-zero entries.

All functions are numba-compiled; nothing symbolic and no Python objects in the hot path.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from fastbowl.model import layout as L

NQ = L.NQ
NA = len(L.ANGLES)
NP = len(L.POINTS)
NB = len(L.BODIES)
NF = len(L.FUNCS)
TRUNK = L.CI["trunk"]
BALL_ALONG = L.CI["ball_along"]
BALL_PERP = L.CI["ball_perp"]
J0 = L.JOINT0
ANGLE_J = L.AI["j"]


class Work(NamedTuple):
    """Scratch arrays for one simulation (allocated once, reused by every right-hand side)."""

    q: np.ndarray        # [NQ] full coordinates
    u: np.ndarray        # [NQ] full speeds
    adrv: np.ndarray     # [NQ] known accelerations of driven coordinates
    cdrv: np.ndarray     # [NQ] d q_driven / d q3 (driven joints that follow a trunk function)
    fv: np.ndarray       # [NF] trunk functions: value
    fd: np.ndarray       # [NF] first derivative w.r.t. q3
    fdd: np.ndarray      # [NF] second derivative
    th: np.ndarray       # [NA] absolute angles
    cth: np.ndarray      # [NA] their cosines (computed once per evaluation, used by every point)
    sth: np.ndarray      # [NA] their sines
    thd: np.ndarray      # [NA] angular velocities
    thb: np.ndarray      # [NA] bias angular accelerations
    Ja: np.ndarray       # [NA, NQ] angle Jacobians
    pos: np.ndarray      # [NP, 2]
    vel: np.ndarray      # [NP, 2]
    bias: np.ndarray     # [NP, 2]
    Jp: np.ndarray       # [NP, 2, NQ]
    M: np.ndarray        # [NQ, NQ]
    F: np.ndarray        # [NQ]
    Mr: np.ndarray       # [NQ, NQ] reduced system (top-left nf x nf used)
    Fr: np.ndarray       # [NQ]
    grf: np.ndarray      # [6, 2] contact forces
    tau: np.ndarray      # [13] joint torques (q-positive sense)
    G: np.ndarray        # [NQ] scratch: F - M a_known
    x: np.ndarray        # [NQ] scratch: reduced accelerations
    ang: np.ndarray      # [13] anatomical angles, muscles order (fastbowl.muscles.layout.ANGLES)
    angvel: np.ndarray   # [13] their rates
    tau9: np.ndarray     # [9] muscle + passive torques on q21..q29
    dcc: np.ndarray      # [12] d(theta_CC)/dt of the torque generators


def new_work() -> Work:
    return Work(
        np.zeros(NQ), np.zeros(NQ), np.zeros(NQ), np.zeros(NQ),
        np.zeros(NF), np.zeros(NF), np.zeros(NF),
        np.zeros(NA), np.zeros(NA), np.zeros(NA), np.zeros(NA), np.zeros(NA), np.zeros((NA, NQ)),
        np.zeros((NP, 2)), np.zeros((NP, 2)), np.zeros((NP, 2)), np.zeros((NP, 2, NQ)),
        np.zeros((NQ, NQ)), np.zeros(NQ), np.zeros((NQ, NQ)), np.zeros(NQ),
        np.zeros((6, 2)), np.zeros(13), np.zeros(NQ), np.zeros(NQ),
        np.zeros(13), np.zeros(13), np.zeros(9), np.zeros(12),
    )


@njit(cache=True, inline="always")
def trunk_functions(kd, q3, fv, fd, fdd):
    """Fourier series of the trunk angle (thesis section 5.6.2): value, d/dq3, d2/dq3^2."""
    nh = kd.f_a.shape[1]
    for i in range(kd.f_a0.shape[0]):
        w = kd.f_omega[i]
        v = kd.f_a0[i] + kd.f_offset[i]
        d = 0.0
        dd = 0.0
        c1 = math.cos(w * q3)
        s1 = math.sin(w * q3)
        c = 1.0
        s = 0.0
        for n in range(nh):
            # cos/sin of (n+1) w q3 by the angle-addition recurrence
            c, s = c * c1 - s * s1, s * c1 + c * s1
            a = kd.f_a[i, n]
            b = kd.f_b[i, n]
            nw = (n + 1) * w
            v += a * c + b * s
            d += nw * (b * c - a * s)
            dd -= nw * nw * (a * c + b * s)
        fv[i] = v
        fd[i] = d
        fdd[i] = dd


@njit(cache=True, inline="always")
def eval_driver(drv_x, drv_c, drv_n, j, t):
    """Quintic piecewise polynomial of driven joint j at time t: (q, qdot, qddot).

    Before the first time the first piece is extrapolated; after the last time the end value is
    held (zero velocity and acceleration): a driver must cover the simulated time. Takes the
    arrays, not the kernel tuple: numba passes tuples by value and this is called often.
    """
    n = drv_n[j]
    x = drv_x[j]
    if t <= x[0]:
        i = 0
        dt = t - x[0]
        hold = False
    elif t >= x[n - 1]:
        i = n - 2
        dt = x[n - 1] - x[n - 2]
        hold = True
    else:
        lo = 0
        hi = n - 1
        while hi - lo > 1:
            mid = (lo + hi) // 2
            if x[mid] <= t:
                lo = mid
            else:
                hi = mid
        i = lo
        dt = t - x[i]
        hold = False
    c0 = drv_c[j, 0, i]
    c1 = drv_c[j, 1, i]
    c2 = drv_c[j, 2, i]
    c3 = drv_c[j, 3, i]
    c4 = drv_c[j, 4, i]
    c5 = drv_c[j, 5, i]
    val = ((((c0 * dt + c1) * dt + c2) * dt + c3) * dt + c4) * dt + c5
    if hold:
        return val, 0.0, 0.0
    vel = (((5.0 * c0 * dt + 4.0 * c1) * dt + 3.0 * c2) * dt + 2.0 * c3) * dt + c4
    acc = ((20.0 * c0 * dt + 12.0 * c1) * dt + 6.0 * c2) * dt + 2.0 * c3
    return val, vel, acc


@njit(cache=True, inline="always")
def fill_driven(kd, t, driven, ndriven, w):
    """Set q, u of the driven joints (after trunk_functions); record their known accelerations."""
    u3 = w.u[TRUNK]
    for a in range(ndriven):
        c = driven[a]
        j = c - J0
        val, vel, acc = eval_driver(kd.drv_x, kd.drv_c, kd.drv_n, j, t)
        f = kd.drv_func[j]
        if f >= 0:
            s = kd.drv_fsign[j]
            val += s * w.fv[f]
            vel += s * w.fd[f] * u3
            acc += s * w.fdd[f] * u3 * u3
            w.cdrv[c] = s * w.fd[f]
        else:
            w.cdrv[c] = 0.0
        w.q[c] = val
        w.u[c] = vel
        w.adrv[c] = acc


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

    # wobbling masses: cubic radial spring-dampers, zero rest length (F = -(k s^3 + c sdot) e)
    for s in range(kd.spring_p.shape[0]):
        pp = kd.spring_p[s]
        pw = kd.spring_w[s]
        rx = w.pos[pw, 0] - w.pos[pp, 0]
        ry = w.pos[pw, 1] - w.pos[pp, 1]
        dist = math.sqrt(rx * rx + ry * ry)
        if dist > 1e-15:
            ex = rx / dist
            ey = ry / dist
            sd = ex * (w.vel[pw, 0] - w.vel[pp, 0]) + ey * (w.vel[pw, 1] - w.vel[pp, 1])
            mag = -(kd.spring_k[s] * dist * dist * dist + kd.spring_c[s] * sd)
            _point_force(F, Jp, nz, nnz, pw, mag * ex, mag * ey)
            _point_force(F, Jp, nz, nnz, pp, -mag * ex, -mag * ey)

    # hand-ball springs along J1, J2, resting at the ball position (switched off at release)
    if ball_on:
        th = w.th[ANGLE_J]
        j1x = math.cos(th)
        j1y = math.sin(th)
        fa = -kd.ball_k * (w.q[BALL_ALONG] - kd.ball_q0) - kd.ball_c * w.u[BALL_ALONG]
        fp = -kd.ball_k * w.q[BALL_PERP] - kd.ball_c * w.u[BALL_PERP]
        fx = fa * j1x - fp * j1y
        fy = fa * j1y + fp * j1x
        _point_force(F, Jp, nz, nnz, kd.ball_pt, fx, fy)
        _point_force(F, Jp, nz, nnz, kd.hand_pt, -fx, -fy)

    # foot-ground contact, thesis eqs 4.2-4.4: a point below its natural length is pushed up by a
    # spring-damper whose damping scales with the penetration; the horizontal force scales with the
    # vertical one (so both vanish at touchdown and take-off). The ground cannot pull (Ry >= 0).
    for i in range(6):
        w.grf[i, 0] = 0.0
        w.grf[i, 1] = 0.0
        if not contact_on:
            continue
        p = kd.contact_pt[i]
        pen = kd.contact_par[i, 0] - w.pos[p, 1]
        if pen > 0.0 and kd.contact_par[i, 1] > 0.0:
            ry = kd.contact_par[i, 1] * pen - kd.contact_par[i, 2] * pen * w.vel[p, 1]
            if ry < 0.0:
                ry = 0.0
            xr = x0[i]
            if xr != xr:  # NaN: touching down during this step
                xr = w.pos[p, 0]
            rx = (-kd.contact_par[i, 3] * (w.pos[p, 0] - xr) - kd.contact_par[i, 4] * w.vel[p, 0]) * ry
            w.grf[i, 0] = rx
            w.grf[i, 1] = ry
            _point_force(F, Jp, nz, nnz, p, rx, ry)

    for j in range(13):
        F[J0 + j] += w.tau[j]


@njit(cache=True)
def cholesky_solve(A, b, n, x):
    """Solve A x = b for the leading n x n block of the SPD matrix A (A is overwritten)."""
    for j in range(n):
        s = A[j, j]
        for k in range(j):
            s -= A[j, k] * A[j, k]
        if s <= 0.0:
            return False
        d = math.sqrt(s)
        A[j, j] = d
        for i in range(j + 1, n):
            s = A[i, j]
            for k in range(j):
                s -= A[i, k] * A[j, k]
            A[i, j] = s / d
    for i in range(n):
        s = b[i]
        for k in range(i):
            s -= A[i, k] * x[k]
        x[i] = s / A[i, i]
    for i in range(n - 1, -1, -1):
        s = x[i]
        for k in range(i + 1, n):
            s -= A[k, i] * x[k]
        x[i] = s / A[i, i]
    return True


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


_Q = L.CI
_F_ARE = L.FI["ARE"]
_F_ASE = L.FI["ASE"]
Q21 = _Q["front_mtp"]
Q22 = _Q["front_ankle"]
Q23 = _Q["front_knee"]
Q24 = _Q["front_hip"]
Q25 = _Q["back_hip"]
Q26 = _Q["front_shoulder"]
Q27 = _Q["bowling_wrist"]
Q28 = _Q["bowling_elbow"]
Q29 = _Q["bowling_shoulder"]
QXM = _Q["back_mtp"]
QML = _Q["back_ankle"]
QLK = _Q["back_knee"]
QGF = _Q["front_elbow"]


@njit(cache=True, inline="always")
def anatomical_angles(w):
    """Anatomical angles and rates (Appendix 12 formulas) into w.ang, w.angvel, in the order of
    fastbowl.muscles.layout.ANGLES (hips and shoulders unreduced; the muscle kernels wrap them)."""
    q = w.q
    u = w.u
    pi = math.pi
    u3 = u[TRUNK]
    dare = w.fd[_F_ARE] * u3
    dase = w.fd[_F_ASE] * u3
    w.ang[0] = pi + q[Q21]
    w.angvel[0] = u[Q21]
    w.ang[1] = pi + q[Q22]
    w.angvel[1] = u[Q22]
    w.ang[2] = pi - q[Q23]
    w.angvel[2] = -u[Q23]
    w.ang[3] = w.fv[_F_ARE] + q[Q24] - pi
    w.angvel[3] = dare + u[Q24]
    w.ang[4] = w.fv[_F_ARE] + q[Q25] - pi
    w.angvel[4] = dare + u[Q25]
    w.ang[5] = pi + w.fv[_F_ASE] + q[Q26]
    w.angvel[5] = dase + u[Q26]
    w.ang[6] = pi + w.fv[_F_ASE] + q[Q29]
    w.angvel[6] = dase + u[Q29]
    w.ang[7] = pi - q[Q28]
    w.angvel[7] = -u[Q28]
    w.ang[8] = pi - q[Q27]
    w.angvel[8] = -u[Q27]
    w.ang[9] = pi + q[QXM]
    w.angvel[9] = u[QXM]
    w.ang[10] = pi + q[QML]
    w.angvel[10] = u[QML]
    w.ang[11] = pi - q[QLK]
    w.angvel[11] = -u[QLK]
    w.ang[12] = pi - q[QGF]
    w.angvel[12] = -u[QGF]


def anatomical_angles_py(model, sim, w, t, y):
    """Anatomical angles and rates (muscles order) at a state, from Python."""
    from fastbowl.simulate.integrator import set_state

    set_state(model.kd, sim, w, t, y)
    _anat_kernel(w)
    return w.ang.copy(), w.angvel.copy()


@njit(cache=True)
def _anat_kernel(w):
    anatomical_angles(w)
