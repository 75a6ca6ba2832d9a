"""The prepared simulator: build a bowler's model once, run it many times.

``Simulator(bowler, mode, **options)`` does everything a run does not change -- loads and
validates the bowler, builds the kernel tables and driver splines, packs the torque generators,
builds the free-coordinate tables, allocates work and output arrays, picks the integrator -- and
``sim.run(...)`` integrates with the per-run changes a study varies, passed as arrays. A
``Simulator`` pickles (it carries the bowler's data and its options, and a worker rebuilds the
tables once on unpickling), so a Dask worker or a process pool builds it once per worker.

Per-run arrays (every argument optional; None is the bowler's own value). This is the one place
their layouts are defined; ``PARAMETER_LAYOUTS`` lists them for tools and docs.

=================  ===============  =========================================================
argument           shape            layout (SI units)
=================  ===============  =========================================================
activations        (13, 7)          rows: fastbowl.muscles.layout.ACTIONS (the 12 generators,
                                    then the bowling-shoulder extensor); columns ACT_COLUMNS
                                    (a0, a1, ts1, tr1, a2, ts2, tr2), s from FFC
initial            (N_IC,)          offsets added to the bowler's [initial] values, IC_NAMES:
                                    COM velocity x, y (m/s), trunk angle (rad), trunk angular
                                    velocity (rad/s), then for each torque-driven joint
                                    (TORQUE_JOINTS) its anatomical angle (rad) and rate
                                    (rad/s); joint offsets must be 0 for driven joints
trunk_shift        (NF, 2)          per trunk function (model.layout.FUNCS): horizontal shift
                                    of its argument (rad of trunk angle: F(q3 - s)) and vertical
                                    shift (the function's unit, rad or m), thesis 8.2.5
contact            (6, 5)           rows model.layout.CONTACTS (front toe, MTP, heel, back
                                    toe, MTP, heel); columns CONTACT_COLUMNS (natural length m,
                                    kv N/m, cv N s/m^2, kh 1/m, ch s/m), absolute values
wobbling           (10, 2)          rows model.layout.SPRINGS order; columns (k N/m^3, c N s/m)
ball_distance      scalar           ball centre's distance from the wrist (m)
release            scalar           the bowler's release rule parameter: the release shoulder
                                    angle AHSE (rad) or the landing distance (m)
strength           (13,)            scale of each generator's maximal torques (ACTIONS order)
passive            (N_PASSIVE,)     packed passive-torque parameters (fastbowl.muscles.pack)
=================  ===============  =========================================================

``observe``: "full" gives every time series (``simulate()``'s result); "summary" gives the
summary with its penalty quantities, and the few series the score functions and penalties read
(time, q, u, the ground reaction per contact point, the front ankle, COM and ball positions and
velocities, the anatomical joint angles and the trunk angle), computed in compiled code without
the Python per-sample loop.
"""

from __future__ import annotations

import math
import time
from typing import NamedTuple

import numpy as np

from fastbowl.bowler import TORQUE_JOINTS, Bowler, load_bowler
from fastbowl.errors import InputError
from fastbowl.model import Model, build_model
from fastbowl.model import layout as L
from fastbowl.muscles import torque_surface as TS
from fastbowl.muscles.layout import ACTIONS
from fastbowl.muscles.model import initial_cc_kernel
from fastbowl.muscles.pack import pack_activations, pack_generators, pack_passive
from fastbowl.simulate import integrator as I
from fastbowl.simulate.jitcache import entry
from fastbowl.simulate.kernel import NQ, TRUNK, new_work
from fastbowl.simulate.observe import Observer, evaluate, observe_full, observe_summary
from fastbowl.simulate.precompile import precompile
from fastbowl.simulate.tableaus import METHODS

ACT_COLUMNS = ("a0", "a1", "ts1", "tr1", "a2", "ts2", "tr2")
CONTACT_COLUMNS = ("natural_length", "vertical_stiffness", "vertical_damping",
                   "horizontal_stiffness", "horizontal_damping")
IC_NAMES = ("com_vx", "com_vy", "trunk_angle", "trunk_angular_velocity") + tuple(
    f"{j}_{k}" for j in TORQUE_JOINTS for k in ("angle", "velocity"))
N_IC = len(IC_NAMES)
N_ACT = len(ACTIONS)
N_FUNCS = len(L.FUNCS)
#: generator-row columns in torque units: scaled together by ``strength``
_TORQUE_COLUMNS = (TS.T0, TS.TMAX, TS.TC, TS.CC, TS.EE, TS.PLO, TS.PHI, TS.YLO, TS.YHI)
_GRIP = L.PI["GRIP"]
_NAN6 = np.full(6, np.nan)   # no contact history (read only)

