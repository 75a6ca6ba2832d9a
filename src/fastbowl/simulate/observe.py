"""The observation of a run: the summary (summary.json) and the time series of its output samples.

``observe_full`` evaluates every output sample in Python (every point, driving torques,
energies, angular momentum): ``simulate()``'s result. ``observe_summary`` samples the series the
score functions and penalties read in compiled code (the kinematics and contact forces of each
output sample, free.free_kinematics; no Python loop over the samples); its summary equals the
full observation's and its series are the subset listed in SUMMARY_SERIES.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numba import njit, typeof
from numba.core import types

from fastbowl import __version__
from fastbowl.bowler import JOINTS
from fastbowl.forces import contact_energy, grip_energy, spring_energy
from fastbowl.model import Model
from fastbowl.model import layout as L
from fastbowl.muscles.activation import activation_level
from fastbowl.muscles.layout import ACTIONS
from fastbowl.muscles.layout import ANGLES as MUSCLE_ANGLE_ORDER
from fastbowl.simulate import integrator as I
from fastbowl.simulate.free import free_kinematics
from fastbowl.simulate.jitcache import entry
from fastbowl.simulate.kernel import (NQ, TRUNK, anatomical_angles, free_system, free_tables,
                                      full_from_free)
from fastbowl.simulate.penalties import (WRAPPED, as_dict, penalties, penalty_array, penalty_types,
                                         penalty_values)

STATUS_TEXT = {I.RELEASED: "ok", I.NO_RELEASE: "ok", I.DIVERGED_NONFINITE: "diverged",
               I.DIVERGED_STEP: "diverged", I.DIVERGED_STEPS: "diverged", I.DIVERGED_SOLVE: "diverged"}
STATUS_REASON = {I.RELEASED: "ball released", I.NO_RELEASE: "reached max_time without release",
                 I.DIVERGED_NONFINITE: "non-finite state", I.DIVERGED_STEP: "step size collapsed",
                 I.DIVERGED_STEPS: "too many steps", I.DIVERGED_SOLVE: "mass matrix not positive definite"}


@dataclass
class SimulationResult:
    """Time series and summary of one simulation. Arrays are indexed by output sample.

    time (n,) s from the start (front foot contact); q, u (n, 33) full coordinates/speeds (SI,
    rad); points / velocities: name -> (n, 2) m, m/s (x = run-up direction, y = up); grf:
    "front_toe" ... "back_heel", "front_total", "back_total" -> (n, 2) N; joint_angles:
    anatomical, rad (n,); joint_torques: generalised torque at each joint coordinate, Nm (n,)
    (the driving torque for driven joints); energy: name -> (n,) J.
    """

    time: np.ndarray
    q: np.ndarray
    u: np.ndarray
    points: dict[str, np.ndarray]
    velocities: dict[str, np.ndarray]
    grf: dict[str, np.ndarray]
    joint_angles: dict[str, np.ndarray]
    joint_torques: dict[str, np.ndarray]
    energy: dict[str, np.ndarray]
    angular_momentum: np.ndarray
    release_time: float | None
    summary: dict[str, Any]
    model: Model = field(repr=False)
    mode: str = "torque"
    free: tuple[str, ...] = ()
    driven: tuple[str, ...] = ()
    activations: dict[str, np.ndarray] | None = None


class Observer:
    """Evaluates states for the output on the compiled code the integration already has: the
    right-hand side (free path) for the accelerations, free_system with every coordinate free
    for the full M and F (driving torques, kinetic energy) -- no further JIT compilation.

    In torque mode the right-hand side includes the torque generators and passive torques, so the
    output's joint torques are the net torques that moved the joints."""

    def __init__(self, model, sim):
        self.kd = model.kd
        self.ft = free_tables(model.kd, sim.free, sim.driven)
        self._ft_all = None
        self.sim = sim
        self.muscles = I.muscles_arg(sim)
        self.dydt = np.zeros(I.n_states(sim))
        self.total_mass = float(model.kd.body_mass.sum())
        #: (mass, point) of each body, in body order
        self.body_points = tuple(zip(model.kd.body_mass.tolist(), model.kd.body_point.tolist()))
        #: compiled entry points, resolved on first use (jitcache.entry): the right-hand side
        #: and sample_states, called with this observer's tables and arrays of fixed types
        self._rhs = None
        self._sample = None

    @property
    def ft_all(self):
        # built on first use: a run without time series (observe=False) never needs it
        if self._ft_all is None:
            self._ft_all = free_tables(self.kd, np.arange(NQ), np.zeros(0, np.int64))
        return self._ft_all


