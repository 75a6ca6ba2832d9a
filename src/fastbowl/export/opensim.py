"""The bowler and its delivery as OpenSim files (docs/opensim.md), built with the opensim API.

The model is a tree rooted at the trunk (OpenSim's X-Y plane, Y up; fastbowl's x, y):

* root: ``trunk``, a massless frame at the hip centre P7 along the trunk angle, on a planar joint
  to ground with coordinates ``trunk`` (= fastbowl's q3), ``hip_centre_x``, ``hip_centre_y``;
* each fastbowl joint a one-coordinate joint named after it, its coordinate fastbowl's joint
  coordinate (q21..q29, AXM, AML, ALK, AGF: the q-positive sense fastbowl's torques are
  reported in), child angle = parent angle + sign * q (layout.ANGLES);
* the variable geometry -- the pelvis and shoulder orientations ARE, ASE and the pelvis,
  shoulder, trunk+head and hip-shoulder lengths, functions of q3 -- as ten extra coordinates
  (``AUX``), each the value of one trunk function times a constant, carried by the joints of
  massless frames (``pelvis``, ``shoulders``, ``head``, ``trunk_wobbling_base``) and of the
  segments hanging from them; each is tied to ``trunk`` by a CoordinateCouplerConstraint (a
  spline of the function, for the GUI's and IK's assembly) and its exact value is in motion.mot;
* the wobbling masses (rotation, offsets along and across their segment) and the ball (offsets
  along and across the hand from its end) on joints with fastbowl's own coordinates;
* markers at fastbowl's named points.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fastbowl.errors import InputError
from fastbowl.model import layout as L

#: the extra coordinates: name -> (trunk function, scale, rotational?); value = scale * F(q3)
AUX = {
    "pelvis_orientation": ("ARE", 1.0, True),
    "front_hip_offset": ("lr", -0.5, False),
    "back_hip_offset": ("lr", 0.5, False),
    "shoulder_orientation": ("ASE", 1.0, True),
    "hip_shoulder_length": ("lsr", 1.0, False),
    "front_shoulder_offset": ("ls", 0.5, False),
    "bowling_shoulder_offset": ("ls", -0.5, False),
    "trunk_head_length": ("le", 1.0, False),
    "trunk_head_com_offset": ("le", "-(1-frac_e)", False),
    "trunk_wobbling_com": ("lsr", "frac_we", False),
}
ROOT = ("trunk", "hip_centre_x", "hip_centre_y")
#: every OpenSim coordinate, in this order in motion.mot
COORDINATES = ROOT + L.JOINTS + L.COORDS[3:L.JOINT0] + tuple(AUX)
ROTATIONAL = {"trunk", *L.JOINTS, "wc_rot", "wd_rot", "we_rot", "wk_rot", "wl_rot",
              "pelvis_orientation", "shoulder_orientation"}

#: contact point -> OpenSim body it is applied to (the MTP points are joint centres)
CONTACT_BODY = {"front_toe": "front_toes", "front_mtp": "front_toes", "front_heel": "front_foot",
                "back_toe": "back_toes", "back_mtp": "back_foot", "back_heel": "back_foot"}
GRIP_LOADS = ("grip_on_ball", "grip_on_hand")
#: the coupler constraints' polynomials: degree and the margin (rad) around the run's trunk range
#: they are fitted over (measured on the matched delivery: within 3e-13 of the functions there)
COUPLER_DEGREE = 16
COUPLER_MARGIN = 0.5


def require_opensim():
    """The opensim module, or an InputError saying how to install it."""
    try:
        import opensim
    except ImportError:
        raise InputError(None, "opensim", "the opensim package is not installed: "
                         "pip install 'fastbowl[opensim]' (opensim 4.6, Python 3.11)") from None
    opensim.Logger.setLevelString("warn")   # its [info] lines would bury fastbowl's output
    opensim.Logger.removeFileSink()          # and no opensim.log in the working directory
    return opensim


def _scale(spec, lens) -> float:
    if isinstance(spec, float):
        return spec
    return {"-(1-frac_e)": -(1.0 - lens["frac_e"]), "frac_we": lens["frac_we"]}[spec]


@dataclass(frozen=True)
class BodySpec:
    """One OpenSim body: its parent, where its joint sits in the parent's frame, the fastbowl
    angle its frame follows, its joint's coordinates and the fastbowl body it carries."""

    name: str
    parent: str
    at: tuple[float, float]          # joint location in the parent frame (m)
    rotation: tuple | None           # (coordinate, slope): child angle = parent + slope * coord
    translation: tuple = ()          # coordinates along the parent frame's X, Y (None: 0)
    mass_of: tuple | None = None     # (table, name) in layout.BODIES, or None: massless
    com: tuple[float, float] = (0.0, 0.0)
    markers: tuple = ()              # (public point name, (x, y) in the body frame)
    joint: str | None = None


