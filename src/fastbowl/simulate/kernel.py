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
    thb: np.ndarray      # [NA] bias angular accelerations (free path: driven accelerations in)
    Ja: np.ndarray       # [NA, NQ] angle Jacobians
    pos: np.ndarray      # [NP, 2]
    vel: np.ndarray      # [NP, 2]
    bias: np.ndarray     # [NP, 2] bias accelerations (free path: driven accelerations in)
    Jp: np.ndarray       # [NP, 2, NQ] (free path: reduced columns)
    M: np.ndarray        # [NQ, NQ]
    F: np.ndarray        # [NQ]
    Mr: np.ndarray       # [NQ, NQ] reduced system (top-left nf x nf used)
    Fr: np.ndarray       # [NQ]
    grf: np.ndarray      # [6, 2] contact forces
    tau: np.ndarray      # [13] joint torques (q-positive sense)
    G: np.ndarray        # [NQ] scratch: F - M a_known (reduce_system), 1 / L_ii (free path)
    x: np.ndarray        # [NQ] scratch: reduced accelerations
    ang: np.ndarray      # [13] anatomical angles, muscles order (fastbowl.muscles.layout.ANGLES)
    angvel: np.ndarray   # [13] their rates
    tau9: np.ndarray     # [9] muscle + passive torques on q21..q29
    dcc: np.ndarray      # [12] d(theta_CC)/dt of the torque generators
    Jar: np.ndarray      # [NA, NQ] angle Jacobians over the reduced columns (free_system: only
                         # the entries in each angle's column list are meaningful). It also
                         # uses Jp, thb, bias, Mr, Fr, G and x, with reduced columns


def new_work() -> Work:
    return Work(
        np.zeros(NQ), np.zeros(NQ), np.zeros(NQ), np.zeros(NQ),
        np.zeros(NF), np.zeros(NF), np.zeros(NF),
        np.zeros(NA), np.zeros(NA), np.zeros(NA), np.zeros(NA), np.zeros(NA), np.zeros((NA, NQ)),
        np.zeros((NP, 2)), np.zeros((NP, 2)), np.zeros((NP, 2)), np.zeros((NP, 2, NQ)),
        np.zeros((NQ, NQ)), np.zeros(NQ), np.zeros((NQ, NQ)), np.zeros(NQ),
        np.zeros((6, 2)), np.zeros(13), np.zeros(NQ), np.zeros(NQ),
        np.zeros(13), np.zeros(13), np.zeros(9), np.zeros(12),
        np.zeros((NA, NQ)),
    )


@njit(cache=True, inline="always")
def trunk_functions(kd, q3, fv, fd, fdd):
    """Fourier series of the trunk angle (thesis section 5.6.2): value, d/dq3, d2/dq3^2.

    A thin inlined wrapper: the work is one separately compiled function of plain arrays
    (compiled once, not once per caller, and cheap to call)."""
    _trunk_functions(kd.f_a0, kd.f_a, kd.f_b, kd.f_omega, kd.f_offset, q3, fv, fd, fdd)


@njit(cache=True, no_cpython_wrapper=True, no_cfunc_wrapper=True, _nrt=False)
def _trunk_functions(f_a0, f_a, f_b, f_omega, f_offset, q3, fv, fd, fdd):
    nh = f_a.shape[1]
    for i in range(f_a0.shape[0]):
        w = f_omega[i]
        v = f_a0[i] + f_offset[i]
        d = 0.0
        dd = 0.0
        c1 = math.cos(w * q3)
        s1 = math.sin(w * q3)
        c = 1.0
        s = 0.0
        for n in range(nh):
            # cos/sin of (n+1) w q3 by the angle-addition recurrence
            c, s = c * c1 - s * s1, s * c1 + c * s1
            a = f_a[i, n]
            b = f_b[i, n]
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
    """Set q, u of the driven joints (after trunk_functions); record their known accelerations.

    A thin inlined wrapper around one separately compiled function of plain arrays."""
    _fill_driven(kd.drv_x, kd.drv_c, kd.drv_n, kd.drv_func, kd.drv_fsign, t, driven, ndriven,
                 w.fv, w.fd, w.fdd, w.q, w.u, w.cdrv, w.adrv)


