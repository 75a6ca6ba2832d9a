"""Run a simulation of a bowler: set up the state, integrate (compiled), and observe the result.

``simulate(bowler, mode)`` is what the CLI, the studies and the tests call. The integration runs
entirely in compiled code; the observation of the output samples (points, forces, angles,
energies) happens afterwards and does not count towards the integration time.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from fastbowl import __version__
from fastbowl.bowler import JOINTS, TORQUE_JOINTS, Bowler, load_bowler
from fastbowl.errors import InputError
from fastbowl.model import Model, build_model
from fastbowl.model import layout as L
from fastbowl.forces import contact_energy, grip_energy, spring_energy
from fastbowl.simulate import integrator as I
from fastbowl.simulate.kernel import NQ, TRUNK, free_system, free_tables, full_from_free, new_work
from fastbowl.simulate.tableaus import METHODS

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


def _as_bowler(bowler) -> Bowler:
    return bowler if isinstance(bowler, Bowler) else load_bowler(bowler)


def initial_state(model: Model, sim: I.SimConfig, w, obs=None, offsets=None) -> np.ndarray:
    """State vector at t = 0 from the bowler's [initial] table (COM velocity solved for u1, u2).

    ``obs``: the run's _Observer, if it has one (saves building its tables again). ``offsets``:
    float64[N_IC] added to the initial values, in the layout of simulator.IC_NAMES (COM velocity,
    trunk angle and rate, then each torque-driven joint's anatomical angle and rate).
    """
    from fastbowl.simulate.simulator import N_IC

    obs = obs if obs is not None else _Observer(model, sim)
    b = model.bowler
    ini = b["initial"]
    joints = ini.get("joints", {})
    nf = sim.free.shape[0]
    off = np.zeros(N_IC) if offsets is None else np.asarray(offsets, dtype=float)
    y = np.zeros(I.n_states(sim))
    q = np.zeros(NQ)
    u = np.zeros(NQ)
    q[0], q[1] = ini["front_toe"]
    q[TRUNK] = ini["trunk_angle"] + off[2]
    u[TRUNK] = ini["trunk_angular_velocity"] + off[3]
    q[L.CI["ball_along"]] = model.kd.ball_q0
    free = set(int(c) for c in sim.free)
    for j, name in enumerate(TORQUE_JOINTS):
        da, dv = off[4 + 2 * j], off[5 + 2 * j]
        if (da or dv) and L.CI[name] not in free:
            raise InputError(b.path, f"initial.joints.{name}",
                             "an initial-condition offset was given for a driven joint")
    for c in sim.free[L.N_ALWAYS_FREE <= sim.free]:
        name = L.COORDS[c]
        if name not in joints:
            raise InputError(b.path, f"initial.joints.{name}",
                             "missing: this joint is free (torque-driven) and needs an initial angle")
        j = TORQUE_JOINTS.index(name)
        sign = L.ANATOMICAL_TO_Q[name][0]
        q[c] = joints[name]["angle"] + sign * off[4 + 2 * j]
        u[c] = joints[name]["velocity"] + sign * off[5 + 2 * j]
    for a, c in enumerate(sim.free):
        y[a] = q[c]
        y[nf + a] = u[c]
    # COM velocity with u1 = u2 = 0, then translate (every point moves with P1)
    vcom = com_velocity(model, sim, w, 0.0, y, obs)
    vx, vy = ini["com_velocity"]
    y[nf + 0] = vx + off[0] - vcom[0]
    y[nf + 1] = vy + off[1] - vcom[1]
    if sim.muscles_on:
        from fastbowl.muscles.model import initial_cc_angles

        # com_velocity's right-hand side left the anatomical angles and rates at the state in
        # w.ang, w.angvel (its torque generators read them; the CC angles, still 0 here, do not
        # enter them, nor do the root speeds u1, u2 set since): the integration's compiled code,
        # no separate kernel to compile
        c0 = 2 * nf + I.N_IMPULSE
        y[c0:c0 + 12] = initial_cc_angles(w.ang.copy(), w.angvel.copy(), sim.gen, sim.act)
    return y


def com_velocity(model, sim, w, t, y, obs=None):
    obs = obs if obs is not None else _Observer(model, sim)
    _evaluate(obs, w, t, y, np.full(6, np.nan), True)
    kd = model.kd
    v = (kd.body_mass[:, None] * w.vel[kd.body_point]).sum(axis=0) / kd.body_mass.sum()
    return v


def muscle_arrays(bowler: Bowler, activations: dict | None = None, allow_out_of_bounds=False):
    """Packed generator, activation and passive arrays of the bowler's [torque] section.

    ``activations`` ({action: {a0, a1, ts1, tr1, a2, ts2, tr2}}) replaces the file's profiles.
    """
    from fastbowl.muscles.pack import pack_activations, pack_generators, pack_passive

    table = dict(bowler["torque"])
    if activations is not None:
        table["activations"] = activations
    gen = pack_generators(table, bowler.path)
    act = pack_activations(table, bowler.path, allow_out_of_bounds=allow_out_of_bounds)
    pas = pack_passive(table, bowler.path)
    return gen, act, pas


def _cc_activation(bowler: Bowler) -> bool:
    v = bowler["torque"].get("differential_activation_velocity", "contractile")
    if v not in ("joint", "contractile"):
        raise InputError(bowler.path, "torque.differential_activation_velocity",
                         f'must be "joint" or "contractile", got {v!r}')
    return v == "contractile"


def make_config(model: Model, mode: str, torques: np.ndarray | None, contact: bool,
                release: bool = True, muscles: bool | None = None,
                activations: dict | None = None, allow_out_of_bounds: bool = False) -> I.SimConfig:
    driven = [L.CI[n] for n in model.driver_joints]
    free = [c for c in range(NQ) if c not in driven]
    if muscles is None:
        muscles = mode == "torque" and "torque" in model.bowler.data
    if muscles and "torque" not in model.bowler.data:
        raise InputError(model.bowler.path, "torque", "missing table: the torque-driven joints need "
                         "torque generators (or pass joint torques instead)")
    if muscles:
        gen, act, pas = muscle_arrays(model.bowler, activations, allow_out_of_bounds)
        ini = model.bowler["initial"].get("joints", {})
        if "front_mtp" in ini and "front_mtp_rest_q21" not in model.bowler["torque"].get("passive", {}):
            pas[1] = ini["front_mtp"]["angle"]  # the MTP spring holds the initial angle (6.3.2)
    else:
        gen, act, pas = np.zeros((13, 24)), np.zeros((13, 7)), np.zeros(34)
    if torques is None:
        tau_t = np.zeros(1)
        tau_v = np.zeros((1, 13))
    else:
        torques = np.asarray(torques, dtype=float)
        tau_t = np.ascontiguousarray(torques[:, 0])
        tau_v = np.ascontiguousarray(torques[:, 1:14])
    rule, rpar = release_rule(model.bowler)
    return I.SimConfig(np.array(free, np.int64), np.array(driven, np.int64), bool(contact),
                       tau_t, tau_v, rule, rpar, bool(release),
                       12 if muscles else 0, bool(muscles), gen, act, pas,
                       _cc_activation(model.bowler) if muscles else False)


def release_rule(bowler: Bowler) -> tuple[int, np.ndarray]:
    """The bowler's [release] rule as the integrator's data: (rule code, parameters)."""
    rel = bowler["release"]
    par = np.zeros(I.N_RELEASE_PAR)
    rule = rel.get("rule", "shoulder_angle")
    if rule == "landing_distance":
        par[0] = float(rel["landing_distance"])
        par[1] = float(rel.get("ground_height", 0.0))
        par[2] = -float(bowler["gravity"]["g"])
    else:
        par[0] = float(rel["shoulder_angle"])
    return I.RELEASE_RULES[rule], par


# Default error tolerances (docs/simulator.md, "Tolerance"): chosen from the errors measured against
# rtol 1e-11 references on the built-in bowler's reference runs, not the thesis's Kutta-Merson
# setting (rel 1e-7, abs 1e-8): at 1e-5 / 1e-6 the ball speed is within 1e-5 m/s (angle mode) and
# 6e-5 m/s (torque mode, the reference's own uncertainty), the net impulse within 1.3e-4 / 1.5e-3
# N s, for 1/2.7 (angle) and 1/2 (torque) of the right-hand sides.
RTOL = 1e-5
ATOL = 1e-6


def simulate(bowler, mode: str = "torque", *, method: str = "auto", rtol: float = RTOL,
             atol: float = ATOL, output_dt: float = 1e-3, after_release_s: float = 0.0,
             t_max: float | None = None, torques: np.ndarray | None = None, contact: bool = True,
             release: bool = True, y0: np.ndarray | None = None, hmax: float = 1e-3,
             max_steps: int = 2_000_000, observe: bool = True, muscles: bool | None = None,
             activations: dict | None = None, allow_out_of_bounds: bool = False) -> SimulationResult:
    """Simulate from front foot contact to ball release.

    mode: "angle" (every joint driven by its history; reports the torques the motion needs) or
    "torque" (the torque-driven joints free, moved by the torque generators and passive torques
    of the bowler's [torque] section with its activation profiles — or ``activations`` — and/or
    by ``torques``: rows of [t, tau_1..tau_13], Nm in the q-positive sense, linearly
    interpolated). ``muscles=False`` switches the generators off.
    """
    from fastbowl.simulate.simulator import Simulator

    sim = Simulator(bowler, mode, method=method, rtol=rtol, atol=atol, output_dt=output_dt,
                    after_release_s=after_release_s, t_max=t_max, torques=torques,
                    contact=contact, release=release, hmax=hmax, max_steps=max_steps,
                    muscles=muscles, activations=activations,
                    allow_out_of_bounds=allow_out_of_bounds)
    return sim.run(y0=y0, observe="full" if observe else "none")


class _Observer:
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

    @property
    def ft_all(self):
        # built on first use: a run without time series (observe=False) never needs it
        if self._ft_all is None:
            self._ft_all = free_tables(self.kd, np.arange(NQ), np.zeros(0, np.int64))
        return self._ft_all


def _evaluate(obs, w, t, y, x0, ball_on):
    """One right-hand side at the state: leaves w filled (kinematics, contact forces, joint
    torques, anatomical angles) and obs.dydt."""
    y = np.ascontiguousarray(y, dtype=float)
    x0 = np.ascontiguousarray(x0, dtype=float)
    I.rhs(obs.ft, obs.sim, w, float(t), y, x0, bool(ball_on), obs.dydt, 0.0, obs.muscles)


def _sample(obs, sim, w, t, y, x0, ball_on):
    """Evaluate everything at one state; returns (M, F, udot_full, tau_driven) and leaves w filled
    (kinematics at the state, contact forces, joint torques)."""
    _evaluate(obs, w, t, y, x0, ball_on)
    nf = sim.free.shape[0]
    udot = w.adrv.copy()
    udot[sim.free] = obs.dydt[nf:2 * nf]
    for c in sim.driven:
        udot[c] = w.adrv[c] + w.cdrv[c] * udot[TRUNK]
    free_system(obs.ft_all, w, x0, bool(ball_on), sim.contact_on)
    M, F = full_from_free(obs.ft_all, w)
    tau_d = M[sim.driven] @ udot - F[sim.driven]
    return M, F, udot, tau_d


def _observe(model, sim, w, times, ys, x0s, balls, info, mode, y0, full, obs):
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
        Mf, Ff, udot, tau_d = _sample(obs, sim, w, times[i], ys[i], x0s[i], bool(balls[i]))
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

    summary = _summary(model, sim, w, info, times, ys, y0, vel, grf, mode, obs)
    res = SimulationResult(
        time=times, q=q, u=u, points=pts, velocities=vel, grf=grf, joint_angles=angles,
        joint_torques=torques, energy=energy, angular_momentum=hmom,
        release_time=info["t_release"], summary=summary, model=model, mode=mode,
        free=tuple(L.COORDS[c] for c in sim.free), driven=tuple(driven_names))
    if full and n:
        from fastbowl.simulate.penalties import penalties

        t_end = info["t_release"] if info["t_release"] is not None else info["t_end"]
        summary["penalties"] = penalties(res, t_end)
        summary["penalties_incurred"] = any(v > 0 for v in summary["penalties"].values())
        if sim.muscles_on:
            res.activations = _activations(sim, times)
    return res


def _activations(sim, times):
    from fastbowl.muscles.activation import activation_level
    from fastbowl.muscles.layout import ACTIONS

    return {a: np.array([activation_level(float(t), sim.act[i]) for t in times])
            for i, a in enumerate(ACTIONS)}


def _summary(model, sim, w, info, times, ys, y0, vel, grf, mode, obs, compiled_kinematics=False):
    kd = model.kd
    nf = sim.free.shape[0]
    mass = kd.body_mass
    M_tot = mass.sum()
    status = info["status"]
    released = info["t_release"] is not None
    t_end = info["t_release"] if released else info["t_end"]
    y_end = info["y_release"] if released else (ys[-1] if len(ys) else y0)
    # state at FFC and at release (or at the end): COM and ball velocity (one compiled call),
    # impulse (quadrature states)
    from fastbowl.simulate.observe import state_kinematics

    ok = bool(np.all(np.isfinite(y_end)))
    com, p_ball, v_ball = state_kinematics(obs, sim, w, [0.0, t_end], [y0, y_end if ok else y0],
                                           compiled_kinematics)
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
    imp_front = y_end[2 * nf: 2 * nf + 2] - y0[2 * nf: 2 * nf + 2]
    imp_back = y_end[2 * nf + 2: 2 * nf + 4] - y0[2 * nf + 2: 2 * nf + 4]
    net = imp_front + imp_back + np.array([0.0, M_tot * kd.gravity * t_end])
    if len(times):
        upto = times <= t_end + 1e-12
        ft = grf["front_total"][upto]
        peak = [float(ft[:, 0].max(initial=0.0)) if abs(ft[:, 0].max(initial=0.0)) >= abs(ft[:, 0].min(initial=0.0)) else float(ft[:, 0].min(initial=0.0)),
                float(ft[:, 1].max(initial=0.0))]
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
        "impulse_Ns": imp_front.tolist(),
        "back_foot_impulse_Ns": imp_back.tolist(),
        "net_impulse_Ns": net.tolist(),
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