def _tri(origin, ang, along, normal):
    """origin + along d(ang) + normal d_perp(ang) (d_perp = (-sin, cos))."""
    return (origin[0] + along * math.cos(ang) - normal * math.sin(ang),
            origin[1] + along * math.sin(ang) + normal * math.cos(ang))


def body_specs(bowler) -> list[BodySpec]:
    """The tree (parents before children), from the bowler's lengths (fastbowl.model.build)."""
    from fastbowl.model.build import _lengths

    g = _lengths(bowler)
    sign = {a[0]: a[2][1] for a in L.ANGLES if a[2] is not None}   # angle -> coordinate sign

    def rot(angle):
        coord = next(a[2][0] for a in L.ANGLES if a[0] == angle)
        return (coord, sign[angle])

    P2f, Tf = (-g["lb1"], 0.0), g["front_triangle"]
    P21b, Tb = (-g["lm1"], 0.0), g["back_triangle"]
    S = BodySpec
    return [
        S("trunk", "ground", (0, 0), ("trunk", 1.0), ("hip_centre_x", "hip_centre_y"),
          markers=(("hip_centre", (0, 0)),), joint="root"),
        S("head", "trunk", (0, 0), None, ("trunk_head_length", None),
          markers=(("head_top", (0, 0)),)),
        S("trunk_head", "head", (0, 0), None, ("trunk_head_com_offset", None),
          mass_of=("segments", "trunk_head")),
        S("pelvis", "trunk", (0, 0), ("pelvis_orientation", -1.0)),
        S("front_thigh", "pelvis", (0, 0), rot("d"), ("front_hip_offset", None),
          ("segments", "front_thigh"), (-g["com_d"], 0), (("front_hip", (0, 0)),)),
        S("front_shank", "front_thigh", (-g["ld"], 0), rot("c"), (),
          ("segments", "front_shank"), (-g["com_c"], 0), (("front_knee", (0, 0)),)),
        S("front_foot", "front_shank", (-g["lc"], 0), rot("b"), (),
          ("segments", "front_foot"), _tri(P2f, Tf, g["com_b_along"], -g["com_b_normal"]),
          (("front_ankle", (0, 0)), ("front_heel", _tri(P2f, Tf, g["lb2"], 0.0)))),
        S("front_toes", "front_foot", P2f, rot("a"), (),
          ("segments", "front_toes"), (-g["com_a"], 0),
          (("front_mtp", (0, 0)), ("front_toe", (-g["la"], 0)))),
        S("back_thigh", "pelvis", (0, 0), rot("k"), ("back_hip_offset", None),
          ("segments", "back_thigh"), (-g["com_k"], 0), (("back_hip", (0, 0)),)),
        S("back_shank", "back_thigh", (-g["lk"], 0), rot("l"), (),
          ("segments", "back_shank"), (-g["com_l"], 0), (("back_knee", (0, 0)),)),
        S("back_foot", "back_shank", (-g["ll"], 0), rot("m"), (),
          ("segments", "back_foot"), _tri(P21b, Tb, g["com_m_along"], -g["com_m_normal"]),
          (("back_ankle", (0, 0)), ("back_mtp", P21b), ("back_heel", _tri(P21b, Tb, g["lm2"], 0.0)))),
        S("back_toes", "back_foot", P21b, rot("x"), (),
          ("segments", "back_toes"), (-g["com_x"], 0), (("back_toe", (-g["lx"], 0)),)),
        S("shoulders", "trunk", (0, 0), ("shoulder_orientation", -1.0), ("hip_shoulder_length", None),
          markers=(("shoulder_centre", (0, 0)),)),
        S("front_upper_arm", "shoulders", (0, 0), rot("f"), ("front_shoulder_offset", None),
          ("segments", "front_upper_arm"), (g["com_f"], 0), (("front_shoulder", (0, 0)),)),
        S("front_forearm_hand", "front_upper_arm", (g["lf"], 0), rot("g"), (),
          ("segments", "front_forearm_hand"), (g["com_g"], 0),
          (("front_elbow", (0, 0)), ("front_hand", (g["lg"], 0)))),
        S("bowling_upper_arm", "shoulders", (0, 0), rot("h"), ("bowling_shoulder_offset", None),
          ("segments", "bowling_upper_arm"), (g["com_h"], 0), (("bowling_shoulder", (0, 0)),)),
        S("bowling_forearm", "bowling_upper_arm", (g["lh"], 0), rot("i"), (),
          ("segments", "bowling_forearm"), (g["com_i"], 0), (("bowling_elbow", (0, 0)),)),
        S("bowling_hand", "bowling_forearm", (g["li"], 0), rot("j"), (),
          ("segments", "bowling_hand"), (g["com_j"], 0),
          (("bowling_wrist", (0, 0)), ("bowling_hand_end", (g["lj"], 0)))),
        S("ball", "bowling_hand", (g["lj"], 0), None, ("ball_along", "ball_perp"),
          ("ball", "ball"), (0, 0), (("ball", (0, 0)),)),
        S("front_shank_wobbling", "front_shank", (-g["lc"], 0), ("wc_rot", 1.0),
          ("wc_along", "wc_perp"), ("wobbling", "front_shank"), (g["lwco"], 0)),
        S("front_thigh_wobbling", "front_thigh", (-g["ld"], 0), ("wd_rot", 1.0),
          ("wd_along", "wd_perp"), ("wobbling", "front_thigh"), (g["lwdo"], 0)),
        S("trunk_wobbling_base", "trunk", (0, 0), ("we_rot", 1.0), ("we_along", "we_perp")),
        S("trunk_wobbling", "trunk_wobbling_base", (0, 0), None, ("trunk_wobbling_com", None),
          ("wobbling", "trunk")),
        S("back_thigh_wobbling", "back_thigh", (-g["lk"], 0), ("wk_rot", 1.0),
          ("wk_along", "wk_perp"), ("wobbling", "back_thigh"), (g["lwko"], 0)),
        S("back_shank_wobbling", "back_shank", (-g["ll"], 0), ("wl_rot", 1.0),
          ("wl_along", "wl_perp"), ("wobbling", "back_shank"), (g["lwlo"], 0)),
    ]


