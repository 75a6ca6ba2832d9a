"""A delivery sample by sample, as an exporter needs it: fastbowl's own state, accelerations and
forces at every output sample, with no finite differences.

``delivery_from_run(folder)`` reproduces a run folder (``fastbowl simulate``; or the bowler.toml of
a ``match`` / ``optimise`` / ``determine`` folder, simulated in torque mode) and checks
that the reproduction is the folder's run (points.csv within 1e-6 m). ``delivery(bowler, mode)``
simulates. Both evaluate each output sample with the simulator's own right-hand side
(``observe.sample_state``: the accelerations of all 33 coordinates, the driving torques) and the
full-coordinate kinematics (``reference.kinematics``: every point's position, velocity, bias
acceleration and Jacobian), and the internal forces of the wobbling and hand-ball springs with
the force laws of ``fastbowl.forces``.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from fastbowl.errors import InputError
from fastbowl.model import layout as L

#: the time series of a full run folder (fastbowl.simulate.output.write_run)
RUN_SERIES = ("points.csv", "coordinates.csv", "joint_torques.csv", "grf.csv")
#: how far a reproduced run's points may differ from the folder's points.csv (m); the CSV keeps
#: 10 significant digits (~1e-9 m here)
REPRODUCE_TOL_M = 1e-6


@dataclass
class Delivery:
    """Every output sample of one run, in fastbowl's coordinates (layout.COORDS order)."""

    bowler: object                 # fastbowl.bowler.Bowler
    model: object                  # fastbowl.model.Model (kernel tables as the run used them)
    mode: str
    time: np.ndarray               # (n,) s
    q: np.ndarray                  # (n, 33)
    u: np.ndarray                  # (n, 33)
    udot: np.ndarray               # (n, 33) from the right-hand side
    fv: np.ndarray                 # (n, NF) trunk functions at q3: value
    fd: np.ndarray                 # (n, NF) d/dq3
    fdd: np.ndarray                # (n, NF) d2/dq3^2
    pos: np.ndarray                # (n, NP, 2) every layout point
    vel: np.ndarray                # (n, NP, 2)
    acc: np.ndarray                # (n, NP, 2) J udot + bias
    jac: np.ndarray                # (n, NP, 2, 33) point Jacobians
    theta: np.ndarray              # (n, NA) absolute angles
    grf: np.ndarray                # (n, N_CONTACT, 2) contact forces, N
    grip: np.ndarray               # (n, 2) hand-ball force on the ball (the grip point takes -F)
    ball_on: np.ndarray            # (n,) bool
    torques: np.ndarray            # (n, 13) joint torques as fastbowl reports them (q-positive)
    applied_driven: np.ndarray     # (n, 13) torques applied besides the driving torque (driven)
    q_internal: np.ndarray         # (n, 33) generalised forces of the wobbling and grip springs
    q_grip: np.ndarray             # (n, 33) the grip's part of q_internal
    driven: tuple[str, ...] = ()
    summary: dict = field(default_factory=dict)
    points: dict = field(default_factory=dict)   # public name -> (n, 2), as in points.csv


def delivery(bowler, mode: str = "torque", **options) -> Delivery:
    """Simulate ``bowler`` (a name, path or Bowler) and evaluate every output sample."""
    from fastbowl.simulate.simulator import Simulator

    sim = Simulator(bowler, mode, **options)
    res = sim.run(observe="full")
    return _evaluate(sim, res)


def _evaluate(sim, res) -> Delivery:
    from fastbowl.forces.grip import grip_force
    from fastbowl.forces.wobbling import spring_force
    from fastbowl.simulate import observe
    from fastbowl.simulate.reference import kinematics

    n = res.time.size
    kd = sim.model.kd
    w = sim.work
    cfg = sim.config
    ys = sim.outputs.y[:n].copy()
    x0s = sim.outputs.x0[:n].copy()
    balls = sim.outputs.ball[:n].copy()
    NP, NA, NQ, NF = len(L.POINTS), len(L.ANGLES), L.NQ, len(L.FUNCS)
    out = {k: np.zeros(s) for k, s in dict(
        q=(n, NQ), u=(n, NQ), udot=(n, NQ), fv=(n, NF), fd=(n, NF), fdd=(n, NF),
        pos=(n, NP, 2), vel=(n, NP, 2), acc=(n, NP, 2), jac=(n, NP, 2, NQ), theta=(n, NA),
        grf=(n, L.N_CONTACT, 2), grip=(n, 2), torques=(n, L.N_JOINTS),
        applied_driven=(n, L.N_JOINTS), q_internal=(n, NQ), q_grip=(n, NQ)).items()}
    driven_j = [L.JOINTS.index(L.COORDS[c]) for c in cfg.driven]
    ja = L.AI["j"]
    for i in range(n):
        _M, _F, udot, tau_d = observe.sample_state(sim.observer, cfg, w, res.time[i], ys[i], x0s[i],
                                          bool(balls[i]))
        grf = w.grf.copy()
        tau = w.tau.copy()
        # full-coordinate Jacobians and bias accelerations at this state (kinematics sets only
        # each point's own columns; the free path left its reduced columns in the rest)
        w.Jp[:] = 0.0
        kinematics(kd, w)
        out["q"][i], out["u"][i], out["udot"][i] = w.q, w.u, udot
        out["fv"][i], out["fd"][i], out["fdd"][i] = w.fv, w.fd, w.fdd
        out["pos"][i], out["vel"][i], out["theta"][i] = w.pos, w.vel, w.th
        out["jac"][i] = w.Jp
        out["acc"][i] = np.einsum("pcq,q->pc", w.Jp, udot) + w.bias
        out["grf"][i] = grf
        torques = tau.copy()
        for a, j in enumerate(driven_j):
            out["applied_driven"][i, j] = tau[j]
            torques[j] = tau_d[a]
        out["torques"][i] = torques
        Q = out["q_internal"][i]
        for s in range(kd.spring_p.shape[0]):
            pp, pw = kd.spring_p[s], kd.spring_w[s]
            r = w.pos[pw] - w.pos[pp]
            v = w.vel[pw] - w.vel[pp]
            on, fx, fy = spring_force(kd.spring_k[s], kd.spring_c[s], r[0], r[1], v[0], v[1])
            if on:
                Q += w.Jp[pw, 0] * fx + w.Jp[pw, 1] * fy - w.Jp[pp, 0] * fx - w.Jp[pp, 1] * fy
        if balls[i]:
            th = w.th[ja]
            fx, fy = grip_force(kd.ball_k, kd.ball_c, kd.ball_q0, w.q[L.CI["ball_along"]],
                                w.q[L.CI["ball_perp"]], w.u[L.CI["ball_along"]],
                                w.u[L.CI["ball_perp"]], math.cos(th), math.sin(th))
            out["grip"][i] = fx, fy
            bp, hp = kd.ball_pt, kd.hand_pt
            Qg = w.Jp[bp, 0] * fx + w.Jp[bp, 1] * fy - w.Jp[hp, 0] * fx - w.Jp[hp, 1] * fy
            out["q_grip"][i] = Qg
            Q += Qg
    return Delivery(bowler=sim.bowler, model=sim.model, mode=sim.mode, time=res.time.copy(),
                    ball_on=balls.astype(bool), driven=res.driven, summary=res.summary,
                    points={k: v.copy() for k, v in res.points.items()}, **out)


