"""Turn a bowler file into the numeric tables the compiled core runs on.

Nothing symbolic: every quantity is a number in a flat array, indexed by the layout in
:mod:`fastbowl.model.layout`. The kernel data is a NamedTuple of arrays that numba accepts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from scipy.interpolate import PPoly, make_interp_spline

from fastbowl.bowler import FRONT_MTP_MODELS, Bowler
from fastbowl.errors import InputError
from fastbowl.model import layout as L
from fastbowl.model.layout import DRIVEN_IN_TORQUE_MODE, JOINTS, N_CONTACT, N_JOINTS
from fastbowl.schema import choice

MAXNZ = 16  # most coordinates any point depends on (checked in build)

#: Anatomical angle A -> joint coordinate q (the table is fastbowl.model.layout's).
ANATOMICAL_TO_Q = L.ANATOMICAL_TO_Q


class KernelData(NamedTuple):
    """Everything the compiled right-hand side reads (all numpy arrays or floats)."""

    ang_parent: np.ndarray   # int64[NA]
    ang_coord: np.ndarray    # int64[NA] (-1: none)
    ang_csign: np.ndarray    # float64[NA]
    ang_func: np.ndarray     # int64[NA] (-1: none)
    ang_fsign: np.ndarray    # float64[NA]
    ang_const: np.ndarray    # float64[NA] rad
    ang_nz: np.ndarray       # int64[NA, MAXNZ] coordinates the angle depends on
    ang_nnz: np.ndarray      # int64[NA]
    pt_parent: np.ndarray    # int64[NP] (-1: root P1)
    pt_angle: np.ndarray     # int64[NP]
    pt_perp: np.ndarray      # int64[NP] 1: along the perpendicular of the angle
    pt_lkind: np.ndarray     # int64[NP] 0 const, 1 function of q3, 2 coordinate
    pt_lidx: np.ndarray      # int64[NP] function or coordinate index
    pt_lscale: np.ndarray    # float64[NP]
    pt_lconst: np.ndarray    # float64[NP] m
    pt_nz: np.ndarray        # int64[NP, MAXNZ]
    pt_nnz: np.ndarray       # int64[NP]
    body_point: np.ndarray   # int64[NB]
    body_angle: np.ndarray   # int64[NB] (-1: particle)
    body_mass: np.ndarray    # float64[NB] kg
    body_inertia: np.ndarray  # float64[NB] kg m^2
    spring_p: np.ndarray     # int64[N_SPRINGS] rigid-side point
    spring_w: np.ndarray     # int64[N_SPRINGS] wobbling-side point
    spring_k: np.ndarray     # float64[N_SPRINGS] N/m^3
    spring_c: np.ndarray     # float64[N_SPRINGS] N s/m
    contact_pt: np.ndarray   # int64[N_CONTACT]
    contact_par: np.ndarray  # float64[N_CONTACT, 5]: natural length, kv, cv, kh, ch
    ball_pt: int
    hand_pt: int             # the grip point on the hand (spring anchor, reaction applied there)
    ball_k: float
    ball_c: float
    ball_q0: float           # rest position of the ball along J1 from the hand end (m)
    f_a0: np.ndarray         # float64[NF]
    f_a: np.ndarray          # float64[NF, NH]
    f_b: np.ndarray          # float64[NF, NH]
    f_omega: np.ndarray      # float64[NF]
    f_offset: np.ndarray     # float64[NF]
    gravity: float
    drv_x: np.ndarray        # float64[N_JOINTS, MAXK] spline breakpoints (s)
    drv_c: np.ndarray        # float64[N_JOINTS, 6, MAXK] piecewise-polynomial coefficients (q-values)
    drv_n: np.ndarray        # int64[N_JOINTS] number of breakpoints (0: no driver)
    drv_func: np.ndarray     # int64[N_JOINTS] function of q3 the driven q also depends on (-1: none)
    drv_fsign: np.ndarray    # float64[N_JOINTS]


@dataclass
class Model:
    """A bowler turned into tables: the kernel data plus names and the bowler it came from."""

    bowler: Bowler
    kd: KernelData
    total_mass: float
    driver_joints: tuple[str, ...]

    @property
    def name(self) -> str:
        return self.bowler.name


def _lengths(b: Bowler) -> dict[str, float]:
    s, w = b["segments"], b["wobbling"]
    v = {
        "la": s["front_toes"]["length"], "lb1": s["front_foot"]["length"],
        "lb2": s["front_foot"]["mtp_heel"], "lc": s["front_shank"]["length"],
        "ld": s["front_thigh"]["length"], "lf": s["front_upper_arm"]["length"],
        "lg": s["front_forearm_hand"]["length"], "lh": s["bowling_upper_arm"]["length"],
        "li": s["bowling_forearm"]["length"], "lj": s["bowling_hand"]["length"],
        "lk": s["back_thigh"]["length"], "ll": s["back_shank"]["length"],
        "lm1": s["back_foot"]["length"], "lm2": s["back_foot"]["mtp_heel"],
        "lx": s["back_toes"]["length"],
        "com_a": s["front_toes"]["com"], "com_b_along": s["front_foot"]["com_along_heel"],
        "com_b_normal": s["front_foot"]["com_normal"], "com_c": s["front_shank"]["com"],
        "com_d": s["front_thigh"]["com"], "com_f": s["front_upper_arm"]["com"],
        "com_g": s["front_forearm_hand"]["com"], "com_h": s["bowling_upper_arm"]["com"],
        "com_i": s["bowling_forearm"]["com"], "com_j": s["bowling_hand"]["com"],
        "com_k": s["back_thigh"]["com"], "com_l": s["back_shank"]["com"],
        "com_m_along": s["back_foot"]["com_along_heel"], "com_m_normal": s["back_foot"]["com_normal"],
        "com_x": s["back_toes"]["com"],
        "lwco": s["front_shank"]["length"] - w["front_shank"]["com"],
        "lwdo": s["front_thigh"]["length"] - w["front_thigh"]["com"],
        "lwko": s["back_thigh"]["length"] - w["back_thigh"]["com"],
        "lwlo": s["back_shank"]["length"] - w["back_shank"]["com"],
        "frac_e": s["trunk_head"]["com"] / s["trunk_head"]["length"],
        "frac_we": w["trunk"]["com"] / w["trunk"]["length"],
        "ball_rest": -(s["bowling_hand"]["length"] - b["ball"]["distance_from_wrist"]),
        "front_triangle": s["front_foot"]["triangle_angle"],
        "back_triangle": s["back_foot"]["triangle_angle"],
    }
    return {k: float(x) for k, x in v.items()}


def _spline(t: np.ndarray, q: np.ndarray, start: tuple[float, float] | None, src: str,
            where: str) -> PPoly:
    """Quintic (cubic, linear for few knots) interpolating spline as a quintic-form PPoly over the
    data range. ``start`` (q', q'' at t[0]) clamps the start; the end then has zero third and
    fourth derivatives (otherwise not-a-knot at both ends)."""
    k = 5 if len(t) >= 6 else (3 if len(t) >= 4 else 1)
    bc = None
    if start is not None and k == 5:
        bc = ([(1, start[0]), (2, start[1])], [(3, 0.0), (4, 0.0)])
    try:
        spl = make_interp_spline(t, q, k=k, bc_type=bc)
    except ValueError as exc:
        raise InputError(src, where, f"cannot fit a spline: {exc}") from None
    pp = PPoly.from_spline(spl)
    # keep only the pieces of non-zero length inside the data range (B-spline end knots repeat)
    keep = (pp.x[:-1] >= t[0] - 1e-12) & (pp.x[:-1] < t[-1] - 1e-12) & (np.diff(pp.x) > 0)
    x = np.append(pp.x[:-1][keep], t[-1])
    c = pp.c[:, keep]
    if c.shape[0] < 6:  # pad lower-degree splines to quintic form
        c = np.vstack([np.zeros((6 - c.shape[0], c.shape[1])), c])
    return PPoly(c, x)


def _start(tab: dict, scale: float = 1.0) -> tuple[float, float] | None:
    if "start_velocity" not in tab:
        return None
    return scale * float(tab["start_velocity"]), scale * float(tab["start_acceleration"])


def _driver_spline(name: str, tab: dict, src: str, trunk_ref=None) -> PPoly:
    """The driver's spline of its joint coordinate minus the trunk-function part (which the
    kernel adds at the simulated trunk angle), or -- ``trunk_ref`` given, for a joint whose
    anatomical angle involves a trunk function -- of the joint coordinate itself along the
    reference trunk angle (the function evaluated at the recorded trunk angle)."""
    t = np.asarray(tab["time"], dtype=float)
    a = np.asarray(tab["angle"], dtype=float)
    sign_a, const, fs = ANATOMICAL_TO_Q[name]
    q = sign_a * a + const
    start = _start(tab, sign_a)
    if fs is not None and trunk_ref is not None:
        fi, fsign = L.FI[fs[0]], fs[1]
        q = q + fsign * trunk_ref.functions(trunk_ref(t))[0][fi]
        if start is not None:
            q30, q3d, q3dd = trunk_ref(t[0]), trunk_ref(t[0], 1), trunk_ref(t[0], 2)
            _, fd, fdd = trunk_ref.functions(q30)
            start = (start[0] + fsign * fd[fi] * q3d,
                     start[1] + fsign * (fdd[fi] * q3d * q3d + fd[fi] * q3dd))
    return _spline(t, q, start, src, f"drivers.{name}")


class _TrunkReference:
    """The recorded trunk angle (``[reference_trunk]``) as a spline, and the trunk functions
    (value, d/dq3, d2/dq3^2: the Fourier series of kernel._trunk_functions, evaluated here in
    numpy; tests/simulate/test_angle_repeats_torque.py compares the two)."""

    def __init__(self, tab: dict, src: str, f_arrays):
        t = np.asarray(tab["time"], dtype=float)
        self._pp = _spline(t, np.asarray(tab["angle"], dtype=float), _start(tab), src,
                           "reference_trunk")
        self._t = (t[0], t[-1])
        self._a0, self._a, self._b, self._w, self._off = f_arrays

    def __call__(self, t, nu: int = 0):
        return self._pp(np.clip(t, *self._t), nu)

    def functions(self, q3):
        """(value, d/dq3, d2/dq3^2), each [function] for a scalar q3 or [function, len(q3)]."""
        x = np.asarray(q3, dtype=float)
        n = np.arange(1, self._a.shape[1] + 1)
        nw = (n[None, :] * self._w[:, None])[..., None]      # [function, harmonic, 1]
        a, b = self._a[..., None], self._b[..., None]
        c, s = np.cos(nw * x.reshape(-1)), np.sin(nw * x.reshape(-1))
        fv = (self._a0 + self._off)[:, None] + (a * c + b * s).sum(1)
        fd = (nw * (b * c - a * s)).sum(1)
        fdd = -(nw * nw * (a * c + b * s)).sum(1)
        if x.ndim == 0:
            return fv[:, 0], fd[:, 0], fdd[:, 0]
        return fv, fd, fdd


def front_mtp_locked(bowler: Bowler) -> bool:
    """``[torque.passive] front_mtp_model = "locked"``: the front MTP is held at its initial
    angle (the limit of its stiff spring, which the thesis used to keep the angle from changing,
    section 6.3.2); "spring" (default) integrates the 95868 Nm/rad spring on the toe."""
    v = choice(bowler.get("torque", {}).get("passive", {}), "front_mtp_model", FRONT_MTP_MODELS,
               bowler.path, "torque.passive", default=FRONT_MTP_MODELS[0])
    return v == "locked"


def _locked_mtp_driver(bowler: Bowler) -> dict:
    q21 = float(bowler["initial"].get("joints", {}).get("front_mtp", {}).get("angle", 0.0))
    a = L.anatomical_angle("front_mtp", q21)  # AABF = pi + q21
    return {"time": [0.0, float(bowler["release"]["max_time"])], "angle": [a, a]}


def build_model(bowler: Bowler, mode: str = "torque") -> Model:
    """Build the kernel tables; ``mode`` only decides which drivers are loaded (angle: all given)."""
    src = bowler.path
    lens = _lengths(bowler)
    NA, NP = len(L.ANGLES), len(L.POINTS)

    ang_parent = np.full(NA, -1, np.int64)
    ang_coord = np.full(NA, -1, np.int64)
    ang_csign = np.zeros(NA)
    ang_func = np.full(NA, -1, np.int64)
    ang_fsign = np.zeros(NA)
    ang_const = np.zeros(NA)
    ang_dep: list[set[int]] = []
    for i, (name, parent, coord, func, const) in enumerate(L.ANGLES):
        dep: set[int] = set()
        if parent is not None:
            ang_parent[i] = L.AI[parent]
            dep |= ang_dep[L.AI[parent]]
        if coord is not None:
            ang_coord[i] = L.CI[coord[0]]
            ang_csign[i] = coord[1]
            dep.add(L.CI[coord[0]])
        if func is not None:
            ang_func[i] = L.FI[func[0]]
            ang_fsign[i] = func[1]
            dep.add(L.CI["trunk"])
        if const is not None:
            ang_const[i] = lens[const]
        ang_dep.append(dep)

    pt_parent = np.full(NP, -1, np.int64)
    pt_angle = np.zeros(NP, np.int64)
    pt_perp = np.zeros(NP, np.int64)
    pt_lkind = np.zeros(NP, np.int64)
    pt_lidx = np.full(NP, -1, np.int64)
    pt_lscale = np.zeros(NP)
    pt_lconst = np.zeros(NP)
    pt_dep: list[set[int]] = []
    for i, (key, _public, parent, angle, perp, spec) in enumerate(L.POINTS):
        if parent is None:  # the root point P1
            pt_dep.append({L.CI["toe_x"], L.CI["toe_y"]})
            continue
        pi_ = L.PI[parent]
        if pi_ >= i:
            raise RuntimeError(f"point {key} defined before its parent {parent}")
        pt_parent[i] = pi_
        pt_angle[i] = L.AI[angle]
        pt_perp[i] = perp
        dep = set(pt_dep[pi_]) | ang_dep[L.AI[angle]]
        kind = spec[0]
        if kind == "const":
            pt_lkind[i] = 0
            pt_lconst[i] = spec[2] * lens[spec[1]]
        elif kind == "func":
            pt_lkind[i] = 1
            pt_lidx[i] = L.FI[spec[1]]
            pt_lscale[i] = spec[2] if isinstance(spec[2], float) else lens[spec[2]]
            dep.add(L.CI["trunk"])
        else:
            pt_lkind[i] = 2
            pt_lidx[i] = L.CI[spec[1]]
            pt_lscale[i] = 1.0
            dep.add(L.CI[spec[1]])
        pt_dep.append(dep)

    def pack(deps):
        nz = np.full((len(deps), MAXNZ), -1, np.int64)
        nnz = np.zeros(len(deps), np.int64)
        for i, d in enumerate(deps):
            if len(d) > MAXNZ:
                raise RuntimeError("MAXNZ too small")
            s = sorted(d)
            nz[i, : len(s)] = s
            nnz[i] = len(s)
        return nz, nnz

    ang_nz, ang_nnz = pack(ang_dep)
    pt_nz, pt_nnz = pack(pt_dep)

    NB = len(L.BODIES)
    body_point = np.zeros(NB, np.int64)
    body_angle = np.full(NB, -1, np.int64)
    body_mass = np.zeros(NB)
    body_inertia = np.zeros(NB)
    for i, (name, table, point, angle) in enumerate(L.BODIES):
        tab = bowler[table] if table == "ball" else bowler[table][name]
        body_point[i] = L.PI[point]
        body_mass[i] = tab["mass"]
        if angle is not None:
            body_angle[i] = L.AI[angle]
            body_inertia[i] = tab["inertia"]

    spring_p = np.array([L.PI[p] for p, _, _ in L.SPRINGS], np.int64)
    spring_w = np.array([L.PI[w] for _, w, _ in L.SPRINGS], np.int64)
    spring_k = np.array([bowler["wobbling"][e]["stiffness"] for _, _, e in L.SPRINGS], float)
    spring_c = np.array([bowler["wobbling"][e]["damping"] for _, _, e in L.SPRINGS], float)

    contact_pt = np.array([L.PI[p] for p, _, _ in L.CONTACTS], np.int64)
    contact_par = np.zeros((N_CONTACT, 5))
    for i, (_, foot, name) in enumerate(L.CONTACTS):
        t = bowler["contact"][foot][name]
        contact_par[i] = (t["natural_length"], t["vertical_stiffness"], t["vertical_damping"],
                          t["horizontal_stiffness"], t["horizontal_damping"])

    ball = bowler["ball"]
    tf = bowler["trunk_functions"]
    NF = len(L.FUNCS)
    NH = max(len(tf[s]["a"]) for s in L.FUNC_SOURCES)
    f_a0 = np.zeros(NF)
    f_a = np.zeros((NF, NH))
    f_b = np.zeros((NF, NH))
    f_omega = np.zeros(NF)
    f_offset = np.array([-math.pi / 2, math.pi / 2, 0, 0, 0, 0])
    for i, s in enumerate(L.FUNC_SOURCES):
        f_a0[i] = tf[s]["a0"]
        n = len(tf[s]["a"])
        f_a[i, :n] = tf[s]["a"]
        f_b[i, :n] = tf[s]["b"]
        f_omega[i] = tf[s]["omega"]

    drivers = bowler.get("drivers", {})
    if mode == "torque":
        names = [n for n in JOINTS if n in drivers and
                 (n in DRIVEN_IN_TORQUE_MODE or drivers[n].get("used_in") == "angle and torque")]
        if front_mtp_locked(bowler) and "front_mtp" not in names:
            drivers = dict(drivers)
            drivers["front_mtp"] = _locked_mtp_driver(bowler)
            names = [n for n in JOINTS if n == "front_mtp" or n in names]
    elif mode == "angle":
        missing = [n for n in JOINTS if n not in drivers]
        if missing:
            raise InputError(src, f"drivers.{missing[0]}",
                             "the angle-driven mode needs a history for every joint "
                             f"(missing: {', '.join(missing)})")
        names = list(JOINTS)
    else:
        raise InputError(None, "mode", f"unknown mode {mode!r} (angle or torque)")
    # a recorded trunk angle: the hips' and shoulders' drivers act on their joint coordinates
    # along it (the motor between the segments the torque generators act on), see
    # docs/bowler-format.md [reference_trunk]
    trunk_ref = None
    if "reference_trunk" in bowler.data:
        trunk_ref = _TrunkReference(bowler["reference_trunk"], src,
                                    (f_a0, f_a, f_b, f_omega, f_offset))
    splines = {n: _driver_spline(n, drivers[n], src, trunk_ref) for n in names}
    MAXK = max([len(p.x) for p in splines.values()] + [2])
    drv_x = np.zeros((N_JOINTS, MAXK))
    drv_c = np.zeros((N_JOINTS, 6, MAXK))
    drv_n = np.zeros(N_JOINTS, np.int64)
    drv_func = np.full(N_JOINTS, -1, np.int64)
    drv_fsign = np.zeros(N_JOINTS)
    for n, pp in splines.items():
        j = JOINTS.index(n)
        m = len(pp.x)
        drv_x[j, :m] = pp.x
        drv_c[j, :, : m - 1] = pp.c
        drv_n[j] = m
        fs = ANATOMICAL_TO_Q[n][2]
        if fs is not None and trunk_ref is None:
            drv_func[j] = L.FI[fs[0]]
            drv_fsign[j] = fs[1]

    kd = KernelData(
        ang_parent, ang_coord, ang_csign, ang_func, ang_fsign, ang_const, ang_nz, ang_nnz,
        pt_parent, pt_angle, pt_perp, pt_lkind, pt_lidx, pt_lscale, pt_lconst, pt_nz, pt_nnz,
        body_point, body_angle, body_mass, body_inertia,
        spring_p, spring_w, spring_k, spring_c, contact_pt, contact_par,
        L.PI["BALL"], L.PI["GRIP"], float(ball["stiffness"]), float(ball["damping"]),
        -(float(bowler["segments"]["bowling_hand"]["length"]) - float(ball["distance_from_wrist"])),
        f_a0, f_a, f_b, f_omega, f_offset, float(bowler["gravity"]["g"]),
        drv_x, drv_c, drv_n, drv_func, drv_fsign,
    )
    return Model(bowler=bowler, kd=kd, total_mass=float(body_mass.sum()), driver_joints=tuple(names))