def joint_name(spec: BodySpec) -> str:
    if spec.joint:
        return spec.joint
    if spec.rotation and spec.rotation[0] in L.JOINTS:
        return spec.rotation[0]
    return f"{spec.name}_joint"


def _mass(model, key):
    """(mass, inertia) of a layout body (table, name), as the run's kernel tables hold them."""
    kd = model.kd
    i = [(table, name) for name, table, _pt, _ang in L.BODIES].index(key)
    return float(kd.body_mass[i]), float(kd.body_inertia[i])


def build_osim(d, name: str = "fastbowl"):
    """The OpenSim model of a Delivery's bowler (opensim.Model, not yet initialised)."""
    osim = require_opensim()
    m = osim.Model()
    m.setName(name)
    m.set_credits("fastbowl (Felton 2014 planar model), docs/opensim.md")
    m.setGravity(osim.Vec3(0.0, float(d.model.kd.gravity), 0.0))   # kd.gravity < 0 (y up)
    bodies = {"ground": m.getGround()}
    qall = osim_coordinates(d)
    q0, qmin, qmax = qall[0], qall.min(0), qall.max(0)
    index = {c: i for i, c in enumerate(COORDINATES)}
    for spec in body_specs(d.bowler):
        mass, inertia = (0.0, 0.0) if spec.mass_of is None else _mass(d.model, spec.mass_of)
        b = osim.Body(spec.name, mass, osim.Vec3(spec.com[0], spec.com[1], 0.0),
                      osim.Inertia(0.0, 0.0, inertia))
        m.addBody(b)
        bodies[spec.name] = b
        st = osim.SpatialTransform()
        axes = [st.get_rotation1(), st.get_rotation2(), st.get_rotation3()]
        for ax, v in zip(axes, ((0, 0, 1), (1, 0, 0), (0, 1, 0))):
            ax.set_axis(osim.Vec3(*v))
            ax.set_function(osim.Constant(0.0))
        if spec.rotation is not None:
            names = osim.ArrayStr()
            names.append(spec.rotation[0])
            axes[0].setCoordinateNames(names)
            axes[0].set_function(osim.LinearFunction(float(spec.rotation[1]), 0.0))
        taxes = [st.get_translation1(), st.get_translation2(), st.get_translation3()]
        for k, (ax, v) in enumerate(zip(taxes, ((1, 0, 0), (0, 1, 0), (0, 0, 1)))):
            ax.set_axis(osim.Vec3(*v))
            c = spec.translation[k] if k < len(spec.translation) else None
            if c is None:
                ax.set_function(osim.Constant(0.0))
            else:
                names = osim.ArrayStr()
                names.append(c)
                ax.setCoordinateNames(names)
                ax.set_function(osim.LinearFunction(1.0, 0.0))
        j = osim.CustomJoint(joint_name(spec), bodies[spec.parent],
                             osim.Vec3(spec.at[0], spec.at[1], 0.0), osim.Vec3(0.0),
                             b, osim.Vec3(0.0), osim.Vec3(0.0), st)
        m.addJoint(j)
        for k in range(j.numCoordinates()):
            c = j.upd_coordinates(k)
            i = index[c.getName()]
            span = max(1.0, qmax[i] - qmin[i])
            c.setRangeMin(float(qmin[i] - span))
            c.setRangeMax(float(qmax[i] + span))
            c.setDefaultValue(float(q0[i]))
            c.setDefaultClamped(False)
        for mk, xy in spec.markers:
            m.addMarker(osim.Marker(mk, b, osim.Vec3(xy[0], xy[1], 0.0)))
    _add_geometry(osim, d, bodies)
    # the extra coordinates follow the trunk angle (for assembly in the GUI and IK): a polynomial
    # fit of each function over the run's trunk range +- COUPLER_MARGIN (OpenSim writes a
    # PolynomialFunction's coefficients in full precision, a spline's knots with 6 digits)
    from numpy.polynomial import Polynomial

    q3 = d.q[:, L.CI["trunk"]]
    grid = np.linspace(float(q3.min()) - COUPLER_MARGIN, float(q3.max()) + COUPLER_MARGIN, 2001)
    fv = trunk_functions(d, grid)
    lens = _lens(d)
    for a, (func, spec_s, _rot) in AUX.items():
        vals = _scale(spec_s, lens) * fv[L.FI[func]]
        coef = Polynomial.fit(grid, vals, COUPLER_DEGREE).convert().coef[::-1]
        cc = osim.CoordinateCouplerConstraint()
        cc.setName(f"{a}_follows_trunk")
        names = osim.ArrayStr()
        names.append("trunk")
        cc.setIndependentCoordinateNames(names)
        cc.setDependentCoordinateName(a)
        cc.setFunction(osim.PolynomialFunction(osim.Vector([float(c) for c in coef])))
        m.addConstraint(cc)
    m.finalizeConnections()
    return m


