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

import numpy as np

from fastbowl.bowler import TORQUE_JOINTS, Bowler, load_bowler
from fastbowl.errors import InputError
from fastbowl.model import build_model
from fastbowl.model import layout as L
from fastbowl.muscles import torque_surface as TS
from fastbowl.muscles.layout import ACTIONS
from fastbowl.simulate import integrator as I
from fastbowl.simulate.kernel import NQ, new_work
from fastbowl.simulate.observe import observe_summary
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


class Simulator:
    """A bowler's model prepared for many runs (see the module docstring for the run arrays).

    mode "angle" or "torque" and the options are those of ``fastbowl.simulate.simulate``;
    ``performance``: a ``fastbowl process`` folder that drives the angle-driven model and gives
    the initial conditions (``fastbowl simulate --performance``).
    """

    def __init__(self, bowler, mode: str = "torque", *, performance=None, method: str = "auto",
                 rtol: float | None = None, atol: float | None = None, output_dt: float = 1e-3,
                 after_release_s: float = 0.0, t_max: float | None = None,
                 torques: np.ndarray | None = None, contact: bool = True, release: bool = True,
                 hmax: float = 1e-3, max_steps: int = 2_000_000, muscles: bool | None = None,
                 activations: dict | None = None, allow_out_of_bounds: bool = False):
        from fastbowl.simulate import api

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
                            allow_out_of_bounds=allow_out_of_bounds)
        self._prepare()

    # ---- preparation (once) ------------------------------------------------------------------
    def _prepare(self):
        from fastbowl.simulate import api

        o = self.options
        b = self.bowler
        self.model = build_model(b, self.mode)
        self.config = api.make_config(self.model, self.mode, o["torques"], o["contact"],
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
        self.observer = api._Observer(self.model, self.config)
        t_max = float(b["release"]["max_time"] if o["t_max"] is None else o["t_max"])
        rtol = api.RTOL if o["rtol"] is None else float(o["rtol"])
        atol = api.ATOL if o["atol"] is None else float(o["atol"])
        h0 = 1e-5 if self.tableau.adaptive else o["hmax"]
        self.settings = I.Settings(t_max, rtol, atol, float(h0), float(o["hmax"]),
                                   int(o["max_steps"]), float(o["after_release_s"]))
        self.out_t = np.arange(0.0, t_max + 0.5 * o["output_dt"], o["output_dt"])
        ny = I.n_states(self.config)
        self.outputs = I.Outputs(self.out_t, np.zeros((self.out_t.size, ny)),
                                 np.zeros((self.out_t.size, 6)),
                                 np.zeros(self.out_t.size, np.bool_))
        self.scratch = I.integrate_scratch(self.tableau, ny)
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
        from fastbowl.simulate import api

        off = None if initial is None else _array(initial, (N_IC,), "initial")
        return api.initial_state(self.model, self.config, self.work, self.observer, off)

    # ---- a run ---------------------------------------------------------------------------------
    def run(self, *, activations=None, initial=None, trunk_shift=None, contact=None,
            wobbling=None, ball_distance=None, release=None, strength=None, passive=None,
            y0: np.ndarray | None = None, observe: str = "summary"):
        """Integrate from front foot contact to release with this run's parameters.

        Returns a ``SimulationResult``; its ``summary`` is ``fastbowl simulate``'s summary.json.
        """
        from fastbowl.simulate import api

        if observe not in ("full", "summary", "none"):
            raise InputError(None, "observe", f"must be full, summary or none, got {observe!r}")
        sim = self._set_parameters(activations, trunk_shift, contact, wobbling, ball_distance,
                                   release, strength, passive)
        if y0 is None:
            y0 = self.initial_state(initial)
        elif initial is not None:
            raise InputError(None, "initial", "give either y0 or initial offsets, not both")
        y0 = np.ascontiguousarray(y0, dtype=float)
        obs = self.observer
        out = self.outputs
        scr = self.scratch
        t0 = time.perf_counter()
        status, t_end, n_out, n_rhs, n_steps, n_rej, t_rel = I.integrate(
            obs.ft, sim, self.work, self.tableau, y0, self.settings, out, scr, obs.muscles)
        wall = time.perf_counter() - t0
        info = dict(status=int(status), t_end=float(t_end), n_rhs=int(n_rhs),
                    n_steps=int(n_steps), n_rejected=int(n_rej),
                    t_release=None if math.isnan(t_rel) else float(t_rel),
                    y_release=scr.v[7].copy(), bounces=scr.bounces.tolist(), wall=wall,
                    method=self.method)
        times = out.t[:n_out]
        ys = out.y[:n_out].copy()
        x0s = out.x0[:n_out].copy()
        balls = out.ball[:n_out].copy()
        if observe == "full":
            return api._observe(self.model, sim, self.work, times, ys, x0s, balls, info,
                                self.mode, y0, True, obs)
        return observe_summary(self.model, sim, self.work, times, ys, x0s, balls, info,
                               self.mode, y0, obs, with_series=observe == "summary")