@njit(cache=True, no_cpython_wrapper=True, no_cfunc_wrapper=True, _nrt=False)
def _fill_driven(drv_x, drv_c, drv_n, drv_func, drv_fsign, t, driven, ndriven, fv, fd, fdd, q, u,
                 cdrv, adrv):
    u3 = u[TRUNK]
    for a in range(ndriven):
        c = driven[a]
        j = c - J0
        val, vel, acc = eval_driver(drv_x, drv_c, drv_n, j, t)
        f = drv_func[j]
        if f >= 0:
            s = drv_fsign[j]
            val += s * fv[f]
            vel += s * fd[f] * u3
            acc += s * fdd[f] * u3 * u3
            cdrv[c] = s * fd[f]
        else:
            cdrv[c] = 0.0
        q[c] = val
        u[c] = vel
        adrv[c] = acc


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


# the anatomical angles the muscle kernels read (layout.MUSCLE_ANGLES order) from layout.ANATOMICAL:
# the joint coordinate, its sign, the offset and the trunk function (-1: none) of each
_ANAT_Q = np.array([L.CI[j] for j in L.MUSCLE_ANGLES], np.int64)
_ANAT_SIGN = np.array([L.ANATOMICAL[j][0] for j in L.MUSCLE_ANGLES])
_ANAT_OFFSET = np.array([L.ANATOMICAL[j][1] for j in L.MUSCLE_ANGLES])
_ANAT_FUNC = np.array([-1 if L.ANATOMICAL[j][2] is None else L.FI[L.ANATOMICAL[j][2]]
                       for j in L.MUSCLE_ANGLES], np.int64)


@njit(cache=True, inline="always")
def anatomical_angles(w):
    """Anatomical angles and rates (layout.ANATOMICAL, the Appendix 12 formulas) into w.ang,
    w.angvel, in the order of layout.MUSCLE_ANGLES (hips and shoulders unreduced; the muscle
    kernels wrap them). The sums are formed as Appendix 12 writes them (pi + ASE + q,
    ARE + q - pi, pi +- q)."""
    q = w.q
    u = w.u
    u3 = u[TRUNK]
    for k in range(L.N_JOINTS):
        c = _ANAT_Q[k]
        s = _ANAT_SIGN[k]
        off = _ANAT_OFFSET[k]
        f = _ANAT_FUNC[k]
        if f < 0:
            w.ang[k] = off + s * q[c]
            w.angvel[k] = s * u[c]
        else:
            if off > 0.0:
                w.ang[k] = (off + w.fv[f]) + s * q[c]
            else:
                w.ang[k] = (w.fv[f] + s * q[c]) + off
            w.angvel[k] = w.fd[f] * u3 + s * u[c]


# ---- the free-coordinate path -------------------------------------------------------------------
#
# The hot path of a simulation works in the free coordinates directly. With u_full = T u_free +
# known (driven joints prescribed; a driven joint that follows a trunk function also moves with
# q3: d q_j / d q3 = cdrv_j), every velocity is v = J T u_free + J u_known and every acceleration
# a = (J T) udot_free + (bias + J a_known). So the Jacobians are propagated over the free
# ("reduced") columns only -- a driven coordinate adds its cdrv to the trunk column -- the known
# driven accelerations are folded into the bias accelerations, and M_r = sum m J_r^T J_r +
# I j_r^T j_r, F_r = sum J_r^T (m g - m a_bias) - I j_r^T alpha_bias + sum J_r^T f + T^T tau are
# assembled at nfree x nfree: (T^T M T, T^T (F - M a_known)) of reduce_system, without the
# 33-wide intermediate.
#
# Two more savings. The root coordinates q1, q2 (the front toe P1) move every point by the same
# amount: their Jacobian columns are (1, 0) and (0, 1) everywhere, so they are not stored; their
# rows of M_r are sum m J_r and their forcing the sum of the forces ("floating base"). And the
# reduced columns are ordered so that the coordinates with few couplings (wobbling masses, ball)
# come first and q1, q2 last: M_r is then nearly "arrowhead" and its Cholesky factor has no fill
# outside each row's envelope (first non-zero column), which the solve uses.
#
# The full-coordinate functions above stay: the oracle tests, dynamics.py and the observation of
# the output (driving torques of the driven joints need full rows of M and F) use them.

