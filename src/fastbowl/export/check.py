"""OpenSim's inverse dynamics on the exported files against fastbowl's torques (docs/opensim.md).

The exported model.osim and motion.mot (coordinates) are loaded in OpenSim, with the foot contact
forces of grf.mot applied as ExternalForces; the generalised speeds and accelerations are
fastbowl's own at each sample (the right-hand side's accelerations mapped onto the OpenSim
coordinates: ``opensim.osim_coordinates``), not differences of the samples. OpenSim's
InverseDynamicsSolver then gives the generalised force on every coordinate, compared with

* every joint: fastbowl's joint torque (generators and passive torques in torque mode; the
  driving torque for a driven joint);
* every wobbling coordinate: the generalised force of the wobbling springs that fastbowl applies
  (the springs are not in the OpenSim model; they act only between a segment and its wobbling
  mass, radially, so they do no work on the other coordinates);
* every ball coordinate: the generalised force of fastbowl's hand-ball grip, from a second solve
  with the grip loads of external_loads.xml left out (the joints and the root are compared with
  all of external_loads.xml applied, as OpenSim's Inverse Dynamics tool applies it: fastbowl
  applies the grip's reaction at the grip point on the hand, not at the ball, so its damping
  part, which is not along the hand-ball line, also loads the bowling arm's joints);
* the root: fastbowl's root coordinates (toe x, y, trunk angle) carry no applied force, so
  OpenSim's generalised forces mapped onto them (J^T tau, J = d(OpenSim coordinates)/d(fastbowl
  coordinates): the hip centre's Jacobian and the extra coordinates' dF/dq3) are residuals.

Each row passes when the RMS difference over the run is <= TOLERANCE of the peak |fastbowl value|
(the root rows: of the peak ground force and of the largest joint torque peak).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from fastbowl.export import opensim as X
from fastbowl.model import layout as L

TOLERANCE = 0.005        # RMS difference / peak, every row (issue 22)
MARKER_TOL_M = 1e-6      # motion.mot's markers against points.csv


def read_mot(path) -> tuple[list[str], np.ndarray, bool]:
    """(columns, data, in_degrees) of a .mot / .sto version 1 file."""
    lines = Path(path).read_text().splitlines()
    end = next(i for i, ln in enumerate(lines) if ln.strip() == "endheader")
    deg = any(ln.strip() == "inDegrees=yes" for ln in lines[:end])
    cols = lines[end + 1].split("\t")
    data = np.loadtxt(lines[end + 2:], ndmin=2)
    return cols, data, deg


def _uindex(osim, model, state):
    """OpenSim coordinate name -> index in the state's q and u (one mobility per coordinate)."""
    cs = model.getCoordinateSet()
    idx = {}
    for k in range(cs.getSize()):
        c = cs.get(k)
        s = osim.State(state)
        s.setU(osim.Vector(s.getNU(), 0.0))
        c.setSpeedValue(s, 1.0)
        u = np.array([s.getU().get(i) for i in range(s.getNU())])
        idx[c.getName()] = int(np.argmax(np.abs(u)))
    return idx


def _vec(osim, x):
    v = osim.Vector(len(x), 0.0)
    for i, a in enumerate(x):
        v.set(i, float(a))
    return v


