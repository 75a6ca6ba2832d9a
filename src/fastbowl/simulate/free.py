"""The free-coordinate fast path: kinematics, M_r and F_r assembled in the free coordinates.

The hot path of a simulation works in the free coordinates directly. With u_full = T u_free +
known (driven joints prescribed; a driven joint that follows a trunk function also moves with
q3: d q_j / d q3 = cdrv_j), every velocity is v = J T u_free + J u_known and every acceleration
a = (J T) udot_free + (bias + J a_known). So the Jacobians are propagated over the free
("reduced") columns only -- a driven coordinate adds its cdrv to the trunk column -- the known
driven accelerations are folded into the bias accelerations, and M_r = sum m J_r^T J_r +
I j_r^T j_r, F_r = sum J_r^T (m g - m a_bias) - I j_r^T alpha_bias + sum J_r^T f + T^T tau are
assembled at nfree x nfree: (T^T M T, T^T (F - M a_known)) of reduce_system, without the
33-wide intermediate.

Two more savings. The root coordinates q1, q2 (the front toe P1) move every point by the same
amount: their Jacobian columns are (1, 0) and (0, 1) everywhere, so they are not stored; their
rows of M_r are sum m J_r and their forcing the sum of the forces ("floating base"). And the
reduced columns are ordered so that the coordinates with few couplings (wobbling masses, ball)
come first and q1, q2 last: M_r is then nearly "arrowhead" and its Cholesky factor has no fill
outside each row's envelope (first non-zero column), which the solve uses.

The full-coordinate reference path (fastbowl.simulate.reference) stays beside it: the oracle
tests and dynamics.py use it; tests/simulate/test_free_path.py checks the two agree.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from fastbowl.forces.contact import contact_force
from fastbowl.forces.grip import grip_force
from fastbowl.forces.wobbling import spring_force
from fastbowl.model import layout as L
from fastbowl.simulate.kinematics import ANGLE_J, BALL_ALONG, BALL_PERP, J0, NA, NB, NP, NQ, TRUNK
from fastbowl.simulate.linalg import envelope_solve


# column layout of FreeTables.ang_i / pt_i (then MAXNZ columns "nz", then MAXNZ columns "new":
# the columns not already in the parent's list; the hot path reads only "nz": _free_kinematics
# forms the Jacobian rows dense over the free columns)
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
    contact_pt: np.ndarray  # int64[N_CONTACT]
    contact_par: np.ndarray  # float64[N_CONTACT, 5]
    joint_col: np.ndarray   # int64[N_JOINTS] reduced column of each joint coordinate (-1: driven)
    sc_i: np.ndarray        # int64[8]: nfree, reduced column of q3, ball point, grip point,
                            # reduced columns of q1 and q2, state indices of the ball's two
                            # coordinates (along, across the hand)
    sc_f: np.ndarray        # float64[6]: gravity, ball k, ball c, ball rest position, total
                            # mass, ball mass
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
    spring_u: np.ndarray    # int64[NS, 3]: state indices of the wobbling coordinates (rot, along,
                            # perp) the wobbling-side point of each spring moves with (-1: none);
                            # the columns of its damper in the implicit wobbling stage
                            # (wobble_stage_system)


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
    if BALL_ALONG not in sidx or BALL_PERP not in sidx:
        raise ValueError("the ball's coordinates must be free")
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
    joint_col = np.array([col[sidx[J0 + j]] if J0 + j in sidx else -1 for j in range(L.N_JOINTS)], np.int64)
    # the wobbling coordinates (names prefixed by a wobbling body's angle key: wc_rot, wc_along...)
    wob_keys = {b[3] for b in L.BODIES if b[1] == "wobbling"}
    wob = {sidx[c] for c, name in enumerate(L.COORDS) if name.split("_")[0] in wob_keys and c in sidx}
    spring_u = np.full((len(kd.spring_w), 3), -1, np.int64)
    for s_, pw in enumerate(kd.spring_w):
        a = sorted(pt_dep[int(pw)] & wob)
        if len(a) > 3:
            raise RuntimeError("a wobbling-side point moves with more than 3 wobbling coordinates")
        spring_u[s_, :len(a)] = a
        for i in a:    # the damper's block must lie inside M_r's envelope (lower triangle)
            for j in a:
                if col[j] <= col[i] and env[col[i]] > col[j]:
                    raise RuntimeError("a wobbling damper's block lies outside M_r's envelope")
    return FreeTables(
        ang_i, ang_f, pt_i, pt_f,
        np.stack([kd.body_point, kd.body_angle], axis=1).astype(np.int64),
        np.stack([kd.body_mass, kd.body_inertia], axis=1).astype(float),
        np.stack([kd.spring_p, kd.spring_w], axis=1).astype(np.int64),
        np.stack([kd.spring_k, kd.spring_c], axis=1).astype(float),
        np.ascontiguousarray(kd.contact_pt, dtype=np.int64),
        np.ascontiguousarray(kd.contact_par, dtype=float),
        joint_col,
        np.array([nf, col[itr_s], kd.ball_pt, kd.hand_pt, col[sidx[0]], col[sidx[1]],
                  sidx[BALL_ALONG], sidx[BALL_PERP]], np.int64),
        np.array([kd.gravity, kd.ball_k, kd.ball_c, kd.ball_q0, float(kd.body_mass.sum()),
                  float(kd.body_mass[list(kd.body_point).index(kd.ball_pt)])]),
        np.array([col[a] for a in range(nf)], np.int64),
        np.array(env, np.int64),
        kd.f_a0, kd.f_a, kd.f_b, kd.f_omega, kd.f_offset,
        kd.drv_x, kd.drv_c, kd.drv_n, kd.drv_func, kd.drv_fsign,
        spring_u,
    )


@njit(cache=True, inline="always")
def _free_point_force(F, Jp, pt_i, r1, r2, p, fx, fy):
    """Add J_r^T f of a force at point p (the q1, q2 rows r1, r2 take the force itself)."""
    for a in range(pt_i[p, _P_NNZ]):
        c = pt_i[p, _P_NZ + a]
        F[c] += Jp[p, 0, c] * fx + Jp[p, 1, c] * fy
    F[r1] += fx
    F[r2] += fy


@njit(cache=True, inline="always")
def _free_kinematics(ft, w, jac):
    """The angles (th, cth, sth, thd), positions and velocities of free_system into w; with
    ``jac`` (a constant at each call site: the branches fold away) also the Jacobians over the
    free columns (w.Jar, w.Jp) and the bias accelerations (w.thb, w.bias) that M_r and F_r are
    assembled from. The same operations, in the same order, either way.

    The Jacobian rows are dense over the nf free columns (fixed-length loops: copy the parent's
    row, add ln Ja[k] along the normal): the entries outside a row's column list ("nz") stay
    exactly zero, so the listed ones, which M_r, F_r and the point forces read, are the same
    numbers a loop over the lists gives. Point 0's row (the root; q1, q2 are implicit) is zero."""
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
    itr = ft.sc_i[1]
    nf = ft.sc_i[0]
    for k in range(NA):
        p = ai[k, _A_PARENT]
        thb = 0.0
        if p >= 0:
            th = w.th[p]
            thd = w.thd[p]
            if jac:
                thb = thb_[p]
                for c in range(nf):
                    Ja[k, c] = Ja[p, c]
        else:
            th = 0.0
            thd = 0.0
            thb = 0.0
            if jac:
                for c in range(nf):
                    Ja[k, c] = 0.0
        th += af[k, 2]
        c = ai[k, _A_COORD]
        if c >= 0:
            s = af[k, 0]
            th += s * q[c]
            thd += s * u[c]
            col = ai[k, _A_COL]
            if not jac:
                pass
            elif col >= 0:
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
            if jac:
                Ja[k, itr] += s * fd[f]
                thb += s * fdd[f] * u3 * u3
        w.th[k] = th
        w.cth[k] = math.cos(th)
        w.sth[k] = math.sin(th)
        w.thd[k] = thd
        if jac:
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
    if jac:
        bias[0, 0] = 0.0
        bias[0, 1] = 0.0
        for c in range(nf):
            Jp[0, 0, c] = 0.0
            Jp[0, 1, c] = 0.0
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
        if jac:
            for c in range(nf):
                g = ln * Ja[k, c]
                Jp[p, 0, c] = Jp[par, 0, c] + g * nx
                Jp[p, 1, c] = Jp[par, 1, c] + g * ny
            if lc >= 0:
                Jp[p, 0, lc] += dl * ex
                Jp[p, 1, lc] += dl * ey
        thd = w.thd[k]
        pos[p, 0] = pos[par, 0] + ln * ex
        pos[p, 1] = pos[par, 1] + ln * ey
        vel[p, 0] = vel[par, 0] + ln * thd * nx + ld * ex
        vel[p, 1] = vel[par, 1] + ln * thd * ny + ld * ey
        if jac:
            tang = ln * thb_[k] + 2.0 * ld * thd
            radl = ldd - ln * thd * thd
            bias[p, 0] = bias[par, 0] + tang * nx + radl * ex
            bias[p, 1] = bias[par, 1] + tang * ny + radl * ey