PARAMETER_LAYOUTS = {
    "activations": ((N_ACT, len(ACT_COLUMNS)), ACTIONS, ACT_COLUMNS),
    "initial": ((N_IC,), IC_NAMES, None),
    "trunk_shift": ((N_FUNCS, 2), L.FUNCS, ("horizontal", "vertical")),
    "contact": ((6, 5), tuple(f"{foot}_{pt}" for _, foot, pt in L.CONTACTS), CONTACT_COLUMNS),
    "wobbling": ((10, 2), None, ("stiffness", "damping")),
    "strength": ((N_ACT,), ACTIONS, None),
}


def _as_bowler(bowler) -> Bowler:
    return bowler if isinstance(bowler, Bowler) else load_bowler(bowler)


def _array(value, shape, name) -> np.ndarray:
    a = np.asarray(value, dtype=float)
    if a.shape != shape:
        raise InputError(None, name, f"must have shape {shape}, got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise InputError(None, name, "must be finite")
    return a


# Default error tolerances (docs/simulator.md, "Tolerance"): chosen from the errors measured against
# rtol 1e-11 references on the built-in bowler's reference runs, not the thesis's Kutta-Merson
# setting (rel 1e-7, abs 1e-8): at 1e-5 / 1e-6 the ball speed is within 1e-5 m/s (angle mode) and
# 6e-5 m/s (torque mode, the reference's own uncertainty), the net impulse within 1.3e-4 / 1.5e-3
# N s, for 1/2.7 (angle) and 1/2 (torque) of the right-hand sides.
RTOL = 1e-5
ATOL = 1e-6
#: Step-size control (integrator.Settings.beta; 0 is the elementary controller): PI control,
#: measured by bench/grip_accuracy.py (docs/simulator.md, "Step control")
BETA = 0.04



class InitialTable(NamedTuple):
    """The bowler's initial state as the state vector, and where each initial-condition offset
    (IC_NAMES) goes in it: built once per Simulator (initial_table), applied per run."""

    y: np.ndarray        # the state from the bowler's [initial] table, before the COM velocity
    at: np.ndarray       # int64[k] state index of each offset in `which`
    which: np.ndarray    # int64[k] offset (IC_NAMES index) added there
    sign: np.ndarray     # float64[k] its sign (the joint's anatomical-to-q sign)
    driven: np.ndarray   # int64[m] offsets of driven joints (must be 0)
    ball: int            # state index of the ball's coordinate along the hand


def initial_table(model: Model, sim: I.SimConfig) -> InitialTable:
    """The InitialTable of a model and configuration (InputError if a free joint has no initial
    angle in the bowler file)."""
    b = model.bowler
    ini = b["initial"]
    joints = ini.get("joints", {})
    nf = sim.free.shape[0]
    sidx = {int(c): a for a, c in enumerate(sim.free)}
    y = np.zeros(I.n_states(sim))
    y[sidx[0]], y[sidx[1]] = ini["front_toe"]
    y[sidx[TRUNK]] = ini["trunk_angle"]
    y[nf + sidx[TRUNK]] = ini["trunk_angular_velocity"]
    at, which, sign = [sidx[TRUNK], nf + sidx[TRUNK]], [2, 3], [1.0, 1.0]
    driven = []
    for j, name in enumerate(TORQUE_JOINTS):
        c = L.CI[name]
        if c not in sidx:
            driven += [4 + 2 * j, 5 + 2 * j]
            continue
        if name not in joints:
            raise InputError(b.path, f"initial.joints.{name}",
                             "missing: this joint is free (torque-driven) and needs an initial angle")
        sg = float(L.ANATOMICAL_TO_Q[name][0])
        y[sidx[c]] = joints[name]["angle"]
        y[nf + sidx[c]] = joints[name]["velocity"]
        at += [sidx[c], nf + sidx[c]]
        which += [4 + 2 * j, 5 + 2 * j]
        sign += [sg, sg]
    return InitialTable(y, np.array(at, np.int64), np.array(which, np.int64), np.array(sign),
                        np.array(driven, np.int64), sidx[L.CI["ball_along"]])


def initial_state(model: Model, sim: I.SimConfig, w, obs=None, offsets=None,
                  table: InitialTable | None = None) -> np.ndarray:
    """State vector at t = 0 from the bowler's [initial] table (COM velocity solved for u1, u2).

    ``obs``: the run's Observer, if it has one (saves building its tables again). ``offsets``:
    float64[N_IC] added to the initial values, in the layout of simulator.IC_NAMES (COM velocity,
    trunk angle and rate, then each torque-driven joint's anatomical angle and rate).
    ``table``: initial_table(model, sim), if the caller keeps one.
    """
    obs = obs if obs is not None else Observer(model, sim)
    tab = table if table is not None else initial_table(model, sim)
    b = model.bowler
    nf = sim.free.shape[0]
    y = tab.y.copy()
    if offsets is not None:
        off = np.asarray(offsets, dtype=float)
        for k in tab.driven:
            if off[k]:
                name = TORQUE_JOINTS[(k - 4) // 2]
                raise InputError(b.path, f"initial.joints.{name}",
                                 "an initial-condition offset was given for a driven joint")
        y[tab.at] = tab.y[tab.at] + tab.sign * off[tab.which]
    else:
        off = np.zeros(N_IC)
    y[tab.ball] = model.kd.ball_q0
    # COM velocity with u1 = u2 = 0, then translate (every point moves with P1)
    vcom = com_velocity(model, sim, w, 0.0, y, obs)
    vx, vy = b["initial"]["com_velocity"]
    y[nf + 0] = vx + off[0] - vcom[0]
    y[nf + 1] = vy + off[1] - vcom[1]
    if sim.muscles_on:
        # com_velocity's right-hand side left the anatomical angles and rates at the state in
        # w.ang, w.angvel (its torque generators read them; the CC angles, still 0 here, do not
        # enter them, nor do the root speeds u1, u2 set since): the integration's compiled code,
        # no separate kernel to compile
        c0 = 2 * nf + I.N_IMPULSE
        initial_cc_kernel(0.0, w.ang, w.angvel, sim.gen, sim.act, y[c0:c0 + L.N_SEC])
    return y


def com_velocity(model, sim, w, t, y, obs=None):
    obs = obs if obs is not None else Observer(model, sim)
    # one right-hand side (compiled for the integration: a first run compiles nothing more)
    evaluate(obs, w, t, y, _NAN6, True)
    # sum_b m_b v_b / M, summed in body order (numpy's axis-0 sum) in Python floats
    wv = w.vel.tolist()
    vx = vy = 0.0
    for m, p in obs.body_points:
        vx += m * wv[p][0]
        vy += m * wv[p][1]
    return np.array((vx / obs.total_mass, vy / obs.total_mass))


def muscle_arrays(bowler: Bowler, activations: dict | None = None, allow_out_of_bounds=False):
    """Packed generator, activation and passive arrays of the bowler's [torque] section.

    ``activations`` ({action: {a0, a1, ts1, tr1, a2, ts2, tr2}}) replaces the file's profiles.
    """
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


class Simulator:
    """A bowler's model prepared for many runs (see the module docstring for the run arrays).

    mode "angle" or "torque" and the options are those of ``fastbowl.simulate.simulate``;
    ``performance``: a ``fastbowl process`` folder that drives the angle-driven model and gives
    the initial conditions (``fastbowl simulate --performance``); ``beta``: the step-size
    controller's (integrator.Settings.beta; None: BETA).
    """

    def __init__(self, bowler, mode: str = "torque", *, performance=None, method: str = "auto",
                 rtol: float | None = None, atol: float | None = None, output_dt: float = 1e-3,
                 after_release_s: float = 0.0, t_max: float | None = None,
                 torques: np.ndarray | None = None, contact: bool = True, release: bool = True,
                 hmax: float = 1e-3, max_steps: int = 2_000_000, muscles: bool | None = None,
                 activations: dict | None = None, allow_out_of_bounds: bool = False,
                 beta: float | None = None):
        b = _as_bowler(bowler)
        if mode not in ("angle", "torque"):
            raise InputError(None, "mode", f"unknown mode {mode!r} (angle or torque)")
        if method != "auto" and method not in METHODS:
            raise InputError(None, "method",
                             f"unknown integrator {method!r} (auto, {', '.join(METHODS)})")
        if performance is not None:
            from fastbowl.simulate.performance_input import bowler_with_performance

            b = bowler_with_performance(b, str(performance))
        self.bowler = b
        self.mode = mode
        self.options = dict(method=method, rtol=rtol, atol=atol, output_dt=output_dt,
                            after_release_s=after_release_s, t_max=t_max, torques=torques,
                            contact=contact, release=release, hmax=hmax, max_steps=max_steps,
                            muscles=muscles, activations=activations,
                            allow_out_of_bounds=allow_out_of_bounds, beta=beta)
        self._prepare()

    # ---- preparation (once) ------------------------------------------------------------------
    def _prepare(self):
        o = self.options
        b = self.bowler
        self.model = build_model(b, self.mode)
        self.config = make_config(self.model, self.mode, o["torques"], o["contact"],
                                      o["release"], o["muscles"], o["activations"],
                                      o["allow_out_of_bounds"])
        method = o["method"]
        if method == "auto":
            # measured (bench/integrators.py, docs/simulator.md): Kutta-Merson is the most
            # accurate per cost on the smooth problems; with the torque generators on, the CC
            # angles are stiff (to ~5e6 /s) and switch (T_theta = 0): the IMEX pair ark436,
            # implicit in the CC angles only, takes ~6x fewer right-hand sides than dopri5
            method = "ark436" if self.config.muscles_on else "kutta_merson"
        self.method = method
        self.tableau = METHODS[method]()
        self.work = new_work()
        self.observer = Observer(self.model, self.config)
        self._initial = initial_table(self.model, self.config)
        t_max = float(b["release"]["max_time"] if o["t_max"] is None else o["t_max"])
        rtol = RTOL if o["rtol"] is None else float(o["rtol"])
        atol = ATOL if o["atol"] is None else float(o["atol"])
        h0 = 1e-5 if self.tableau.adaptive else o["hmax"]
        beta = BETA if o.get("beta") is None else float(o["beta"])
        self.settings = I.Settings(t_max, rtol, atol, float(h0), float(o["hmax"]),
                                   int(o["max_steps"]), float(o["after_release_s"]), beta)
        self.out_t = np.arange(0.0, t_max + 0.5 * o["output_dt"], o["output_dt"])
        ny = I.n_states(self.config)
        self.outputs = I.Outputs(self.out_t, np.zeros((self.out_t.size, ny)),
                                 np.zeros((self.out_t.size, 6)),
                                 np.zeros(self.out_t.size, np.bool_))
        self.scratch = I.integrate_scratch(self.tableau, ny)
        self._integrate = None  # integrate's compiled entry point (jitcache.entry), on first run
        # the bowler's values of everything a run may change (the tables are edited in place
        # per run and reset from these)
        kd = self.model.kd
        self._base = dict(
            contact=kd.contact_par.copy(), spring_k=kd.spring_k.copy(),
            spring_c=kd.spring_c.copy(), ball_q0=float(kd.ball_q0),
            grip=float(kd.pt_lconst[_GRIP]), f_a=kd.f_a.copy(), f_b=kd.f_b.copy(),
            f_offset=kd.f_offset.copy(), act=self.config.act.copy(),
            gen=self.config.gen.copy(), pas=self.config.pas.copy(),
            release_par=self.config.release_par.copy())
        self._lj = float(b["segments"]["bowling_hand"]["length"])
        # the first run after an install: the kernels compiled in parallel, where
        # FASTBOWL_PARALLEL_JIT=1 asks for it (a no-op once cached)
        precompile(self)

    def __getstate__(self):
        return {"bowler": (self.bowler.data, self.bowler.path, self.bowler.name),
                "mode": self.mode, "options": self.options}

    def __setstate__(self, state):
        data, path, name = state["bowler"]
        self.bowler = Bowler(data=data, path=path, name=name)
        self.mode = state["mode"]
        self.options = state["options"]
        self._prepare()

    @property
    def free_joints(self) -> tuple[str, ...]:
        return tuple(L.COORDS[c] for c in self.config.free if c >= L.JOINT0)

    # ---- per-run parameters ------------------------------------------------------------------
    def _set_parameters(self, activations, trunk_shift, contact, wobbling, ball_distance,
                        release, strength, passive):
        """Write the run's parameters into the prepared tables (the bowler's values where None);
        returns the run's SimConfig."""
        base = self._base
        kd = self.model.kd
        obs = self.observer
        tables = [obs.ft] + ([obs._ft_all] if obs._ft_all is not None else [])

        cp = base["contact"] if contact is None else _array(contact, (6, 5), "contact")
        kd.contact_par[:] = cp
        if wobbling is None:
            sk, sc = base["spring_k"], base["spring_c"]
        else:
            wb = _array(wobbling, (kd.spring_k.shape[0], 2), "wobbling")
            sk, sc = wb[:, 0], wb[:, 1]
        kd.spring_k[:] = sk
        kd.spring_c[:] = sc
        if ball_distance is None:
            q0, grip = base["ball_q0"], base["grip"]
        else:
            q0 = -(self._lj - float(ball_distance))
            grip = q0
        # KernelData is a NamedTuple: its scalar ball rest position is replaced, not edited
        if q0 != kd.ball_q0:
            self.model.kd = obs.kd = kd = kd._replace(ball_q0=q0)
        kd.pt_lconst[_GRIP] = grip

        fa, fb, foff = base["f_a"], base["f_b"], base["f_offset"]
        if trunk_shift is None:
            kd.f_a[:] = fa
            kd.f_b[:] = fb
            kd.f_offset[:] = foff
        else:
            sh = _array(trunk_shift, (N_FUNCS, 2), "trunk_shift")
            # F(q3 - h): each harmonic's (a_n, b_n) rotates by n w h
            n = np.arange(1, fa.shape[1] + 1)
            ph = n[None, :] * kd.f_omega[:, None] * sh[:, 0:1]
            c, s = np.cos(ph), np.sin(ph)
            kd.f_a[:] = fa * c - fb * s
            kd.f_b[:] = fa * s + fb * c
            kd.f_offset[:] = foff + sh[:, 1]
        for ft in tables:
            ft.contact_par[:] = kd.contact_par
            ft.spring_f[:, 0] = kd.spring_k
            ft.spring_f[:, 1] = kd.spring_c
            ft.sc_f[3] = q0
            ft.pt_f[_GRIP, 1] = grip
            # f_a, f_b, f_offset are kd's own arrays (shared, already written)

        sim = self.config
        sim.act[:] = base["act"] if activations is None else _array(
            activations, (N_ACT, len(ACT_COLUMNS)), "activations")
        sim.gen[:] = base["gen"]
        if strength is not None:
            sc_ = _array(strength, (N_ACT,), "strength")
            if np.any(sc_ <= 0):
                raise InputError(None, "strength", "scales must be positive")
            for col in _TORQUE_COLUMNS:
                sim.gen[:, col] *= sc_
        sim.pas[:] = base["pas"] if passive is None else _array(passive, base["pas"].shape,
                                                                 "passive")
        sim.release_par[:] = base["release_par"]
        if release is not None:
            sim.release_par[0] = float(release)
        return sim

    def initial_state(self, initial=None) -> np.ndarray:
        """The state vector at FFC with the ``initial`` offsets (IC_NAMES layout)."""
        off = None if initial is None else _array(initial, (N_IC,), "initial")
        return initial_state(self.model, self.config, self.work, self.observer, off,
                             self._initial)

    # ---- a run ---------------------------------------------------------------------------------
    def run(self, *, activations=None, initial=None, trunk_shift=None, contact=None,
            wobbling=None, ball_distance=None, release=None, strength=None, passive=None,
            y0: np.ndarray | None = None, observe: str = "summary"):
        """Integrate from front foot contact to release with this run's parameters.

        Returns a ``SimulationResult``; its ``summary`` is ``fastbowl simulate``'s summary.json.
        """
        if observe not in ("full", "summary", "none"):
            raise InputError(None, "observe", f"must be full, summary or none, got {observe!r}")
        sim = self._set_parameters(activations, trunk_shift, contact, wobbling, ball_distance,
                                   release, strength, passive)
        if y0 is None:
            y0 = self.initial_state(initial)
        elif initial is not None:
            raise InputError(None, "initial", "give either y0 or initial offsets, not both")
        y0 = np.ascontiguousarray(y0, dtype=float)
        if y0.shape != (self.outputs.y.shape[1],):
            raise InputError(None, "y0", f"must have shape ({self.outputs.y.shape[1]},), "
                             f"got {y0.shape}")
        obs = self.observer
        out = self.outputs
        scr = self.scratch
        args = (obs.ft, sim, self.work, self.tableau, y0, self.settings, out, scr, obs.muscles)
        if self._integrate is None:
            self._integrate = entry(I.integrate, args)
        t0 = time.perf_counter()
        status, t_end, n_out, n_rhs, n_steps, n_rej, t_rel = self._integrate(*args)
        wall = time.perf_counter() - t0
        info = dict(status=int(status), t_end=float(t_end), n_rhs=int(n_rhs),
                    n_steps=int(n_steps), n_rejected=int(n_rej),
                    t_release=None if math.isnan(t_rel) else float(t_rel),
                    y_release=scr.v[7].copy(), bounces=scr.bounces.tolist(), wall=wall,
                    method=self.method)
        times = out.t[:n_out]
        if observe == "full":
            return observe_full(self.model, sim, self.work, times, out.y[:n_out].copy(),
                                out.x0[:n_out].copy(), out.ball[:n_out].copy(), info,
                                self.mode, y0, True, obs)
        # the summary observation copies what it keeps: it reads the output buffers in place
        return observe_summary(self.model, sim, self.work, times, out.y[:n_out],
                               out.x0[:n_out], out.ball[:n_out], info, self.mode, y0, obs,
                               with_series=observe == "summary")