def evaluate(obs, w, t, y, x0, ball_on):
    """One right-hand side at the state: leaves w filled (kinematics, contact forces, joint
    torques, anatomical angles) and obs.dydt."""
    y = np.ascontiguousarray(y, dtype=float)
    x0 = np.ascontiguousarray(x0, dtype=float)
    if y.ndim != 1 or x0.ndim != 1:
        raise ValueError("evaluate: y and x0 must be vectors")
    args = (obs.ft, obs.sim, w, float(t), y, x0, bool(ball_on), obs.dydt, 0.0, obs.muscles)
    if obs._rhs is None:
        obs._rhs = entry(I.rhs, args)
    obs._rhs(*args)


def sample_state(obs, sim, w, t, y, x0, ball_on):
    """Evaluate everything at one state; returns (M, F, udot_full, tau_driven) and leaves w filled
    (kinematics at the state, contact forces, joint torques)."""
    evaluate(obs, w, t, y, x0, ball_on)
    nf = sim.free.shape[0]
    udot = w.adrv.copy()
    udot[sim.free] = obs.dydt[nf:2 * nf]
    for c in sim.driven:
        udot[c] = w.adrv[c] + w.cdrv[c] * udot[TRUNK]
    free_system(obs.ft_all, w, x0, bool(ball_on), sim.contact_on)
    M, F = full_from_free(obs.ft_all, w)
    tau_d = M[sim.driven] @ udot - F[sim.driven]
    return M, F, udot, tau_d