#: ball radius drawn in the GUI (a cricket ball: 224-229 mm circumference); visual only
BALL_RADIUS_M = 0.036


def _add_geometry(osim, d, bodies) -> None:
    """What the GUI draws (no effect on the mechanics): each rigid segment an ellipsoid from its
    frame's origin to the farthest of its markers and child joints, the trunk one along the trunk
    at its length at t = 0, the ball a sphere."""
    specs = body_specs(d.bowler)
    le0 = float(d.fv[0, L.FI["le"]])
    for spec in specs:
        if spec.name == "ball":
            bodies["ball"].attachGeometry(osim.Sphere(BALL_RADIUS_M))
            continue
        if spec.name == "trunk":
            ends = [(le0, 0.0)]
        elif spec.mass_of is None or spec.mass_of[0] != "segments" or spec.name == "trunk_head":
            continue
        else:
            ends = [xy for _mk, xy in spec.markers] + [c.at for c in specs if c.parent == spec.name]
        x, y = max(ends, key=lambda p: math.hypot(*p))
        length = math.hypot(x, y)
        if length <= 0.0:
            continue
        frame = osim.PhysicalOffsetFrame(f"{spec.name}_bone", bodies[spec.name],
                                         osim.Transform(osim.Rotation(math.atan2(y, x),
                                                                      osim.CoordinateAxis(2)),
                                                        osim.Vec3(x / 2, y / 2, 0.0)))
        bodies[spec.name].addComponent(frame)
        frame.attachGeometry(osim.Ellipsoid(length / 2, 0.025, 0.025))


