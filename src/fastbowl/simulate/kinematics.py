"""The state the compiled core works on, shared by both coordinate paths: the work arrays, the
trunk functions, the drivers of the angle-driven joints and the anatomical angles.

``Work`` holds every scratch array of one simulation (allocated once, reused by every right-hand
side). The trunk functions are the Fourier series of the massless segments' orientations and the
variable lengths in the trunk angle q3 (thesis section 5.6.2); a driven joint follows a quintic
piecewise polynomial in time (plus, for the hips and shoulders, a trunk function).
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
    grf: np.ndarray      # [N_CONTACT, 2] contact forces
    tau: np.ndarray      # [N_JOINTS] joint torques (q-positive sense)
    G: np.ndarray        # [NQ] scratch: F - M a_known (reduce_system), 1 / L_ii (free path)
    x: np.ndarray        # [NQ] scratch: reduced accelerations
    ang: np.ndarray      # [N_JOINTS] anatomical angles, in layout.MUSCLE_ANGLES order
    angvel: np.ndarray   # [N_JOINTS] their rates
    tau9: np.ndarray     # [N_TORQUE_JOINTS] muscle + passive torques on q21..q29
    dcc: np.ndarray      # [N_SEC] d(theta_CC)/dt of the torque generators
    Jar: np.ndarray      # [NA, NQ] angle Jacobians over the reduced columns (free_system: only
                         # the entries in each angle's column list are meaningful). It also
                         # uses Jp, thb, bias, Mr, Fr, G and x, with reduced columns
    gz: np.ndarray       # [5, NQ] implicit grip stage (free.grip_stage): dF_r/du of the ball's
                         # two speeds (rows 0, 1) and M_r^-1 of them (rows 2, 3), reduced columns;
                         # row 4: the wobbling speeds' ESDIRK explicit part r_w by state index
                         # (integrator._step -> free.wobble_stage_system)


def new_work() -> Work:
    return Work(
        np.zeros(NQ), np.zeros(NQ), np.zeros(NQ), np.zeros(NQ),
        np.zeros(NF), np.zeros(NF), np.zeros(NF),
        np.zeros(NA), np.zeros(NA), np.zeros(NA), np.zeros(NA), np.zeros(NA), np.zeros((NA, NQ)),
        np.zeros((NP, 2)), np.zeros((NP, 2)), np.zeros((NP, 2)), np.zeros((NP, 2, NQ)),
        np.zeros((NQ, NQ)), np.zeros(NQ), np.zeros((NQ, NQ)), np.zeros(NQ),
        np.zeros((L.N_CONTACT, 2)), np.zeros(L.N_JOINTS), np.zeros(NQ), np.zeros(NQ),
        np.zeros(L.N_JOINTS), np.zeros(L.N_JOINTS), np.zeros(L.N_TORQUE_JOINTS), np.zeros(L.N_SEC),
        np.zeros((NA, NQ)), np.zeros((5, NQ)),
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