# column layout of FreeTables.ang_i / pt_i (then MAXNZ columns "nz", then MAXNZ columns "new":
# the columns not already in the parent's list, zeroed before the parent's are copied in)
_A_PARENT, _A_COORD, _A_FUNC, _A_COL, _A_CHAIN, _A_NNZ, _A_NNEW, _A_NZ = range(8)
_P_PARENT, _P_ANGLE, _P_PERP, _P_LKIND, _P_LIDX, _P_LCOL, _P_NNZ, _P_NNEW, _P_NZ = range(9)
MAXNZ = 16


class FreeTables(NamedTuple):
    """Static tables of the free-coordinate path for one model and one set of free coordinates.

    This is the ``kd`` the integrator runs on (integrator.rhs / integrate): only what the hot
    path reads, in few packed arrays -- numba passes every field of a tuple separately at each
    call (and compiles code for each), so KernelData's 45 fields cost at every call.
    """

    ang_i: np.ndarray       # int64[NA, 7 + 2 MAXNZ]: parent, coord, func, reduced column of the
                            # coord (-1: driven or none), 1 if the coord is driven and follows a
                            # trunk function, nnz, nnew, columns it depends on (sorted), new ones
    ang_f: np.ndarray       # float64[NA, 3]: coord sign, function sign, constant
    pt_i: np.ndarray        # int64[NP, 8 + 2 MAXNZ]: parent, angle, perp, length kind, function
                            # or full coordinate of the length, reduced column of that coordinate,
                            # nnz, nnew, columns (sorted; q1, q2 implicit), new ones
    pt_f: np.ndarray        # float64[NP, 2]: length scale, constant length
    body_i: np.ndarray      # int64[NB, 2]: point, angle (-1: particle)
    body_f: np.ndarray      # float64[NB, 2]: mass, inertia
    spring_i: np.ndarray    # int64[NS, 2]: rigid-side point, wobbling-side point
    spring_f: np.ndarray    # float64[NS, 2]: k, c
    contact_pt: np.ndarray  # int64[6]
    contact_par: np.ndarray  # float64[6, 5]
    joint_col: np.ndarray   # int64[13] reduced column of each joint coordinate (-1: driven)
    sc_i: np.ndarray        # int64[6]: nfree, reduced column of q3, ball point, grip point,
                            # reduced columns of q1 and q2 (the last two)
    sc_f: np.ndarray        # float64[5]: gravity, ball k, ball c, ball rest position, total mass
    col_of_state: np.ndarray  # int64[nf] reduced column of free coordinate a (state order)
    env: np.ndarray         # int64[nf] first column of each row's envelope (lower triangle)
    # as in KernelData (set_state reads them by these names)
    f_a0: np.ndarray
    f_a: np.ndarray
    f_b: np.ndarray
    f_omega: np.ndarray
    f_offset: np.ndarray
    drv_x: np.ndarray
    drv_c: np.ndarray
    drv_n: np.ndarray
    drv_func: np.ndarray
    drv_fsign: np.ndarray


def _envelope(pattern: list[set[int]], order: list[int]):
    """Row envelopes of the lower triangle of a symmetric pattern under an ordering, and the
    multiply-adds its envelope Cholesky needs."""
    pos = {a: r for r, a in enumerate(order)}
    n = len(order)
    env = list(range(n))
    for a in range(n):
        for b in pattern[a]:
            ra, rb = pos[a], pos[b]
            if rb < ra:
                env[ra] = min(env[ra], rb)
    cost = 0
    for i in range(n):
        for j in range(env[i], i + 1):
            cost += j - max(env[i], env[j])
    return env, cost