def _lens(d):
    from fastbowl.model.build import _lengths

    return _lengths(d.bowler)


def trunk_functions(d, q3):
    """The run's trunk functions at q3 values, [function, len(q3)] (the kernel's Fourier series,
    fastbowl.simulate.kinematics.trunk_functions)."""
    from fastbowl.simulate.kinematics import trunk_functions as tf

    x = np.atleast_1d(np.asarray(q3, dtype=float))
    nf = len(L.FUNCS)
    out = np.zeros((nf, x.size))
    fv, fd, fdd = np.zeros(nf), np.zeros(nf), np.zeros(nf)
    for k, v in enumerate(x):
        tf(d.model.kd, float(v), fv, fd, fdd)
        out[:, k] = fv
    return out


def osim_coordinates(d, order: int = 0) -> np.ndarray:
    """(n, len(COORDINATES)) the OpenSim coordinates (order 0), speeds (1) or accelerations
    (2) from fastbowl's state: the root is the hip centre's position, velocity or acceleration
    (J udot + bias) and the trunk angle; the extra coordinates scale * F(q3) and its
    derivatives (F' q3', F'' q3'^2 + F' q3''); everything else is fastbowl's coordinate."""
    lens = _lens(d)
    x = (d.q, d.u, d.udot)[order]
    n = x.shape[0]
    out = np.zeros((n, len(COORDINATES)))
    p7 = L.PI["P7"]
    out[:, 0] = x[:, L.CI["trunk"]]
    out[:, 1:3] = (d.pos, d.vel, d.acc)[order][:, p7]
    k = 3
    for c in L.JOINTS + L.COORDS[3:L.JOINT0]:
        out[:, k] = x[:, L.CI[c]]
        k += 1
    u3, a3 = d.u[:, L.CI["trunk"]], d.udot[:, L.CI["trunk"]]
    for a, (func, spec_s, _rot) in AUX.items():
        f = L.FI[func]
        s = _scale(spec_s, lens)
        if order == 0:
            out[:, k] = s * d.fv[:, f]
        elif order == 1:
            out[:, k] = s * d.fd[:, f] * u3
        else:
            out[:, k] = s * (d.fdd[:, f] * u3 * u3 + d.fd[:, f] * a3)
        k += 1
    return out


def aux_jacobian(d) -> np.ndarray:
    """(n, len(COORDINATES), 33): d(OpenSim coordinate)/d(fastbowl coordinate) at each sample."""
    lens = _lens(d)
    n = d.q.shape[0]
    J = np.zeros((n, len(COORDINATES), L.NQ))
    J[:, 0, L.CI["trunk"]] = 1.0
    J[:, 1:3, :] = d.jac[:, L.PI["P7"]]
    k = 3
    for c in L.JOINTS + L.COORDS[3:L.JOINT0]:
        J[:, k, L.CI[c]] = 1.0
        k += 1
    for a, (func, spec_s, _rot) in AUX.items():
        J[:, k, L.CI["trunk"]] = _scale(spec_s, lens) * d.fd[:, L.FI[func]]
        k += 1
    return J


# ---- files ----------------------------------------------------------------------------------
def load_table(d):
    """(names, (n, 1 + 6 * loads)) grf.mot: each contact point's force and point, and the grip
    force on the ball (at the ball) and on the hand (at the grip point) while held; ground frame."""
    kd = d.model.kd
    cols, data = ["time"], [d.time[:, None]]
    z = np.zeros((d.time.size, 1))
    for k, (_pt, foot, pt) in enumerate(L.CONTACTS):
        nm = f"{foot}_{pt}"
        cols += [f"{nm}_v{a}" for a in "xyz"] + [f"{nm}_p{a}" for a in "xyz"]
        data += [d.grf[:, k], z, d.pos[:, kd.contact_pt[k]], z]
    on = d.ball_on[:, None]
    for nm, f, p in (("grip_on_ball", d.grip, kd.ball_pt), ("grip_on_hand", -d.grip, kd.hand_pt)):
        cols += [f"{nm}_v{a}" for a in "xyz"] + [f"{nm}_p{a}" for a in "xyz"]
        data += [np.where(on, f, 0.0), z, d.pos[:, p], z]
    return cols, np.hstack(data)