def observe_full(model, sim, w, times, ys, x0s, balls, info, mode, y0, full, obs):
    """The full observation of a run (``Simulator.run(observe="full")``, ``simulate()``): every
    point, the driving torques, energies and angular momentum at each output sample (a Python
    loop over the samples; ``full`` False: the summary only)."""
    kd = model.kd
    n = times.size
    mass = kd.body_mass
    M_tot = mass.sum()
    q = np.zeros((n, NQ))
    u = np.zeros((n, NQ))
    pts = {name: np.zeros((n, 2)) for name, _ in L.PUBLIC_POINTS}
    vel = {name: np.zeros((n, 2)) for name, _ in L.PUBLIC_POINTS}
    pts["com"] = np.zeros((n, 2))
    vel["com"] = np.zeros((n, 2))
    grf = {f"{foot}_{pt}": np.zeros((n, 2)) for _, foot, pt in L.CONTACTS}
    angles = {j: np.zeros(n) for j in JOINTS}
    angles["trunk"] = np.zeros(n)
    torques = {j: np.zeros(n) for j in JOINTS}
    energy = {k: np.zeros(n) for k in ("kinetic", "gravity", "wobbling_springs", "ball_spring",
                                       "contact_springs", "total")}
    hmom = np.zeros(n)
    driven_names = [L.COORDS[c] for c in sim.driven]
    for i in range(n if full else 0):
        Mf, Ff, udot, tau_d = sample_state(obs, sim, w, times[i], ys[i], x0s[i], bool(balls[i]))
        q[i] = w.q
        u[i] = w.u
        for name, p in L.PUBLIC_POINTS:
            pts[name][i] = w.pos[p]
            vel[name][i] = w.vel[p]
        bp = kd.body_point
        pts["com"][i] = (mass[:, None] * w.pos[bp]).sum(0) / M_tot
        vel["com"][i] = (mass[:, None] * w.vel[bp]).sum(0) / M_tot
        for k, (_, foot, pt) in enumerate(L.CONTACTS):
            grf[f"{foot}_{pt}"][i] = w.grf[k]
        fvals = {"ARE": w.fv[L.FI["ARE"]], "ASE": w.fv[L.FI["ASE"]]}
        for j in JOINTS:
            f = L.ANATOMICAL[j][2]
            a = L.anatomical_angle(j, w.q[L.CI[j]], fvals[f] if f else 0.0)
            angles[j][i] = a % (2 * math.pi) if f else a
        angles["trunk"][i] = w.q[TRUNK]
        for j in JOINTS:
            torques[j][i] = w.tau[JOINTS.index(j)]
        for a, c in enumerate(sim.driven):
            torques[L.COORDS[c]][i] = tau_d[a]
        ke = 0.5 * w.u @ Mf @ w.u
        pe = -kd.gravity * (mass * w.pos[bp, 1]).sum()
        ws = 0.0
        for s_ in range(kd.spring_p.shape[0]):
            rx, ry = w.pos[kd.spring_w[s_]] - w.pos[kd.spring_p[s_]]
            ws += spring_energy(kd.spring_k[s_], rx, ry)
        bs = 0.0
        if balls[i]:
            bs = grip_energy(kd.ball_k, kd.ball_q0, w.q[L.CI["ball_along"]], w.q[L.CI["ball_perp"]])
        cs = 0.0
        if sim.contact_on:
            for k in range(L.N_CONTACT):
                cs += contact_energy(kd.contact_par[k, 0], kd.contact_par[k, 1],
                                     w.pos[kd.contact_pt[k], 1])
        energy["kinetic"][i] = ke
        energy["gravity"][i] = pe
        energy["wobbling_springs"][i] = ws
        energy["ball_spring"][i] = bs
        energy["contact_springs"][i] = cs
        energy["total"][i] = ke + pe + ws + bs + cs
        # angular momentum about the whole-body COM (z component)
        rc = pts["com"][i]
        vc = vel["com"][i]
        h = 0.0
        for bidx in range(mass.shape[0]):
            p = bp[bidx]
            dx, dy = w.pos[p] - rc
            dvx, dvy = w.vel[p] - vc
            h += mass[bidx] * (dx * dvy - dy * dvx)
            ka = kd.body_angle[bidx]
            if ka >= 0:
                h += kd.body_inertia[bidx] * w.thd[ka]
        hmom[i] = h
    grf["front_total"] = grf["front_toe"] + grf["front_mtp"] + grf["front_heel"]
    grf["back_total"] = grf["back_toe"] + grf["back_mtp"] + grf["back_heel"]

    summary = run_summary(model, sim, w, info, times, ys, y0, vel, grf, mode, obs)
    res = SimulationResult(
        time=times, q=q, u=u, points=pts, velocities=vel, grf=grf, joint_angles=angles,
        joint_torques=torques, energy=energy, angular_momentum=hmom,
        release_time=info["t_release"], summary=summary, model=model, mode=mode,
        free=tuple(L.COORDS[c] for c in sim.free), driven=tuple(driven_names))
    if full and n:
        t_end = info["t_release"] if info["t_release"] is not None else info["t_end"]
        summary["penalties"] = penalties(res, t_end)
        summary["penalties_incurred"] = any(v > 0 for v in summary["penalties"].values())
        if sim.muscles_on:
            res.activations = _activations(sim, times)
    return res


def _activations(sim, times):
    return {a: np.array([activation_level(float(t), sim.act[i]) for t in times])
            for i, a in enumerate(ACTIONS)}


@njit(cache=True, no_cfunc_wrapper=True, _nrt=False)
def front_peak(times, t_end, ft, out):
    """The summary's peak front-foot force over the samples at t <= t_end into out[2]: the
    horizontal force of largest magnitude (the maximum on a tie), the largest vertical force
    (both from 0: numpy's max(initial=0.0) and min(initial=0.0), NaN propagating)."""
    hi = 0.0
    lo = 0.0
    vy = 0.0
    for i in range(times.shape[0]):
        if not times[i] <= t_end + 1e-12:
            break
        x = ft[i, 0]
        y = ft[i, 1]
        if x != x or hi != hi:
            hi = math.nan
            lo = math.nan
        else:
            hi = x if x > hi else hi
            lo = x if x < lo else lo
        if y != y or vy != vy:
            vy = math.nan
        else:
            vy = y if y > vy else vy
    out[0] = hi if abs(hi) >= abs(lo) else lo
    out[1] = vy