def free_tables(kd, free, driven) -> FreeTables:
    """The free-coordinate path's tables for kernel data ``kd`` with the given free and driven
    full-coordinate indices (SimConfig.free / .driven)."""
    free = [int(c) for c in free]
    driven = [int(c) for c in driven]
    nf = len(free)
    sidx = {c: a for a, c in enumerate(free)}      # full coordinate -> state index
    for c in (0, 1, TRUNK):
        if c not in sidx:
            raise ValueError("q1, q2 and the trunk angle q3 must be free")
    if sorted(free + driven) != list(range(NQ)):
        raise ValueError("free and driven must partition the coordinates")
    chain = {c for c in driven if kd.drv_func[c - J0] >= 0}
    itr_s = sidx[TRUNK]

    # dependencies over the free coordinates (state indices), q1 and q2 left out
    ang_dep: list[set[int]] = []
    for k in range(NA):
        p = int(kd.ang_parent[k])
        dep = set(ang_dep[p]) if p >= 0 else set()
        c = int(kd.ang_coord[k])
        if c >= 0:
            if c in sidx:
                dep.add(sidx[c])
            elif c in chain:
                dep.add(itr_s)
        if kd.ang_func[k] >= 0:
            dep.add(itr_s)
        ang_dep.append(dep)
    pt_dep: list[set[int]] = [set()]
    for p in range(1, NP):
        dep = set(pt_dep[kd.pt_parent[p]]) | ang_dep[kd.pt_angle[p]]
        kind = kd.pt_lkind[p]
        if kind == 1:
            dep.add(itr_s)
        elif kind == 2:
            c = int(kd.pt_lidx[p])
            if c not in sidx:
                raise ValueError(f"a point's length coordinate {c} must be free")
            dep.add(sidx[c])
        pt_dep.append(dep)

    # pattern of M_r and an ordering with a small envelope: q1, q2 last, the others either in
    # their natural order or with the fewest couplings first (whichever needs fewer multiply-adds)
    root = {sidx[0], sidx[1]}
    pattern: list[set[int]] = [set() for _ in range(nf)]
    for b in range(NB):
        d = pt_dep[kd.body_point[b]] | root
        for a in d:
            pattern[a] |= d
    others = [a for a in range(nf) if a not in root]
    natural = others + [sidx[0], sidx[1]]
    sparse_first = sorted(others, key=lambda a: (len(pattern[a]), a)) + [sidx[0], sidx[1]]
    env_n, cost_n = _envelope(pattern, natural)
    env_s, cost_s = _envelope(pattern, sparse_first)
    order, env = (sparse_first, env_s) if cost_s < cost_n else (natural, env_n)
    col = {a: r for r, a in enumerate(order)}       # state index -> reduced column

    def put(row, start, dep, parent_dep):
        nz = sorted(col[a] for a in dep)
        new = sorted(col[a] for a in dep - parent_dep)
        row[start - 2] = len(nz)
        row[start - 1] = len(new)
        row[start:start + len(nz)] = nz
        row[start + MAXNZ:start + MAXNZ + len(new)] = new
        if len(nz) > MAXNZ:
            raise RuntimeError("MAXNZ too small")

    ang_i = np.full((NA, _A_NZ + 2 * MAXNZ), -1, np.int64)
    ang_f = np.zeros((NA, 3))
    for k in range(NA):
        c = int(kd.ang_coord[k])
        p = int(kd.ang_parent[k])
        ang_i[k, _A_PARENT] = p
        ang_i[k, _A_COORD] = c
        ang_i[k, _A_FUNC] = kd.ang_func[k]
        ang_i[k, _A_COL] = col[sidx[c]] if c in sidx else -1
        ang_i[k, _A_CHAIN] = 1 if c in chain else 0
        put(ang_i[k], _A_NZ, ang_dep[k], ang_dep[p] if p >= 0 else set())
        ang_f[k] = (kd.ang_csign[k], kd.ang_fsign[k], kd.ang_const[k])
    pt_i = np.full((NP, _P_NZ + 2 * MAXNZ), -1, np.int64)
    pt_f = np.zeros((NP, 2))
    for p in range(NP):
        par = int(kd.pt_parent[p])
        pt_i[p, _P_PARENT] = par
        pt_i[p, _P_ANGLE] = kd.pt_angle[p]
        pt_i[p, _P_PERP] = kd.pt_perp[p]
        pt_i[p, _P_LKIND] = kd.pt_lkind[p]
        pt_i[p, _P_LIDX] = kd.pt_lidx[p]
        if kd.pt_lkind[p] == 2:
            pt_i[p, _P_LCOL] = col[sidx[int(kd.pt_lidx[p])]]
        put(pt_i[p], _P_NZ, pt_dep[p], pt_dep[par] if par >= 0 else set())
        pt_f[p] = (kd.pt_lscale[p], kd.pt_lconst[p])
    joint_col = np.array([col[sidx[J0 + j]] if J0 + j in sidx else -1 for j in range(13)], np.int64)
    return FreeTables(
        ang_i, ang_f, pt_i, pt_f,
        np.stack([kd.body_point, kd.body_angle], axis=1).astype(np.int64),
        np.stack([kd.body_mass, kd.body_inertia], axis=1).astype(float),
        np.stack([kd.spring_p, kd.spring_w], axis=1).astype(np.int64),
        np.stack([kd.spring_k, kd.spring_c], axis=1).astype(float),
        np.ascontiguousarray(kd.contact_pt, dtype=np.int64),
        np.ascontiguousarray(kd.contact_par, dtype=float),
        joint_col,
        np.array([nf, col[itr_s], kd.ball_pt, kd.hand_pt, col[sidx[0]], col[sidx[1]]], np.int64),
        np.array([kd.gravity, kd.ball_k, kd.ball_c, kd.ball_q0, float(kd.body_mass.sum())]),
        np.array([col[a] for a in range(nf)], np.int64),
        np.array(env, np.int64),
        kd.f_a0, kd.f_a, kd.f_b, kd.f_omega, kd.f_offset,
        kd.drv_x, kd.drv_c, kd.drv_n, kd.drv_func, kd.drv_fsign,
    )