@njit(cache=True, error_model="numpy", no_cfunc_wrapper=True, _nrt=False)
def free_system(ft, w, x0, ball_on, contact_on):
    """Kinematics, M_r and F_r in the free coordinates (after set_state and the joint torques in
    w.tau): pos, vel, th, cth, sth, thd, grf into w; M_r (lower triangle, inside the envelope
    ft.env) into w.Mr and F_r into w.Fr, in reduced column order. Then
    envelope_cholesky_solve(w.Mr, w.Fr, ft.env, nf, w.x, w.G) gives the free accelerations
    (w.x[ft.col_of_state[a]] is that of free coordinate a).

    With tables for all 33 coordinates free (free_tables(kd, range(NQ), [])) this is the full
    M and F of kinematics + assemble, permuted (full_from_free)."""
    _free_kinematics(ft, w, True)
    q = w.q
    u = w.u
    Ja = w.Jar
    thb_ = w.thb
    ai = ft.ang_i
    nf = ft.sc_i[0]
    itr = ft.sc_i[1]
    r1 = ft.sc_i[4]
    r2 = ft.sc_i[5]
    pi_ = ft.pt_i
    Jp = w.Jp
    pos = w.pos
    vel = w.vel
    bias = w.bias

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

    # wobbling masses (fastbowl.forces.wobbling)
    for s_ in range(ft.spring_i.shape[0]):
        pp = ft.spring_i[s_, 0]
        pw = ft.spring_i[s_, 1]
        on, fx, fy = spring_force(ft.spring_f[s_, 0], ft.spring_f[s_, 1],
                                  pos[pw, 0] - pos[pp, 0], pos[pw, 1] - pos[pp, 1],
                                  vel[pw, 0] - vel[pp, 0], vel[pw, 1] - vel[pp, 1])
        if on:
            _free_point_force(F, Jp, pi_, r1, r2, pw, fx, fy)
            _free_point_force(F, Jp, pi_, r1, r2, pp, -fx, -fy)

    # hand-ball springs (fastbowl.forces.grip)
    if ball_on:
        fx, fy = grip_force(ft.sc_f[1], ft.sc_f[2], ft.sc_f[3], q[BALL_ALONG], q[BALL_PERP],
                            u[BALL_ALONG], u[BALL_PERP], w.cth[ANGLE_J], w.sth[ANGLE_J])
        _free_point_force(F, Jp, pi_, r1, r2, ft.sc_i[2], fx, fy)
        _free_point_force(F, Jp, pi_, r1, r2, ft.sc_i[3], -fx, -fy)

    # foot-ground contact (fastbowl.forces.contact): the forces into w.grf, then applied
    if contact_on:
        _contact_forces(ft, w, x0)
        for i in range(L.N_CONTACT):
            if w.grf[i, 0] != 0.0 or w.grf[i, 1] != 0.0:
                _free_point_force(F, Jp, pi_, r1, r2, ft.contact_pt[i], w.grf[i, 0], w.grf[i, 1])
    else:
        for i in range(L.N_CONTACT):
            w.grf[i, 0] = 0.0
            w.grf[i, 1] = 0.0

    # joint torques: T^T tau (a driven joint's torque acts on q3 through its trunk function)
    for j in range(L.N_JOINTS):
        col = ft.joint_col[j]
        if col >= 0:
            F[col] += w.tau[j]
        else:
            F[itr] += w.cdrv[J0 + j] * w.tau[j]