def end_state(info, ys, y0):
    """(t_end, y_end, finite): the summary's last state -- at release, else the last sample."""
    released = info["t_release"] is not None
    t_end = info["t_release"] if released else info["t_end"]
    y_end = info["y_release"] if released else (ys[-1] if len(ys) else y0)
    return t_end, y_end, all(map(math.isfinite, y_end.tolist()))


def run_summary(model, sim, w, info, times, ys, y0, vel, grf, mode, obs, compiled_kinematics=False,
                kinematics=None, end=None):
    """The run's summary.json (without the penalties, which the observations add).

    ``kinematics``: (COM [2, 4], ball position [2, 2], ball velocity [2, 2]) at FFC and at the
    end state (end_state), if the caller has them (observe_summary samples them with the output
    samples); else state_kinematics(compiled_kinematics) evaluates them."""
    kd = model.kd
    nf = sim.free.shape[0]
    M_tot = obs.total_mass
    status = info["status"]
    released = info["t_release"] is not None
    t_end, y_end, ok = end_state(info, ys, y0) if end is None else end
    # state at FFC and at release (or at the end): COM and ball velocity (one compiled call),
    # impulse (quadrature states)
    if kinematics is None:
        kinematics = state_kinematics(obs, sim, w, [0.0, t_end], [y0, y_end if ok else y0],
                                      compiled_kinematics)
    com, p_ball, v_ball = kinematics
    v_ffc = com[0, 2:4]
    if ok:
        v_end, p_ball, v_ball = com[1, 2:4], p_ball[1], v_ball[1]
    else:
        v_end = np.full(2, np.nan)
        v_ball = np.full(2, np.nan)
        p_ball = np.full(2, np.nan)
    ground = float(model.bowler["release"].get("ground_height", 0.0))
    landing = (float(I.landing_distance(p_ball[0], p_ball[1], v_ball[0], v_ball[1], ground,
                                        -kd.gravity)) if released else None)
    # the impulse states: Python floats (the same operations as numpy's on the 2-vectors)
    e = y_end[2 * nf: 2 * nf + 4].tolist()
    s0 = y0[2 * nf: 2 * nf + 4].tolist()
    imp_front = [e[0] - s0[0], e[1] - s0[1]]
    imp_back = [e[2] - s0[2], e[3] - s0[3]]
    net = [imp_front[0] + imp_back[0] + 0.0, imp_front[1] + imp_back[1] + M_tot * kd.gravity * t_end]
    if len(times):
        pk = np.empty(2)
        front_peak(times, t_end, grf["front_total"], pk)
        peak = pk.tolist()
    else:
        peak = [float("nan"), float("nan")]
    speed = float(np.hypot(*v_ball)) if released else None
    return {
        "fastbowl_version": __version__,
        "bowler": model.name,
        "mode": mode,
        "status": STATUS_TEXT[status],
        "status_reason": STATUS_REASON[status],
        "diverged_at_s": None if STATUS_TEXT[status] == "ok" else info["t_end"],
        "released": released,
        "ball_release_speed_mps": speed,
        "ball_release_velocity_mps": v_ball.tolist() if released else None,
        "ball_release_position_m": p_ball.tolist() if released else None,
        "ball_release_angle_deg": (float(np.degrees(np.arctan2(v_ball[1], v_ball[0])))
                                   if released else None),
        "landing_distance_m": landing,
        "release_time_s": info["t_release"],
        "end_time_s": info["t_end"],
        "com_velocity_ffc_mps": v_ffc.tolist(),
        "com_velocity_release_mps": v_end.tolist() if released else None,
        "com_velocity_end_mps": v_end.tolist(),
        "impulse_Ns": imp_front,
        "back_foot_impulse_Ns": imp_back,
        "net_impulse_Ns": net,
        "peak_grf_N": peak,
        "penalties": {},
        "foot_bounces": int(sum(info["bounces"][:3])),
        "rhs_evaluations": info["n_rhs"],
        "steps": info["n_steps"],
        "rejected_steps": info["n_rejected"],
        "integrator": info["method"],
        "wall_time_s": info["wall"],
        "total_mass_kg": float(M_tot),
    }