def solve(d, folder, grip: bool = True) -> dict:
    """OpenSim's generalised forces and markers on the files in ``folder`` (see module doc):
    the loads of external_loads.xml (``grip`` False: the foot contacts only)."""
    osim = X.require_opensim()
    folder = Path(folder)
    model = osim.Model(str(folder / "model.osim"))
    storage = osim.Storage(str(folder / "grf.mot"))
    el = osim.ExternalLoads(str(folder / "external_loads.xml"), True)
    for g in ([] if grip else X.GRIP_LOADS):
        el.remove(el.getIndex(g))
    forces = []
    for k in range(el.getSize()):
        ef = el.get(k).clone()
        ef.setDataSource(storage)
        model.addForce(ef)
        forces.append(ef)
    state = model.initSystem()
    idx = _uindex(osim, model, state)
    cols, data, deg = read_mot(folder / "motion.mot")
    if cols[1:] != list(X.COORDINATES):
        raise ValueError(f"{folder / 'motion.mot'}: unexpected columns")
    q = data[:, 1:].copy()
    if deg:
        rot = [k for k, c in enumerate(X.COORDINATES) if c in X.ROTATIONAL]
        q[:, rot] = np.radians(q[:, rot])
    u, a = X.osim_coordinates(d, 1), X.osim_coordinates(d, 2)
    order = np.array([idx[c] for c in X.COORDINATES])
    nc = len(X.COORDINATES)
    solver = osim.InverseDynamicsSolver(model)
    ms = model.getMarkerSet()
    names = [ms.get(k).getName() for k in range(ms.getSize())]
    tau = np.zeros((d.time.size, nc))
    markers = {nm: np.zeros((d.time.size, 2)) for nm in names}
    com = np.zeros((d.time.size, 2))
    for i, t in enumerate(d.time):
        qq, uu, aa = np.zeros(nc), np.zeros(nc), np.zeros(nc)
        qq[order], uu[order], aa[order] = q[i], u[i], a[i]
        state.setTime(float(t))
        state.setQ(_vec(osim, qq))
        state.setU(_vec(osim, uu))
        model.realizeVelocity(state)
        r = solver.solve(state, _vec(osim, aa))
        tau[i] = [r.get(int(j)) for j in order]
        for k, nm in enumerate(names):
            p = ms.get(k).getLocationInGround(state)
            markers[nm][i] = p.get(0), p.get(1)
        c = model.calcMassCenterPosition(state)
        com[i] = c.get(0), c.get(1)
    return {"tau": tau, "markers": markers, "com": com, "q_file": q}


def _row(name, kind, os_, fb, scale=None, unit="N m"):
    diff = os_ - fb
    peak = float(np.max(np.abs(fb))) if scale is None else float(scale)
    rms = float(np.sqrt(np.mean(diff * diff)))
    return {"coordinate": name, "kind": kind, "unit": unit, "peak": peak, "rms_diff": rms,
            "max_diff": float(np.max(np.abs(diff))),
            "rms_percent_of_peak": 100.0 * rms / peak if peak > 0 else float("nan"),
            "ok": bool(rms <= TOLERANCE * peak) if peak > 0 else bool(rms == 0.0)}


def compare(d, folder) -> dict:
    """The check's table (rows) and figures; ``passed`` when every row and the markers pass."""
    res = solve(d, folder)
    tau = res["tau"]
    tau_b = solve(d, folder, grip=False)["tau"]
    ci = {c: k for k, c in enumerate(X.COORDINATES)}
    rows = []
    driven = set(d.driven)
    for j, name in enumerate(L.JOINTS):
        kind = "driving torque" if name in driven else "joint torque"
        rows.append(_row(name, kind, tau[:, ci[name]], d.torques[:, j]))
    for c in L.COORDS[3:L.JOINT0]:
        unit = "N m" if c.endswith("_rot") else "N"
        kind = "grip spring" if c.startswith("ball") else "wobbling spring"
        t_os = tau_b if c.startswith("ball") else tau
        rows.append(_row(c, kind, t_os[:, ci[c]], d.q_internal[:, L.CI[c]], unit=unit))
    # the root, in fastbowl's coordinates: J^T tau minus what fastbowl applies there (the
    # springs' generalised forces; nothing else acts on q1, q2, q3)
    J = X.aux_jacobian(d)
    tq = np.einsum("npq,np->nq", J, tau)
    full = d.q_internal - d.q_grip      # the wobbling springs' (the grip is applied)
    full[:, L.JOINT0:] = d.torques
    resid = tq - full
    grf_peak = float(np.max(np.abs(d.grf.sum(1))))
    tau_peak = float(np.max(np.abs(d.torques)))
    for c, scale, unit in (("toe_x", grf_peak, "N"), ("toe_y", grf_peak, "N"),
                           ("trunk", tau_peak, "N m")):
        rows.append(_row(c, "root residual", resid[:, L.CI[c]], 0.0 * resid[:, 0], scale, unit))
    mk = max(float(np.max(np.abs(res["markers"][nm] - d.points[nm]))) for nm in res["markers"])
    com = float(np.max(np.abs(res["com"] - d.points["com"]))) if "com" in d.points else None
    # what the springs and the grip do on the joints: fastbowl's own figure and OpenSim's (the
    # second solve, without the grip loads, minus the first)
    internal_on_joints = float(np.max(np.abs(d.q_internal[:, L.JOINT0:])))
    grip_on_trunk = float(np.max(np.abs(d.q_grip[:, L.CI["trunk"]])))
    grip_on_joints_os = float(np.max(np.abs((tau_b - tau)[:, [ci[j] for j in L.JOINTS]])))
    fb_space = float(np.max(np.abs(resid[:, L.JOINT0:])))
    passed = all(r["ok"] for r in rows) and mk <= MARKER_TOL_M and (com is None or com <= MARKER_TOL_M)
    return {"rows": rows, "marker_max_diff_m": mk, "com_max_diff_m": com,
            "root_force_max_N": float(np.max(np.abs(tau[:, 1:3]))),
            "springs_on_joints_max_Nm": internal_on_joints,
            "grip_on_joints_opensim_max_Nm": grip_on_joints_os,
            "grip_on_trunk_max_Nm": grip_on_trunk,
            "joints_in_fastbowl_coordinates_max_diff_Nm": fb_space,
            "samples": int(d.time.size), "tolerance": TOLERANCE, "passed": bool(passed)}