@njit(cache=True, inline="always")
def _contact_forces(ft, w, x0):
    """Each contact point's ground reaction (fastbowl.forces.contact) into w.grf, from the
    kinematics in w and the touchdown positions x0 (0 where the point is not in contact)."""
    cpar = ft.contact_par
    pos = w.pos
    vel = w.vel
    for i in range(L.N_CONTACT):
        w.grf[i, 0] = 0.0
        w.grf[i, 1] = 0.0
        p = ft.contact_pt[i]
        on, rx, ry = contact_force(cpar[i, 0], cpar[i, 1], cpar[i, 2], cpar[i, 3], cpar[i, 4],
                                   pos[p, 0], pos[p, 1], vel[p, 0], vel[p, 1], x0[i])
        if on:
            w.grf[i, 0] = rx
            w.grf[i, 1] = ry


@njit(cache=True, no_cfunc_wrapper=True, _nrt=False)
def free_kinematics(ft, w, x0, contact_on):
    """free_system's kinematics (angles, positions, velocities) and its contact forces into w
    (w.grf; fastbowl.forces.contact), without the Jacobians, M_r and F_r: what an observation of
    the state reads. Equal bit for bit to free_system's (the same code, _free_kinematics)."""
    _free_kinematics(ft, w, False)
    if contact_on:
        _contact_forces(ft, w, x0)
    else:
        for i in range(L.N_CONTACT):
            w.grf[i, 0] = 0.0
            w.grf[i, 1] = 0.0