#: public points whose position and velocity the summary observation keeps (+ "com")
SUMMARY_POINTS = ("front_ankle", "ball", "bowling_wrist")
_PTS = np.array([dict(L.PUBLIC_POINTS)[p] for p in SUMMARY_POINTS], np.int64)
_WRAPPED = WRAPPED
_NAN6 = np.full(6, np.nan)
_ANG_PERM = np.array([MUSCLE_ANGLE_ORDER.index(j) for j in JOINTS], np.int64)
_ANG_WRAP = np.array([j in WRAPPED for j in JOINTS], np.bool_)
_NANG = len(JOINTS) + 1
_ANG_NAMES = JOINTS + ("trunk",)
_GRF_NAMES = tuple(f"{foot}_{pt}" for _, foot, pt in L.CONTACTS) + ("front_total", "back_total")
_TWO_PI = 2.0 * math.pi
SUMMARY_SERIES = ("time", "q", "u", "grf", "points", "velocities", "joint_angles")


@njit(cache=True, no_cpython_wrapper=True, no_cfunc_wrapper=True, _nrt=False)
def _sample_one(kd, sim, w, i, t, y, x0, pts, out_q, out_u, out_grf, out_pos, out_vel, out_com,
                out_ang, mtot, ang_perm, ang_wrap):
    I.set_state(kd, sim, w, t, y)
    free_kinematics(kd, w, x0, sim.contact_on)
    anatomical_angles(w)
    for c in range(w.q.shape[0]):
        out_q[i, c] = w.q[c]
        out_u[i, c] = w.u[c]
    for k in range(6):
        out_grf[i, k, 0] = w.grf[k, 0]
        out_grf[i, k, 1] = w.grf[k, 1]
    for d in range(2):
        # front_total, back_total: (toe + MTP) + heel, as numpy adds the three series
        out_grf[i, 6, d] = w.grf[0, d] + w.grf[1, d] + w.grf[2, d]
        out_grf[i, 7, d] = w.grf[3, d] + w.grf[4, d] + w.grf[5, d]
    for k in range(pts.shape[0]):
        p = pts[k]
        out_pos[i, k, 0] = w.pos[p, 0]
        out_pos[i, k, 1] = w.pos[p, 1]
        out_vel[i, k, 0] = w.vel[p, 0]
        out_vel[i, k, 1] = w.vel[p, 1]
    cx = 0.0
    cy = 0.0
    vx = 0.0
    vy = 0.0
    for b in range(kd.body_i.shape[0]):
        p = kd.body_i[b, 0]
        m = kd.body_f[b, 0]
        cx += m * w.pos[p, 0]
        cy += m * w.pos[p, 1]
        vx += m * w.vel[p, 0]
        vy += m * w.vel[p, 1]
    out_com[i, 0] = cx / mtot
    out_com[i, 1] = cy / mtot
    out_com[i, 2] = vx / mtot
    out_com[i, 3] = vy / mtot
    for k in range(ang_perm.shape[0]):
        a = w.ang[ang_perm[k]]
        out_ang[i, k] = a % _TWO_PI if ang_wrap[k] else a
    out_ang[i, ang_perm.shape[0]] = w.q[TRUNK]