def external_loads(osim, grf_file: str, loads=None):
    """opensim.ExternalLoads of grf.mot's forces (``loads``: names to include; default all)."""
    el = osim.ExternalLoads()
    el.setName("fastbowl_loads")
    el.setDataFileName(grf_file)
    names = [f"{foot}_{pt}" for _p, foot, pt in L.CONTACTS] + list(GRIP_LOADS)
    for nm in names:
        if loads is not None and nm not in loads:
            continue
        body = CONTACT_BODY.get(nm, "ball" if nm == "grip_on_ball" else "bowling_hand")
        ef = osim.ExternalForce()
        ef.setName(nm)
        ef.setAppliedToBodyName(body)
        ef.setForceExpressedInBodyName("ground")
        ef.setPointExpressedInBodyName("ground")
        ef.setForceIdentifier(f"{nm}_v")
        ef.setPointIdentifier(f"{nm}_p")
        el.cloneAndAppend(ef)
    return el


def write_files(d, out, title: str = "fastbowl delivery") -> None:
    """model.osim, motion.mot, external_loads.xml, grf.mot, setup_id.xml, markers.trc,
    setup_ik.xml, README.md"""
    from pathlib import Path

    from fastbowl.io import write_sto

    osim = require_opensim()
    out = Path(out)
    model = build_osim(d, name=f"fastbowl_{d.bowler.name}")
    model.initSystem()
    model.printToXML(str(out / "model.osim"))
    q = osim_coordinates(d)
    deg = np.array([180.0 / math.pi if c in ROTATIONAL else 1.0 for c in COORDINATES])
    write_sto(out / "motion.mot", f"{title}: coordinates", ["time"] + list(COORDINATES),
              np.hstack([d.time[:, None], q * deg]), in_degrees=True)
    cols, data = load_table(d)
    write_sto(out / "grf.mot", f"{title}: external loads (N, m, ground frame)", cols, data)
    external_loads(osim, "grf.mot").printToXML(str(out / "external_loads.xml"))
    tool = osim.InverseDynamicsTool()
    tool.setName("fastbowl")
    tool.setModelFileName("model.osim")
    tool.setCoordinatesFileName("motion.mot")
    tool.setExternalLoadsFileName("external_loads.xml")
    tool.setLowpassCutoffFrequency(-1.0)
    tool.setStartTime(float(d.time[0]))
    tool.setEndTime(float(d.time[-1]))
    tool.setResultsDir("id_results")
    tool.setOutputGenForceFileName("inverse_dynamics.sto")
    tool.printToXML(str(out / "setup_id.xml"))
    _setup_ik(osim, d, out / "setup_ik.xml")
    _write_trc(osim, d, out / "markers.trc")
    (out / "README.md").write_text(readme(d))


#: IK accuracy of setup_ik.xml: at OpenSim's default (1e-5) IK stops up to 1.6 mm off the
#: exact markers of the matched delivery (1.3 deg at the bowling wrist); at 1e-9, 3.5e-7 m
IK_ACCURACY = 1e-9


def _setup_ik(osim, d, path) -> None:
    """setup_ik.xml: OpenSim's InverseKinematicsTool on markers.trc, every marker weight 1."""
    ik = osim.InverseKinematicsTool()
    ik.setName("fastbowl")
    ik.set_model_file("model.osim")
    ik.setMarkerDataFileName("markers.trc")
    tasks = ik.getIKTaskSet()
    for nm in marker_names(d):
        t = osim.IKMarkerTask()
        t.setName(nm)
        t.setWeight(1.0)
        t.setApply(True)
        tasks.cloneAndAppend(t)
    ik.set_accuracy(IK_ACCURACY)
    ik.setStartTime(float(d.time[0]))
    ik.setEndTime(float(d.time[-1]))
    ik.setResultsDir("ik_results")
    ik.setOutputMotionFileName("ik.mot")
    ik.printToXML(str(path))