def _read_points(path: Path):
    try:
        with open(path) as fh:
            header = fh.readline().strip().split(",")
        data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    except (OSError, ValueError) as exc:
        raise InputError(str(path), None, f"cannot read: {exc}") from None
    if not header or header[0] != "time" or data.shape[1] != len(header):
        raise InputError(str(path), "time", "not a points.csv of fastbowl simulate")
    return header, data


def folder_points(folder: Path) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """time and name -> (n, 2) positions of a run folder's points.csv."""
    header, data = _read_points(folder / "points.csv")
    pts = {}
    for k, h in enumerate(header):
        if h.endswith("_x") and not h.endswith("_vx") and f"{h[:-2]}_y" in header:
            pts[h[:-2]] = data[:, [k, header.index(f"{h[:-2]}_y")]]
    return data[:, 0], pts


def delivery_from_run(folder, bowler=None) -> Delivery:
    """The run of an output folder, reproduced (see the module docstring).

    A folder with the time series of ``fastbowl simulate`` is simulated again with its bowler
    (``bowler``; else its bowler.toml; else the bowler its summary.json names), its mode, output
    interval, time after release and integrator, and must match its points.csv within
    REPRODUCE_TOL_M. A folder without them but with a bowler.toml (match, optimise,
    determine) is that bowler in torque mode: what ``fastbowl simulate --bowler DIR/bowler.toml``
    gives.
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise InputError(str(folder), None, "no such run folder")
    has_series = (folder / "points.csv").exists()
    if not has_series:
        bt = Path(bowler) if bowler is not None else folder / "bowler.toml"
        if bowler is None and not bt.exists():
            why = ("holds neither a full run (points.csv, summary.json of fastbowl simulate) "
                   "nor a bowler.toml")
            sj = folder / "study.json"
            if sj.exists() and '"question"' in sj.read_text():
                why = ("is a `fastbowl study` (10.3 question) folder: many runs, no single "
                       "delivery and no bowler.toml; export a bowler with --bowler B --mode M")
            raise InputError(str(folder), None, why)
        return delivery(str(bt), "torque")
    sj = folder / "summary.json"
    try:
        summary = json.loads(sj.read_text())
    except (OSError, ValueError) as exc:
        raise InputError(str(sj), None, f"cannot read: {exc}") from None
    for key in ("mode", "bowler"):
        if key not in summary:
            raise InputError(str(sj), key, "missing")
    if bowler is None:
        bowler = folder / "bowler.toml" if (folder / "bowler.toml").exists() else summary["bowler"]
    t, pts = folder_points(folder)
    if t.size < 2:
        raise InputError(str(folder / "points.csv"), "time", "fewer than two samples")
    dt = float(np.median(np.diff(t)))
    after = 0.0
    if summary.get("released") and summary.get("end_time_s") is not None:
        after = max(0.0, float(summary["end_time_s"]) - float(summary["release_time_s"]))
    opts = dict(output_dt=dt, after_release_s=after)
    if summary.get("integrator"):
        opts["method"] = summary["integrator"]
    d = delivery(str(bowler), summary["mode"], **opts)
    where = str(folder / "points.csv")
    if d.time.size != t.size or np.max(np.abs(d.time - t)) > 1e-9:
        raise InputError(where, "time", f"the run is not reproduced by bowler {bowler} "
                         f"({d.time.size} samples instead of {t.size}); give its bowler with "
                         "--bowler (a run made with --torques/--activations/--performance "
                         "cannot be reproduced: export with --bowler B --mode M instead)")
    worst = max(float(np.max(np.abs(d.points[k] - pts[k]))) for k in pts if k in d.points)
    if worst > REPRODUCE_TOL_M:
        raise InputError(where, None, f"the run is not reproduced by bowler {bowler}: points "
                         f"differ by up to {worst:.3g} m (> {REPRODUCE_TOL_M} m); give its bowler "
                         "with --bowler")
    d.points = pts
    return d