@njit(cache=True, no_cfunc_wrapper=True, _nrt=False)
def sample_states(kd, sim, w, n, times, ys, x0s, extra_t, extra_y, extra_x0, pts, out_q, out_u,
                  out_grf, out_pos, out_vel, out_com, out_ang, ang_perm, ang_wrap):
    """Evaluate output samples i < n (times, ys, x0s: the integrator's Outputs arrays), then
    the k states extra_y [k, ny] at extra_t [k] with contact anchors extra_x0 [6] (NaN: no
    contact history; the summary's FFC and end states) as rows n .. n + k - 1: full q, u [n + k, NQ]; ground
    reaction per contact point, then front_total, back_total [n + k, 8, 2]; positions and
    velocities of points pts [n + k, len(pts), 2]; COM position and velocity [n + k, 4];
    anatomical angles in bowler.JOINTS order (ang_perm: their muscles.layout.ANGLES indices),
    those of WRAPPED reduced to [0, 2 pi), then the trunk angle [n + k, 14].

    Each sample needs the kinematics and the contact forces only: the state is set as the
    right-hand side sets it and free.free_kinematics evaluated (free_system's own kinematics and
    contact forces, so every figure equals the right-hand side's bit for bit), without the
    Jacobians, M_r, the torque generators and the solve."""
    mtot = 0.0
    for b in range(kd.body_i.shape[0]):
        mtot += kd.body_f[b, 0]
    for i in range(n):
        _sample_one(kd, sim, w, i, times[i], ys[i], x0s[i], pts, out_q, out_u, out_grf, out_pos,
                    out_vel, out_com, out_ang, mtot, ang_perm, ang_wrap)
    for j in range(extra_t.shape[0]):
        _sample_one(kd, sim, w, n + j, extra_t[j], extra_y[j], extra_x0, pts, out_q, out_u,
                    out_grf, out_pos, out_vel, out_com, out_ang, mtot, ang_perm, ang_wrap)


def kernel_types(obs, sim, w) -> dict:
    """The argument types the observations call their compiled kernels with (sample_states,
    penalties.penalty_values, front_peak): {dispatcher: argtypes}
    (fastbowl.simulate.precompile)."""
    T = typeof
    a1, a2, a3 = (T(np.zeros((1,) * d)) for d in (1, 2, 3))
    i1 = T(np.zeros(1, np.int64))
    return {
        sample_states: (T(obs.ft), T(sim), T(w), types.int64, a1, a2, a2, a1, a2, a1, i1, a2, a2,
                        a3, a3, a3, a2, a2, i1, T(_ANG_WRAP)),
        penalty_values: penalty_types(),
        front_peak: (a1, types.float64, a2, a1),  # as observe_full calls it
    }


def state_kinematics(obs, sim, w, times, ys, compiled: bool = True):
    """COM [k, 4] (x, y, vx, vy) and ball position and velocity [k, 2] at k states (hand-ball
    springs on, no contact history): what the summary reads at FFC and at release.

    ``compiled``: through sample_states (one compiled call; the summary observation compiles it
    anyway), else one right-hand side per state (the integration's compiled code) and the COM
    summed here in sample_states' order, so both give the same bits; the full observation uses
    the latter and so compiles no sample_states (~2 s of a first ``fastbowl simulate``)."""
    times = np.ascontiguousarray(times, dtype=float)
    ys = np.ascontiguousarray(np.array(ys, dtype=float))
    k = times.size
    ib = SUMMARY_POINTS.index("ball")
    if not compiled:
        kd = obs.ft
        masses = kd.body_f[:, 0].tolist()
        bpts = kd.body_i[:, 0].tolist()
        mtot = 0.0
        for m in masses:
            mtot += m
        com = np.zeros((k, 4))
        pos = np.zeros((k, 2))
        vel = np.zeros((k, 2))
        x0 = np.full(6, np.nan)
        for i in range(k):
            evaluate(obs, w, times[i], ys[i], x0, True)
            wp = w.pos.tolist()
            wv = w.vel.tolist()
            cx = cy = vx = vy = 0.0
            for m, p in zip(masses, bpts):
                cx += m * wp[p][0]
                cy += m * wp[p][1]
                vx += m * wv[p][0]
                vy += m * wv[p][1]
            com[i] = (cx / mtot, cy / mtot, vx / mtot, vy / mtot)
            pos[i] = w.pos[_PTS[ib]]
            vel[i] = w.vel[_PTS[ib]]
        return com, pos, vel
    q = np.empty((k, NQ))
    pos = np.empty((k, _PTS.size, 2))
    vel = np.empty((k, _PTS.size, 2))
    com = np.empty((k, 4))
    sample_states(obs.ft, sim, w, 0, times, ys, np.empty((0, 6)), times, ys, np.full(6, np.nan),
                  _PTS, q, np.empty((k, NQ)), np.empty((k, 8, 2)), pos, vel, com,
                  np.empty((k, _NANG)), _ANG_PERM, _ANG_WRAP)
    return com, pos[:, ib], vel[:, ib]