def format_table(c: dict) -> str:
    lines = [f"{'coordinate':<22} {'compared with':<16} {'peak':>10} {'RMS diff':>10} "
             f"{'max diff':>10} {'% of peak':>9}  ok"]
    for r in c["rows"]:
        lines.append(f"{r['coordinate']:<22} {r['kind']:<16} {r['peak']:>10.4g} "
                     f"{r['rms_diff']:>10.3g} {r['max_diff']:>10.3g} "
                     f"{r['rms_percent_of_peak']:>9.2g}  {'yes' if r['ok'] else 'NO'}"
                     f"   [{r['unit']}]")
    lines.append(f"markers from motion.mot vs fastbowl's points: max {c['marker_max_diff_m']:.3g} m "
                 f"(limit {MARKER_TOL_M:g}); whole-body COM: "
                 f"{'-' if c['com_max_diff_m'] is None else format(c['com_max_diff_m'], '.3g')} m")
    lines.append(f"{c['samples']} samples; every row: RMS difference <= "
                 f"{100 * c['tolerance']:g} % of its peak; "
                 f"{'PASSED' if c['passed'] else 'FAILED'}")
    return "\n".join(lines)


def run_id_tool(d, folder) -> dict:
    """OpenSim's InverseDynamicsTool on setup_id.xml (run in ``folder``, as the GUI or
    ``opensim-cmd run-tool`` would): per joint, the RMS difference from fastbowl's torques as %
    of the peak. The tool differentiates motion.mot's samples itself (splines), so these figures
    measure that differentiation at the export's sample interval as much as the mechanics."""
    import contextlib

    osim = X.require_opensim()
    folder = Path(folder).resolve()
    with contextlib.chdir(folder):
        osim.InverseDynamicsTool(str(folder / "setup_id.xml")).run()
    cols, data, _deg = read_mot(folder / "id_results" / "inverse_dynamics.sto")
    if data.shape[0] != d.time.size or np.max(np.abs(data[:, 0] - d.time)) > 1e-6:
        raise ValueError("the tool's output times differ from the export's samples")
    out = {}
    for j, name in enumerate(L.JOINTS):
        col = cols.index(f"{name}_moment")
        fb = d.torques[:, j]
        diff = data[:, col] - fb
        out[name] = 100.0 * float(np.sqrt(np.mean(diff * diff))) / float(np.max(np.abs(fb)))
    out["columns"] = cols[1:]
    return out