@njit(cache=True, error_model="numpy", no_cpython_wrapper=True, no_cfunc_wrapper=True, _nrt=False)
def grip_stage(ft, w, ball_on, hg, y, dydt):
    """The implicit stage of the ball's two speeds u_b (IMEX pairs; integrator._step): after
    rhs's solve at a stage whose u_b entries in y hold the explicit part r, replace dy/dt by its
    value at the implicit stage u_b = r + hg du_b/dt.

    F_r is affine in u_b (the grip dampers, -c u_b along and across the hand, and the ball's
    Coriolis acceleration 2 l' theta_J' are its only terms in u_b; M_r does not depend on u), so
    with G = dF_r/du_b (n x 2, exact) and Z = M_r^-1 G (the factor rhs left in w.Mr, w.G) the
    accelerations at u_b = r + d are x + Z d, and the stage equation d = hg (x_b + Z_b d) is a
    2 x 2 linear solve: no iteration. The grip damper (1000 N s/m on the 0.163 kg ball, a real
    mode near -1e4 /s) then no longer limits the explicit table's step.
    """
    nf = ft.sc_i[0]
    r1 = ft.sc_i[4]
    r2 = ft.sc_i[5]
    sa = ft.sc_i[6]
    sp = ft.sc_i[7]
    cs = ft.col_of_state
    ca = cs[sa]
    cp = cs[sp]
    pb = ft.sc_i[2]
    pg = ft.sc_i[3]
    pa = ft.pt_i[pb, _P_PARENT]
    pi_ = ft.pt_i
    m = ft.sc_f[5]
    c = ft.sc_f[2] if ball_on else 0.0
    cj = w.cth[ANGLE_J]
    sj = w.sth[ANGLE_J]
    thd = w.thd[ANGLE_J]
    # -m d(bias)/du: the ball point's Coriolis terms 2 l_scale u thd along n (u_along) and -d
    # (u_perp), d = (cj, sj) along the hand, n = (-sj, cj) across it
    ga = 2.0 * m * thd * ft.pt_f[pa, 0]
    gp = 2.0 * m * thd * ft.pt_f[pb, 0]
    gz = w.gz
    Jp = w.Jp
    for i in range(nf):
        gz[0, i] = 0.0
        gz[1, i] = 0.0
    _free_point_force(gz[0], Jp, pi_, r1, r2, pb, ga * sj - c * cj, -ga * cj - c * sj)
    _free_point_force(gz[1], Jp, pi_, r1, r2, pb, gp * cj + c * sj, gp * sj - c * cj)
    if ball_on:  # the grip point takes minus the damper force
        _free_point_force(gz[0], Jp, pi_, r1, r2, pg, c * cj, c * sj)
        _free_point_force(gz[1], Jp, pi_, r1, r2, pg, -c * sj, c * cj)
    envelope_solve(w.Mr, gz[0], ft.env, nf, gz[2], w.G)
    envelope_solve(w.Mr, gz[1], ft.env, nf, gz[3], w.G)
    a00 = 1.0 - hg * gz[2, ca]
    a01 = -hg * gz[3, ca]
    a10 = -hg * gz[2, cp]
    a11 = 1.0 - hg * gz[3, cp]
    ba = hg * w.x[ca]
    bp = hg * w.x[cp]
    det = a00 * a11 - a01 * a10
    da = (a11 * ba - a01 * bp) / det
    dp = (a00 * bp - a10 * ba) / det
    dydt[sa] = y[nf + sa] + da
    dydt[sp] = y[nf + sp] + dp
    for a in range(nf):
        dydt[nf + a] = w.x[cs[a]] + gz[2, cs[a]] * da + gz[3, cs[a]] * dp