def marker_names(d):
    return [mk for s in body_specs(d.bowler) for mk, _xy in s.markers]


def _write_trc(osim, d, path) -> None:
    from pathlib import Path

    names = marker_names(d)
    table = osim.TimeSeriesTableVec3()
    # a Python list, not osim.StdVectorString: both opensim and ezc3d wrap std::vector<string>
    # with SWIG, and whichever wrapper a process uses first takes the shared type entry, after
    # which the other module's conversions of it fail (docs/opensim.md; tested by
    # tests/export/test_opensim.py::test_opensim_and_ezc3d_in_one_process)
    table.setColumnLabels(list(names))
    for i, t in enumerate(d.time):
        row = osim.RowVectorVec3(len(names))
        for k, nm in enumerate(names):
            x, y = d.points[nm][i]
            row[k] = osim.Vec3(float(x), float(y), 0.0)
        table.appendRow(float(t), row)
    rate = 1.0 / float(np.median(np.diff(d.time))) if d.time.size > 1 else 1.0
    table.addTableMetaDataString("DataRate", f"{rate:.6g}")
    table.addTableMetaDataString("Units", "m")
    import contextlib

    with contextlib.chdir(Path(path).parent):   # the header names the file as given
        osim.TRCFileAdapter.write(table, Path(path).name)


def readme(d) -> str:
    s = d.summary
    speed = s.get("ball_release_speed_mps")
    return f"""# {d.bowler.name}: a fastbowl delivery for OpenSim

fastbowl {s.get('fastbowl_version', '')} `{d.mode}` mode, {d.time.size} samples from front foot
contact (t = 0) to {d.time[-1]:.4f} s; ball release speed {speed if speed is None else f'{speed:.3f} m/s'}.
The planar model lies in OpenSim's X-Y plane (X the run-up direction, Y up, SI units).

| file | what |
|---|---|
| model.osim | the bowler: one body per segment, wobbling mass and the ball (mass, COM, inertia about the COM); massless frames for the trunk (the root, at the hip centre), pelvis, shoulders, head top and the trunk wobbling mass's attachment |
| motion.mot | every coordinate over time (degrees for rotations, metres for translations) |
| grf.mot, external_loads.xml | each foot contact point's force at its point; the grip force on ball and hand while held (ground frame) |
| setup_id.xml | OpenSim's Inverse Dynamics tool on the above (results in id_results/) |
| markers.trc, setup_ik.xml | fastbowl's named points, and OpenSim's Inverse Kinematics tool on them (accuracy 1e-9; writes ik.mot) |

In the OpenSim GUI: File > Open Model... `model.osim`; File > Load Motion... `motion.mot`, then
play or scrub it. Inverse dynamics: Tools > Inverse Dynamics... > Load... `setup_id.xml` > Run;
from Python, in this folder (its paths are relative to it):
`opensim.InverseDynamicsTool("setup_id.xml").run()` (with a full OpenSim install:
`opensim-cmd run-tool setup_id.xml`). The tool differentiates motion.mot's samples itself; the
exact check (fastbowl's own speeds and accelerations) is `fastbowl export opensim ... --check`.
Inverse kinematics: Tools > Inverse Kinematics... > Load... `setup_ik.xml` > Run (or
`opensim.InverseKinematicsTool("setup_ik.xml").run()` in this folder).

Coordinates: `trunk` is fastbowl's trunk angle q3, `hip_centre_x/y` the hip centre's position;
each joint coordinate is fastbowl's joint coordinate of the same name (the sense its joint torques
are reported in: OpenSim's generalised force on it is fastbowl's torque); `*_rot/_along/_perp`
the wobbling masses', `ball_along/_perp` the ball's offsets from the hand end. The ten coordinates
`pelvis_orientation` ... `trunk_wobbling_com` are functions of the trunk angle (the pelvis and
shoulder orientations and the variable segment lengths), tied to `trunk` by coupler constraints;
motion.mot holds their exact values. Inverse dynamics ignores constraints, so their generalised
forces are the constraint forces; projected onto the trunk angle (times dF/dq3) they complete its
residual. The wobbling masses' springs are not in the model: the generalised forces on the
wobbling coordinates are the spring forces fastbowl applies. See fastbowl's docs/opensim.md.
"""