@njit(cache=True, inline="always")
def _free_point_force(F, Jp, pt_i, r1, r2, p, fx, fy):
    """Add J_r^T f of a force at point p (the q1, q2 rows r1, r2 take the force itself)."""
    for a in range(pt_i[p, _P_NNZ]):
        c = pt_i[p, _P_NZ + a]
        F[c] += Jp[p, 0, c] * fx + Jp[p, 1, c] * fy
    F[r1] += fx
    F[r2] += fy


@njit(cache=True, error_model="numpy", no_cfunc_wrapper=True, _nrt=False)
def free_system(ft, w, x0, ball_on, contact_on):
    """Kinematics, M_r and F_r in the free coordinates (after set_state and the joint torques in
    w.tau): pos, vel, th, cth, sth, thd, grf into w; M_r (lower triangle, inside the envelope
    ft.env) into w.Mr and F_r into w.Fr, in reduced column order. Then
    envelope_cholesky_solve(w.Mr, w.Fr, ft.env, nf, w.x, w.G) gives the free accelerations
    (w.x[ft.col_of_state[a]] is that of free coordinate a).

    With tables for all 33 coordinates free (free_tables(kd, range(NQ), [])) this is the full
    M and F of kinematics + assemble, permuted (full_from_free)."""
    q = w.q
    u = w.u
    u3 = u[TRUNK]
    fv = w.fv
    fd = w.fd
    fdd = w.fdd
    Ja = w.Jar
    thb_ = w.thb
    ai = ft.ang_i
    af = ft.ang_f
    nf = ft.sc_i[0]
    itr = ft.sc_i[1]
    r1 = ft.sc_i[4]
    r2 = ft.sc_i[5]
    for k in range(NA):
        for a in range(ai[k, _A_NNEW]):
            Ja[k, ai[k, _A_NZ + MAXNZ + a]] = 0.0
        p = ai[k, _A_PARENT]
        if p >= 0:
            th = w.th[p]
            thd = w.thd[p]
            thb = thb_[p]
            for a in range(ai[p, _A_NNZ]):
                c = ai[p, _A_NZ + a]
                Ja[k, c] = Ja[p, c]
        else:
            th = 0.0
            thd = 0.0
            thb = 0.0
        th += af[k, 2]
        c = ai[k, _A_COORD]
        if c >= 0:
            s = af[k, 0]
            th += s * q[c]
            thd += s * u[c]
            col = ai[k, _A_COL]
            if col >= 0:
                Ja[k, col] += s
            else:  # driven: known acceleration (and the trunk chain if it follows a function)
                thb += s * w.adrv[c]
                if ai[k, _A_CHAIN] == 1:
                    Ja[k, itr] += s * w.cdrv[c]
        f = ai[k, _A_FUNC]
        if f >= 0:
            s = af[k, 1]
            th += s * fv[f]
            thd += s * fd[f] * u3
            Ja[k, itr] += s * fd[f]
            thb += s * fdd[f] * u3 * u3
        w.th[k] = th
        w.cth[k] = math.cos(th)
        w.sth[k] = math.sin(th)
        w.thd[k] = thd
        thb_[k] = thb

    pi_ = ft.pt_i
    pf = ft.pt_f
    Jp = w.Jp
    pos = w.pos
    vel = w.vel
    bias = w.bias
    pos[0, 0] = q[0]
    pos[0, 1] = q[1]
    vel[0, 0] = u[0]
    vel[0, 1] = u[1]
    bias[0, 0] = 0.0
    bias[0, 1] = 0.0
    for p in range(1, NP):
        par = pi_[p, _P_PARENT]
        k = pi_[p, _P_ANGLE]
        ex = w.cth[k]
        ey = w.sth[k]
        if pi_[p, _P_PERP] == 1:
            ex, ey = -ey, ex
        nx = -ey
        ny = ex
        kind = pi_[p, _P_LKIND]
        lc = -1
        dl = 0.0
        ldd = 0.0
        if kind == 0:
            ln = pf[p, 1]
            ld = 0.0
        elif kind == 1:
            f = pi_[p, _P_LIDX]
            ln = pf[p, 0] * fv[f]
            dl = pf[p, 0] * fd[f]
            lc = itr
            ld = dl * u3
            ldd = pf[p, 0] * fdd[f] * u3 * u3
        else:
            cq = pi_[p, _P_LIDX]
            lc = pi_[p, _P_LCOL]
            ln = pf[p, 0] * q[cq]
            dl = pf[p, 0]
            ld = dl * u[cq]
        for a in range(pi_[p, _P_NNEW]):
            c = pi_[p, _P_NZ + MAXNZ + a]
            Jp[p, 0, c] = 0.0
            Jp[p, 1, c] = 0.0
        for a in range(pi_[par, _P_NNZ]):
            c = pi_[par, _P_NZ + a]
            Jp[p, 0, c] = Jp[par, 0, c]
            Jp[p, 1, c] = Jp[par, 1, c]
        for a in range(ai[k, _A_NNZ]):
            c = ai[k, _A_NZ + a]
            g = ln * Ja[k, c]
            Jp[p, 0, c] += g * nx
            Jp[p, 1, c] += g * ny
        if lc >= 0:
            Jp[p, 0, lc] += dl * ex
            Jp[p, 1, lc] += dl * ey
        thd = w.thd[k]
        pos[p, 0] = pos[par, 0] + ln * ex
        pos[p, 1] = pos[par, 1] + ln * ey
        vel[p, 0] = vel[par, 0] + ln * thd * nx + ld * ex
        vel[p, 1] = vel[par, 1] + ln * thd * ny + ld * ey
        tang = ln * thb_[k] + 2.0 * ld * thd
        radl = ldd - ln * thd * thd
        bias[p, 0] = bias[par, 0] + tang * nx + radl * ex
        bias[p, 1] = bias[par, 1] + tang * ny + radl * ey

    # M_r (lower triangle, inside the envelope) and F_r
    M = w.Mr
    F = w.Fr
    env = ft.env
    for i in range(nf):
        F[i] = 0.0
        for j in range(env[i], i + 1):
            M[i, j] = 0.0
    g = ft.sc_f[0]
    mtot = ft.sc_f[4]
    M[r1, r1] = mtot
    M[r2, r2] = mtot
    for b in range(NB):
        p = ft.body_i[b, 0]
        k = ft.body_i[b, 1]
        m = ft.body_f[b, 0]
        npn = pi_[p, _P_NNZ]
        fx = -m * bias[p, 0]
        fy = m * g - m * bias[p, 1]
        F[r1] += fx
        F[r2] += fy
        for a in range(npn):
            ca = pi_[p, _P_NZ + a]
            jx = Jp[p, 0, ca]
            jy = Jp[p, 1, ca]
            F[ca] += jx * fx + jy * fy
            jxa = m * jx
            jya = m * jy
            M[r1, ca] += jxa
            M[r2, ca] += jya
            for bb in range(a, npn):
                cb = pi_[p, _P_NZ + bb]
                M[cb, ca] += jxa * Jp[p, 0, cb] + jya * Jp[p, 1, cb]
        if k >= 0:  # rotational inertia, over the angle's own (fewer) columns
            inertia = ft.body_f[b, 1]
            fth = inertia * thb_[k]
            nk = ai[k, _A_NNZ]
            for a in range(nk):
                ca = ai[k, _A_NZ + a]
                jt = Ja[k, ca]
                F[ca] -= jt * fth
                jta = inertia * jt
                for bb in range(a, nk):
                    cb = ai[k, _A_NZ + bb]
                    M[cb, ca] += jta * Ja[k, cb]

    # wobbling masses (as in assemble)
    for s_ in range(ft.spring_i.shape[0]):
        pp = ft.spring_i[s_, 0]
        pw = ft.spring_i[s_, 1]
        rx = pos[pw, 0] - pos[pp, 0]
        ry = pos[pw, 1] - pos[pp, 1]
        dist = math.sqrt(rx * rx + ry * ry)
        if dist > 1e-15:
            ex = rx / dist
            ey = ry / dist
            sd = ex * (vel[pw, 0] - vel[pp, 0]) + ey * (vel[pw, 1] - vel[pp, 1])
            mag = -(ft.spring_f[s_, 0] * dist * dist * dist + ft.spring_f[s_, 1] * sd)
            _free_point_force(F, Jp, pi_, r1, r2, pw, mag * ex, mag * ey)
            _free_point_force(F, Jp, pi_, r1, r2, pp, -mag * ex, -mag * ey)

    # hand-ball springs
    if ball_on:
        j1x = w.cth[ANGLE_J]
        j1y = w.sth[ANGLE_J]
        bk = ft.sc_f[1]
        bc = ft.sc_f[2]
        fa = -bk * (q[BALL_ALONG] - ft.sc_f[3]) - bc * u[BALL_ALONG]
        fp = -bk * q[BALL_PERP] - bc * u[BALL_PERP]
        fx = fa * j1x - fp * j1y
        fy = fa * j1y + fp * j1x
        _free_point_force(F, Jp, pi_, r1, r2, ft.sc_i[2], fx, fy)
        _free_point_force(F, Jp, pi_, r1, r2, ft.sc_i[3], -fx, -fy)

    # foot-ground contact (as in assemble)
    cpar = ft.contact_par
    for i in range(6):
        w.grf[i, 0] = 0.0
        w.grf[i, 1] = 0.0
        if not contact_on:
            continue
        p = ft.contact_pt[i]
        pen = cpar[i, 0] - pos[p, 1]
        if pen > 0.0 and cpar[i, 1] > 0.0:
            ry = cpar[i, 1] * pen - cpar[i, 2] * pen * vel[p, 1]
            if ry < 0.0:
                ry = 0.0
            xr = x0[i]
            if xr != xr:
                xr = pos[p, 0]
            rx = (-cpar[i, 3] * (pos[p, 0] - xr) - cpar[i, 4] * vel[p, 0]) * ry
            w.grf[i, 0] = rx
            w.grf[i, 1] = ry
            _free_point_force(F, Jp, pi_, r1, r2, p, rx, ry)

    # joint torques: T^T tau (a driven joint's torque acts on q3 through its trunk function)
    for j in range(13):
        col = ft.joint_col[j]
        if col >= 0:
            F[col] += w.tau[j]
        else:
            F[itr] += w.cdrv[J0 + j] * w.tau[j]