@njit(cache=True, inline="always")
def _radial_row(Jp, pw, a, cs, ex, ey):
    """e . (column of state index a of the wobbling-side point's Jacobian): 0 for a < 0."""
    if a < 0:
        return 0.0
    c = cs[a]
    return ex * Jp[pw, 0, c] + ey * Jp[pw, 1, c]


@njit(cache=True, inline="always")
def _add_lower(M, ci, cj, v):
    if ci >= cj:
        M[ci, cj] += v
    else:
        M[cj, ci] += v


@njit(cache=True, error_model="numpy", no_cpython_wrapper=True, no_cfunc_wrapper=True, _nrt=False)
def wobble_stage_system(ft, w, hg, y, rw):
    """The implicit stage of the wobbling dampers (IMEX pairs; integrator._step), before rhs's
    solve: (M_r, F_r) of free_system at the stage's explicit point Y^E into those of the stage
    equation (M_r + hg C) a = F_r + C (u_w^E - r_w).

    The split: F_r = F_E + F_I with F_I = -C(q) u_w, the wobbling dampers' radial force
    -c (e . v_rel) e as a generalised force, C = sum_s c g_s g_s^T, g_s = e_s^T dP_w/du over the
    (at most three) wobbling coordinates the spring's wobbling-side point moves with
    (ft.spring_u). With zero rest length the rigid segment's rotation moves v_rel across e only,
    so e . v_rel depends on those speeds alone (the trunk's top spring also on u3 through the
    q3-dependent lengths, e . lsr'(e_we - e_e) u3: that small term stays in F_E), and F_I has
    only the wobbling rows: C is block diagonal, 3 x 3 per wobbling mass, inside M_r's envelope.
    F_E(Y^E) = F_r(Y^E) + C u_w^E is evaluated at the explicit stage point; F_I at the implicit
    point u_w^I = r_w + hg a_w, r_w = the ESDIRK combination of the earlier stages (rw, by state
    index) -- a linear stage equation, solved by the one Cholesky solve rhs does anyway.
    Y^E's rows use the explicit table, u_w^I the implicit one, both with row sums c, and the
    stages' slopes are shared: a generalised additive RK whose order conditions are a subset of
    the additive pair's coupling conditions, so the pair keeps its order. The dampers' positions
    rows use u_w^I too (wobble_stage_rates): q_w' = u_w is part of F_I's side of the split.
    """
    nf = ft.sc_i[0]
    cs = ft.col_of_state
    M = w.Mr
    F = w.Fr
    Jp = w.Jp
    pos = w.pos
    su = ft.spring_u
    for s_ in range(ft.spring_i.shape[0]):
        pp = ft.spring_i[s_, 0]
        pw = ft.spring_i[s_, 1]
        rx = pos[pw, 0] - pos[pp, 0]
        ry = pos[pw, 1] - pos[pp, 1]
        dist = math.sqrt(rx * rx + ry * ry)
        if not dist > 1e-15:   # no direction: spring_force gives no force either
            continue
        ex = rx / dist
        ey = ry / dist
        c = ft.spring_f[s_, 1]
        a0 = su[s_, 0]
        a1 = su[s_, 1]
        a2 = su[s_, 2]
        g0 = _radial_row(Jp, pw, a0, cs, ex, ey)
        g1 = _radial_row(Jp, pw, a1, cs, ex, ey)
        g2 = _radial_row(Jp, pw, a2, cs, ex, ey)
        dv = 0.0
        if a0 >= 0:
            dv += g0 * (y[nf + a0] - rw[a0])
        if a1 >= 0:
            dv += g1 * (y[nf + a1] - rw[a1])
        if a2 >= 0:
            dv += g2 * (y[nf + a2] - rw[a2])
        cd = c * dv
        hc = hg * c
        if a0 >= 0:
            c0 = cs[a0]
            F[c0] += g0 * cd
            M[c0, c0] += hc * g0 * g0
            if a1 >= 0:
                _add_lower(M, c0, cs[a1], hc * g0 * g1)
            if a2 >= 0:
                _add_lower(M, c0, cs[a2], hc * g0 * g2)
        if a1 >= 0:
            c1 = cs[a1]
            F[c1] += g1 * cd
            M[c1, c1] += hc * g1 * g1
            if a2 >= 0:
                _add_lower(M, c1, cs[a2], hc * g1 * g2)
        if a2 >= 0:
            c2 = cs[a2]
            F[c2] += g2 * cd
            M[c2, c2] += hc * g2 * g2


@njit(cache=True, no_cpython_wrapper=True, no_cfunc_wrapper=True, _nrt=False)
def wobble_stage_rates(ft, hg, rw, dydt):
    """After the solve (and the grip stage): the wobbling coordinates' position rates at the
    implicit point, q_w' = u_w^I = r_w + hg a_w (wobble_stage_system)."""
    nf = ft.sc_i[0]
    su = ft.spring_u
    for s_ in range(su.shape[0]):
        for j in range(3):
            a = su[s_, j]
            if a >= 0:
                dydt[a] = rw[a] + hg * dydt[nf + a]


def full_from_free(ft_all, w):
    """(M, F) in full-coordinate order from w after free_system with all-free tables ft_all."""
    n = ft_all.env.shape[0]
    col = ft_all.col_of_state
    low = np.tril(w.Mr[:n, :n])
    low[np.arange(n)[None, :] < ft_all.env[:, None]] = 0.0   # outside the envelope: not written
    Mr = low + low.T - np.diag(np.diag(low))
    return Mr[np.ix_(col, col)], w.Fr[:n][col].copy()