def observe_summary(model, sim, w, times, ys, x0s, balls, info, mode, y0, obs,
                    with_series: bool = True):
    """Summary, penalty quantities and the SUMMARY_SERIES of a run (see the module docstring)."""
    n = times.size
    # the output samples and, in the same compiled call, the summary's two states (FFC and the
    # end state: hand-ball springs on, no contact history, as state_kinematics evaluates them)
    t_end, y_end, ok = end_state(info, ys, y0)
    m = n + 2
    xt = np.array((0.0, t_end))
    xy = np.empty((2, y0.shape[0]))
    xy[0] = y0
    xy[1] = y_end if ok else y0
    q_ = np.empty((m, NQ))
    u_ = np.empty((m, NQ))
    grf_ = np.empty((m, 8, 2))
    pos_ = np.empty((m, _PTS.size, 2))
    vel_ = np.empty((m, _PTS.size, 2))
    com_ = np.empty((m, 4))
    ang_ = np.empty((m, _NANG))
    args = (obs.ft, sim, w, n, times, ys, x0s, xt, xy, _NAN6, _PTS, q_, u_, grf_, pos_, vel_, com_,
            ang_, _ANG_PERM, _ANG_WRAP)
    if obs._sample is None:
        obs._sample = entry(sample_states, args)
    obs._sample(*args)
    ib = SUMMARY_POINTS.index("ball")
    kin = (com_[n:], pos_[n:, ib], vel_[n:, ib])
    q, u, grf_pts, pos, vel, com, ang = (q_[:n], u_[:n], grf_[:n], pos_[:n], vel_[:n], com_[:n],
                                         ang_[:n])
    grf = {name: grf_pts[:, k] for k, name in enumerate(_GRF_NAMES)}
    points = {p: pos[:, k] for k, p in enumerate(SUMMARY_POINTS)}
    velocities = {p: vel[:, k] for k, p in enumerate(SUMMARY_POINTS)}
    points["com"] = com[:, 0:2]
    velocities["com"] = com[:, 2:4]
    angles = {j: ang[:, k] for k, j in enumerate(_ANG_NAMES)}
    summary = run_summary(model, sim, w, info, times, ys, y0, velocities, grf, mode, obs,
                          kinematics=kin, end=(t_end, y_end, ok))
    res = SimulationResult(
        time=times, q=q, u=u, points=points, velocities=velocities, grf=grf,
        joint_angles=angles, joint_torques={}, energy={}, angular_momentum=np.zeros(0),
        release_time=info["t_release"], summary=summary, model=model, mode=mode,
        free=tuple(L.COORDS[c] for c in sim.free),
        driven=tuple(L.COORDS[c] for c in sim.driven))
    if n:
        pen = penalty_array(times, t_end, grf_, pos_, SUMMARY_POINTS.index("front_ankle"), q_,
                            ang_)
        summary["penalties"] = as_dict(pen)
        summary["penalties_incurred"] = bool((pen > 0).any())
    if not with_series:
        res = SimulationResult(
            time=times[:0], q=q[:0], u=u[:0], points={}, velocities={}, grf={},
            joint_angles={}, joint_torques={}, energy={}, angular_momentum=np.zeros(0),
            release_time=info["t_release"], summary=summary, model=model, mode=mode,
            free=res.free, driven=res.driven)
    return res