@njit(cache=True, error_model="numpy", no_cpython_wrapper=True, no_cfunc_wrapper=True, _nrt=False)
def envelope_cholesky_solve(A, b, env, n, x, dinv):
    """Solve A x = b, A SPD given by its lower triangle inside the row envelopes env (A[i, j] = 0
    for j < env[i]); the factor L overwrites that part of A (a Cholesky factor has no fill
    outside the envelope), dinv [n] receives 1 / L[i, i]. Returns False if A is not positive
    definite."""
    for i in range(n):
        ei = env[i]
        for j in range(ei, i):
            s = A[i, j]
            k0 = ei if ei > env[j] else env[j]
            for k in range(k0, j):
                s -= A[i, k] * A[j, k]
            A[i, j] = s * dinv[j]
        s = A[i, i]
        for k in range(ei, i):
            s -= A[i, k] * A[i, k]
        if not s > 0.0:
            return False
        d = math.sqrt(s)
        A[i, i] = d
        dinv[i] = 1.0 / d
    for i in range(n):
        s = b[i]
        for k in range(env[i], i):
            s -= A[i, k] * x[k]
        x[i] = s * dinv[i]
    for i in range(n - 1, -1, -1):
        xi = x[i] * dinv[i]
        x[i] = xi
        for k in range(env[i], i):
            x[k] -= A[i, k] * xi
    return True


def full_from_free(ft_all, w):
    """(M, F) in full-coordinate order from w after free_system with all-free tables ft_all."""
    n = ft_all.env.shape[0]
    col = ft_all.col_of_state
    low = np.tril(w.Mr[:n, :n])
    low[np.arange(n)[None, :] < ft_all.env[:, None]] = 0.0   # outside the envelope: not written
    Mr = low + low.T - np.diag(np.diag(low))
    return Mr[np.ix_(col, col)], w.Fr[:n][col].copy()
