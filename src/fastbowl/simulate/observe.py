"""The summary observation of a run: the series the score functions and penalties read, sampled
in compiled code (the kinematics and contact forces of each output sample,
free.free_kinematics; no Python loop over the samples).

``observe_summary`` returns a SimulationResult whose summary equals the full observation's
(api._observe) and whose series are the subset listed in SUMMARY_SERIES; the full observation
adds every point, the driving torques, energies and angular momentum.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from fastbowl.bowler import JOINTS
from fastbowl.model import layout as L
from fastbowl.muscles.layout import ANGLES as MUSCLE_ANGLE_ORDER
from fastbowl.simulate import integrator as I
from fastbowl.simulate.free import free_kinematics
from fastbowl.simulate.kernel import NQ, TRUNK, anatomical_angles

#: public points whose position and velocity the summary observation keeps (+ "com")
SUMMARY_POINTS = ("front_ankle", "ball", "bowling_wrist")
_PTS = np.array([dict(L.PUBLIC_POINTS)[p] for p in SUMMARY_POINTS], np.int64)
#: joints whose anatomical angle is reduced to [0, 2 pi) (they follow a trunk function)
_WRAPPED = ("front_hip", "back_hip", "front_shoulder", "bowling_shoulder")
SUMMARY_SERIES = ("time", "q", "u", "grf", "points", "velocities", "joint_angles")


@njit(cache=True, no_cfunc_wrapper=True, _nrt=False)
def sample_states(kd, sim, w, times, ys, x0s, balls, pts, out_q, out_u, out_grf, out_pos, out_vel,
                  out_com, out_ang):
    """Evaluate each output sample i: full q, u [n, NQ]; ground reaction per contact point
    [n, 6, 2]; positions and velocities of points pts [n, len(pts), 2]; COM position and
    velocity [n, 4]; anatomical angles [n, 13] (muscles.layout.ANGLES order, unreduced).

    Each sample needs the kinematics and the contact forces only: the state is set as the
    right-hand side sets it and free.free_kinematics evaluated (free_system's own kinematics and
    contact forces, so every figure equals the right-hand side's bit for bit), without the
    Jacobians, M_r, the torque generators and the solve."""
    nb = kd.body_i.shape[0]
    mtot = 0.0
    for b in range(nb):
        mtot += kd.body_f[b, 0]
    for i in range(times.shape[0]):
        I.set_state(kd, sim, w, times[i], ys[i])
        free_kinematics(kd, w, x0s[i], sim.contact_on)
        anatomical_angles(w)
        for c in range(w.q.shape[0]):
            out_q[i, c] = w.q[c]
            out_u[i, c] = w.u[c]
        for k in range(6):
            out_grf[i, k, 0] = w.grf[k, 0]
            out_grf[i, k, 1] = w.grf[k, 1]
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
        for b in range(nb):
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
        for k in range(13):
            out_ang[i, k] = w.ang[k]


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
        from fastbowl.simulate.api import _evaluate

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
            _evaluate(obs, w, times[i], ys[i], x0, True)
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
    q = np.zeros((k, NQ))
    pos = np.zeros((k, _PTS.size, 2))
    vel = np.zeros((k, _PTS.size, 2))
    com = np.zeros((k, 4))
    sample_states(obs.ft, sim, w, times, ys, np.full((k, 6), np.nan),
                  np.ones(k, np.bool_), _PTS, q, np.zeros((k, NQ)), np.zeros((k, 6, 2)), pos,
                  vel, com, np.zeros((k, 13)))
    return com, pos[:, ib], vel[:, ib]


def observe_summary(model, sim, w, times, ys, x0s, balls, info, mode, y0, obs,
                    with_series: bool = True):
    """Summary, penalty quantities and the SUMMARY_SERIES of a run (see the module docstring)."""
    from fastbowl.simulate.api import SimulationResult, _summary
    from fastbowl.simulate.penalties import penalties

    n = times.size
    q = np.zeros((n, NQ))
    u = np.zeros((n, NQ))
    grf_pts = np.zeros((n, 6, 2))
    pos = np.zeros((n, _PTS.size, 2))
    vel = np.zeros((n, _PTS.size, 2))
    com = np.zeros((n, 4))
    ang = np.zeros((n, 13))
    if n:
        sample_states(obs.ft, sim, w, np.ascontiguousarray(times), ys, x0s,
                      balls, _PTS, q, u, grf_pts, pos, vel, com, ang)
    grf = {f"{foot}_{pt}": grf_pts[:, k] for k, (_, foot, pt) in enumerate(L.CONTACTS)}
    grf["front_total"] = grf["front_toe"] + grf["front_mtp"] + grf["front_heel"]
    grf["back_total"] = grf["back_toe"] + grf["back_mtp"] + grf["back_heel"]
    points = {p: pos[:, k] for k, p in enumerate(SUMMARY_POINTS)}
    velocities = {p: vel[:, k] for k, p in enumerate(SUMMARY_POINTS)}
    points["com"] = com[:, 0:2]
    velocities["com"] = com[:, 2:4]
    angles = {}
    for k, name in enumerate(MUSCLE_ANGLE_ORDER):
        a = ang[:, k]
        angles[name] = a % (2 * math.pi) if name in _WRAPPED else a
    angles = {j: angles[j] for j in JOINTS}
    angles["trunk"] = q[:, TRUNK].copy()
    summary = _summary(model, sim, w, info, times, ys, y0, velocities, grf, mode, obs,
                       compiled_kinematics=True)
    res = SimulationResult(
        time=times, q=q, u=u, points=points, velocities=velocities, grf=grf,
        joint_angles=angles, joint_torques={}, energy={}, angular_momentum=np.zeros(0),
        release_time=info["t_release"], summary=summary, model=model, mode=mode,
        free=tuple(L.COORDS[c] for c in sim.free),
        driven=tuple(L.COORDS[c] for c in sim.driven))
    if n:
        t_end = info["t_release"] if info["t_release"] is not None else info["t_end"]
        summary["penalties"] = penalties(res, t_end)
        summary["penalties_incurred"] = any(v > 0 for v in summary["penalties"].values())
    if not with_series:
        res = SimulationResult(
            time=times[:0], q=q[:0], u=u[:0], points={}, velocities={}, grf={},
            joint_angles={}, joint_torques={}, energy={}, angular_momentum=np.zeros(0),
            release_time=info["t_release"], summary=summary, model=model, mode=mode,
            free=res.free, driven=res.driven)
    return res
