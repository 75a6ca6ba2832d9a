"""Independent oracle: the Felton (2014) front-foot-contact model derived with sympy's KanesMethod.

This is a second derivation of the same planar 16-segment model that the numerical core implements,
written from the thesis (Appendix 12, the Autolev source), ``conventions.md`` and the lead's spec,
without reading the core. It exists only to check the core (``tests/oracle/test_kane_oracle.py``).

Stages (pydy style):

1. ``derive()`` builds the model symbolically: 33 "full" coordinates (q1..q29 of the Autolev code,
   then AXM, AML, ALK, AGF as plain coordinates), speeds u = q', every constant a symbol, the six
   functions of the trunk angle (ARE, ASE, lr, ls, le, lsr) undefined functions of q3 whose value,
   first and second derivative become inputs. Kane's method gives M u' = F (never solved
   symbolically).
2. ``generate_source()`` turns M, F, the energies and the contact-point kinematics into a plain
   Python module (common subexpressions eliminated), written to a cache folder keyed by a hash of
   this file, so the derivation (a minute or two) runs once per machine.
3. ``load()`` imports the cached module (deriving it first if needed).

Numbers (masses, lengths, ...) are attached at evaluation time by ``oracle_bowler.py``.
"""

from __future__ import annotations

import hashlib
import importlib.util
import os
import sys
import tempfile
import time
from pathlib import Path

# ---------------------------------------------------------------------------------------------
# Names of the inputs of the generated functions (their order is the order of the arrays)
# ---------------------------------------------------------------------------------------------

#: the 33 full coordinates: q1..q29 of the Autolev code, then the four joints the thesis prescribes
COORDINATES = [f"q{i}" for i in range(1, 30)] + ["AXM", "AML", "ALK", "AGF"]

#: rigid bodies (thesis letters) and wobbling masses
RIGID = ["a", "b", "c", "d", "e", "f", "g", "h", "i", "j", "k", "l", "m", "x"]
WOBBLING = ["wc", "wd", "we", "wk", "wl"]

#: the functions of the trunk angle q3; each enters as value, first and second derivative
TRUNK_FUNCTIONS = ["ARE", "ASE", "lr", "ls", "le", "lsr"]

#: contact points in the order of x0: front toe P1, MTP P2, heel P4, back toe P22, MTP P21, heel P20
CONTACT_POINTS = ["P1", "P2", "P4", "P22", "P21", "P20"]

#: joint torques, in the order of tau: the joint coordinates q21..q29, AXM, AML, ALK, AGF
JOINTS = [f"q{i}" for i in range(21, 30)] + ["AXM", "AML", "ALK", "AGF"]


def constant_names() -> list[str]:
    """Names of the constant parameters, in the order of the ``p`` array."""
    names = [f"m_{b}" for b in RIGID + WOBBLING] + ["m_ball"]
    names += [f"I_{b}" for b in RIGID + WOBBLING]
    names += ["la", "lb1", "lb2", "thetaF", "lc", "ld", "lf", "lg", "lh", "li", "lj", "lk", "ll",
              "lm1", "lm2", "thetaB", "lx"]
    # COM positions: distances from the proximal joint (see the mass-centre table in derive()),
    # the foot triangles' COM as (along MTP->heel, normal), the trunk's COMs as length fractions
    names += ["com_a", "com_b_heel", "com_b_normal", "com_c", "com_d", "frac_e", "com_f", "com_g",
              "com_h", "com_i", "com_j", "com_k", "com_l", "com_m_heel", "com_m_normal", "com_x",
              "com_wc", "com_wd", "frac_we", "com_wk", "com_wl"]
    names += [f"{kind}_{w}" for w in WOBBLING for kind in ("kw", "cw")]
    names += ["k_ball", "c_ball", "ball_from_wrist", "ball_reaction_anchor",
              "ball_reaction_at_ball"]
    names += [f"{kind}_{p}" for p in CONTACT_POINTS for kind in ("rho", "kv", "cv", "kh", "ch")]
    names += ["g"]
    return names


def trunk_input_names() -> list[str]:
    """Names of the ``fv`` array: each trunk function's value, d/dq3 and d2/dq3^2 at q3."""
    return [f"{n}{suffix}" for n in TRUNK_FUNCTIONS for suffix in ("", "_d1", "_d2")]


# ---------------------------------------------------------------------------------------------
# Stage 1: the symbolic derivation
# ---------------------------------------------------------------------------------------------


def _trunk_function_classes(sm):
    """Undefined functions f(q3) whose derivatives are the named functions f_d1, f_d2 (and f_d3,
    which must never survive into the equations). Giving each its own fdiff keeps sympy from
    writing Subs(Derivative(...)) objects, so the chain rule stays explicit."""
    classes = {}
    for name in TRUNK_FUNCTIONS:
        levels = [f"{name}_F0", f"{name}_F1", f"{name}_F2", f"{name}_F3"]
        made = []
        for level_name in reversed(levels):
            nxt = made[-1] if made else None

            def fdiff(self, argindex=1, _nxt=nxt, _name=level_name):
                if _nxt is None:
                    raise RuntimeError(f"third derivative of {_name} should not be needed")
                return _nxt(self.args[0])

            made.append(type(level_name, (sm.Function,), {"fdiff": fdiff, "nargs": 1}))
        classes[name] = list(reversed(made))  # [f, f', f'', f''']
    return classes


def derive():
    """Derive the model. Returns a dict of sympy objects with plain symbols (no functions of t):

    ``M`` (33x33), ``F`` (33), ``KE``, ``PE`` (contact off, damping irrelevant), ``contact``
    (6x4 matrix: x, y, x', y' of the contact points), ``momentum`` (5: whole-body COM x, y incl.
    the ball, linear momentum x, y, angular momentum about the origin), the input symbol lists
    ``q``, ``u``, ``p``, ``fv``, ``tau``, ``x0``, and two sets of intermediate symbols that F
    contains with the laws that define them: ``R`` (Rx, Ry of the six contact points) with
    ``contact_law``, ``W`` (the ten wobbling springs' scalar -(k s^2 + c s'/s)) with
    ``spring_law``.
    """
    import sympy as sm
    import sympy.physics.mechanics as me

    t = me.dynamicsymbols._t
    nq = len(COORDINATES)
    qf = me.dynamicsymbols(" ".join(f"qq{i}" for i in range(1, nq + 1)))
    uf = me.dynamicsymbols(" ".join(f"uu{i}" for i in range(1, nq + 1)))
    Q = dict(zip(COORDINATES, qf))
    U = dict(zip(COORDINATES, uf))
    qd_to_u = {qi.diff(t): ui for qi, ui in zip(qf, uf)}

    P = {n: sm.Symbol(n, real=True) for n in constant_names()}
    tau = sm.symbols("tau0:13", real=True)
    x0 = sm.symbols("x0_0:6", real=True)

    fn = _trunk_function_classes(sm)
    q3 = Q["q3"]
    ARE, ASE = fn["ARE"][0](q3), fn["ASE"][0](q3)
    lr, ls = fn["lr"][0](q3), fn["ls"][0](q3)
    le, lsr = fn["le"][0](q3), fn["lsr"][0](q3)

    N = me.ReferenceFrame("N")
    O = me.Point("O")
    O.set_vel(N, 0)

    def ddt(expr):
        """Time derivative, with q' written as u."""
        return me.msubs(sm.diff(expr, t), qd_to_u)

    # ----- absolute angles of every frame (simprot(A,B,3,q): theta_B = theta_A + q) -----------
    th = {}
    th["e"] = q3
    th["r"] = q3 - ARE
    th["s"] = q3 - ASE
    th["d"] = th["r"] - Q["q24"]
    th["c"] = th["d"] - Q["q23"]
    th["b"] = th["c"] - Q["q22"]
    th["a"] = th["b"] - Q["q21"]
    th["tf"] = th["b"] + P["thetaF"]
    th["k"] = th["r"] - Q["q25"]
    th["l"] = th["k"] - Q["ALK"]
    th["m"] = th["l"] - Q["AML"]
    th["x"] = th["m"] - Q["AXM"]
    th["tb"] = th["m"] + P["thetaB"]
    th["f"] = th["s"] - Q["q26"]
    th["g"] = th["f"] - Q["AGF"]
    th["h"] = th["s"] - Q["q29"]
    th["i"] = th["h"] - Q["q28"]
    th["j"] = th["i"] - Q["q27"]
    th["wc"] = th["c"] + Q["q4"]
    th["wd"] = th["d"] + Q["q7"]
    th["we"] = th["e"] + Q["q10"]
    th["wk"] = th["k"] + Q["q13"]
    th["wl"] = th["l"] + Q["q16"]
    omega = {name: ddt(angle) for name, angle in th.items()}

    frames = {}
    for name, angle in th.items():
        fr = N.orientnew(name.upper(), "Axis", (angle, N.z))
        fr.set_ang_vel(N, omega[name] * N.z)  # in speeds u, not q'
        frames[name] = fr

    def e1(name):
        return sm.cos(th[name]) * N.x + sm.sin(th[name]) * N.y

    def e2(name):
        return -sm.sin(th[name]) * N.x + sm.cos(th[name]) * N.y

    # ----- points: position from O as an N-vector, velocity by differentiating it -------------
    pos = {}
    pos["P1"] = Q["q1"] * N.x + Q["q2"] * N.y
    pos["P2"] = pos["P1"] + P["la"] * e1("a")
    pos["P3"] = pos["P2"] + P["lb1"] * e1("b")
    pos["P4"] = pos["P2"] + P["lb2"] * e1("tf")
    pos["P5"] = pos["P3"] + P["lc"] * e1("c")
    pos["P6"] = pos["P5"] + P["ld"] * e1("d")
    pos["P7"] = pos["P6"] + (lr / 2) * e1("r")
    pos["P8"] = pos["P6"] + lr * e1("r")
    pos["P9"] = pos["P7"] + lsr * e1("e")
    pos["P11"] = pos["P9"] + (ls / 2) * e1("s")
    pos["P12"] = pos["P11"] + P["lf"] * e1("f")
    pos["P14"] = pos["P9"] - (ls / 2) * e1("s")
    pos["P15"] = pos["P14"] + P["lh"] * e1("h")
    pos["P16"] = pos["P15"] + P["li"] * e1("i")
    pos["P17"] = pos["P16"] + P["lj"] * e1("j")
    pos["P18"] = pos["P8"] - P["lk"] * e1("k")
    pos["P19"] = pos["P18"] - P["ll"] * e1("l")
    pos["P21"] = pos["P19"] - P["lm1"] * e1("m")
    pos["P20"] = pos["P21"] + P["lm2"] * e1("tb")
    pos["P22"] = pos["P21"] - P["lx"] * e1("x")
    pos["ball"] = pos["P17"] + Q["q19"] * e1("j") + Q["q20"] * e2("j")
    # wobbling masses: bottom attachment, top end (lengths of the rigid elements they wobble on)
    pos["P23"] = pos["P3"] + Q["q5"] * e1("c") + Q["q6"] * e2("c")
    pos["P24"] = pos["P23"] + P["lc"] * e1("wc")
    pos["P25"] = pos["P5"] + Q["q8"] * e1("d") + Q["q9"] * e2("d")
    pos["P26"] = pos["P25"] + P["ld"] * e1("wd")
    pos["P27"] = pos["P19"] + Q["q17"] * e1("l") + Q["q18"] * e2("l")
    pos["P28"] = pos["P27"] + P["ll"] * e1("wl")
    pos["P29"] = pos["P18"] + Q["q14"] * e1("k") + Q["q15"] * e2("k")
    pos["P30"] = pos["P29"] + P["lk"] * e1("wk")
    pos["P31"] = pos["P7"] + Q["q11"] * e1("e") + Q["q12"] * e2("e")
    pos["P32"] = pos["P31"] + lsr * e1("we")

    # mass centres; `com_*` are distances from the segment's PROXIMAL joint (bowler-format.md)
    com = {}
    com["a"] = pos["P2"] - P["com_a"] * e1("a")  # A1 points tip->MTP, so back toward the tip
    com["b"] = pos["P2"] + P["com_b_heel"] * e1("tf") - P["com_b_normal"] * e2("tf")
    com["c"] = pos["P5"] - P["com_c"] * e1("c")  # from the knee, C1 = ankle->knee
    com["d"] = pos["P6"] - P["com_d"] * e1("d")  # from the hip, D1 = knee->hip
    com["e"] = pos["P7"] + P["frac_e"] * le * e1("e")  # fixed fraction of the variable length
    com["f"] = pos["P11"] + P["com_f"] * e1("f")
    com["g"] = pos["P12"] + P["com_g"] * e1("g")
    com["h"] = pos["P14"] + P["com_h"] * e1("h")
    com["i"] = pos["P15"] + P["com_i"] * e1("i")
    com["j"] = pos["P16"] + P["com_j"] * e1("j")
    com["k"] = pos["P8"] - P["com_k"] * e1("k")  # from the back hip, K1 = knee->hip
    com["l"] = pos["P18"] - P["com_l"] * e1("l")  # from the back knee, L1 = ankle->knee
    com["m"] = pos["P21"] + P["com_m_heel"] * e1("tb") - P["com_m_normal"] * e2("tb")
    com["x"] = pos["P21"] - P["com_x"] * e1("x")  # X1 points toe->MTP
    com["wc"] = pos["P23"] + (P["lc"] - P["com_wc"]) * e1("wc")
    com["wd"] = pos["P25"] + (P["ld"] - P["com_wd"]) * e1("wd")
    com["we"] = pos["P31"] + P["frac_we"] * lsr * e1("we")
    com["wk"] = pos["P29"] + (P["lk"] - P["com_wk"]) * e1("wk")
    com["wl"] = pos["P27"] + (P["ll"] - P["com_wl"]) * e1("wl")

    points = {}

    def make_point(name, r):
        pt = O.locatenew(name, r)
        # xreplace, not subs: subs on these trees was most of the derivation time
        pt.set_vel(N, r.dt(N).applyfunc(lambda e: e.xreplace(qd_to_u)))
        points[name] = pt
        return pt

    for name, r in pos.items():
        make_point(name, r)
    for name, r in com.items():
        make_point(f"{name}_o", r)

    # ----- bodies -----------------------------------------------------------------------------
    bodies = []
    for name in RIGID + WOBBLING:
        inertia = (me.inertia(N, 0, 0, P[f"I_{name}"]), points[f"{name}_o"])
        bodies.append(me.RigidBody(name, points[f"{name}_o"], frames[name], P[f"m_{name}"], inertia))
    bodies.append(me.Particle("ball", points["ball"], P["m_ball"]))

    # ----- loads ------------------------------------------------------------------------------
    loads = []
    g = P["g"]
    for name in RIGID + WOBBLING:
        loads.append((points[f"{name}_o"], P[f"m_{name}"] * g * N.y))
    loads.append((points["ball"], P["m_ball"] * g * N.y))

    # wobbling springs: r = W - P, force on W = -(k s^3 + c s') r/s = -(k |r|^2 + c (r.r')/|r|^2) r
    springs = [("P3", "P23", "wc"), ("P5", "P24", "wc"), ("P5", "P25", "wd"), ("P6", "P26", "wd"),
               ("P7", "P31", "we"), ("P9", "P32", "we"), ("P19", "P27", "wl"), ("P18", "P28", "wl"),
               ("P18", "P29", "wk"), ("P8", "P30", "wk")]
    # The scalar -(k s^2 + c (r.r')/s^2) enters Kane's method as a symbol and its law is
    # evaluated first in the generated code (smaller trees; and at s = 0, where s' is undefined,
    # the damping part is taken as 0 -- the elastic part vanishes there anyway).
    spring_energy = 0
    spring_syms, spring_laws = [], []
    for n_spring, (rigid_pt, wob_pt, w) in enumerate(springs, start=1):
        r = pos[wob_pt] - pos[rigid_pt]
        rx, ry = r.dot(N.x), r.dot(N.y)
        vx = points[wob_pt].vel(N).dot(N.x) - points[rigid_pt].vel(N).dot(N.x)
        vy = points[wob_pt].vel(N).dot(N.y) - points[rigid_pt].vel(N).dot(N.y)
        s2 = rx**2 + ry**2
        scale = sm.Symbol(f"W_{n_spring}", real=True)
        spring_syms.append(scale)
        spring_laws.append(-(P[f"kw_{w}"] * s2 + sm.Piecewise(
            (P[f"cw_{w}"] * (rx * vx + ry * vy) / s2, s2 > 0), (0, True))))
        force = scale * (rx * N.x + ry * N.y)
        loads.append((points[wob_pt], force))
        loads.append((points[rigid_pt], -force))
        spring_energy += P[f"kw_{w}"] * s2**2 / 4

    # hand-ball spring-damper, rest at q19 = q19_0 = -(lj - ball distance from wrist), q20 = 0.
    # Where on the hand the reaction acts is a reading, so it is a parameter: the point
    # P17 + ball_reaction_anchor * q19_0 J1 + ball_reaction_at_ball * (q19 J1 + q20 J2), fixed
    # in the hand. (1, 0): at the spring's anchor G = P17 + q19_0 J1, the lead's corrected spec
    # (03:37) and the core -- the spring part is central (potential k/2 ((q19 - q19_0)^2 +
    # q20^2)), the damping part is not. (0, 0): at P17, the first spec -- not collinear, not
    # conservative. (0, 1): at the hand point under the ball -- collinear, conservative, no net
    # moment even with damping.
    q19_rest = -(P["lj"] - P["ball_from_wrist"])
    ball_force = ((-P["k_ball"] * (Q["q19"] - q19_rest) - P["c_ball"] * U["q19"]) * e1("j")
                  + (-P["k_ball"] * Q["q20"] - P["c_ball"] * U["q20"]) * e2("j"))
    r_hand = (P["ball_reaction_anchor"] * q19_rest * e1("j")
              + P["ball_reaction_at_ball"] * (Q["q19"] * e1("j") + Q["q20"] * e2("j")))
    hand_pt = points["P17"].locatenew("P17_ball", r_hand)
    hand_pt.set_vel(N, points["P17"].vel(N) + omega["j"] * (N.z ^ r_hand))
    loads.append((points["ball"], ball_force))
    loads.append((hand_pt, -ball_force))
    spring_energy += P["k_ball"] * ((Q["q19"] - q19_rest) ** 2 + Q["q20"] ** 2) / 2

    # foot-ground contact: the forces enter Kane's method as symbols R (Rx, Ry per point) and
    # the force law (eqs 4.2-4.4) is attached at code generation, where it is evaluated first.
    # (Carrying the Piecewise through Kane's method and the substitutions cost most of a minute.)
    contact_rows = []
    R = []
    for i, name in enumerate(CONTACT_POINTS):
        x, y = pos[name].dot(N.x), pos[name].dot(N.y)
        xd, yd = points[name].vel(N).dot(N.x), points[name].vel(N).dot(N.y)
        contact_rows.append([x, y, xd, yd])
        rx, ry = sm.symbols(f"Rx_{name} Ry_{name}", real=True)
        R += [rx, ry]
        loads.append((points[name], rx * N.x + ry * N.y))

    # joint torques, TORQUE(B/A, T*B3>): +T on the body nearer the trunk, -T on the other
    torque_pairs = [("b", "a"), ("c", "b"), ("d", "c"), ("r", "d"), ("r", "k"), ("s", "f"),
                    ("i", "j"), ("h", "i"), ("s", "h"), ("m", "x"), ("l", "m"), ("k", "l"),
                    ("f", "g")]
    for j, (on, reaction) in enumerate(torque_pairs):
        loads.append((frames[on], tau[j] * N.z))
        loads.append((frames[reaction], -tau[j] * N.z))

    # ----- Kane's method ----------------------------------------------------------------------
    kd = [qi.diff(t) - ui for qi, ui in zip(qf, uf)]
    kane = me.KanesMethod(N, q_ind=list(qf), u_ind=list(uf), kd_eqs=kd)
    kane.kanes_equations(bodies, loads)
    M = kane.mass_matrix
    F = kane.forcing

    # energies (for the self-checks): kinetic, and gravity + wobbling + ball springs
    KE = sum(b.kinetic_energy(N) for b in bodies)
    PE = -sum(P[f"m_{n}"] * g * com[n].dot(N.y) for n in RIGID + WOBBLING)
    PE += -P["m_ball"] * g * pos["ball"].dot(N.y) + spring_energy
    total_mass = sum(P[f"m_{n}"] for n in RIGID + WOBBLING) + P["m_ball"]
    com_all = sum((P[f"m_{n}"] * com[n] for n in RIGID + WOBBLING), P["m_ball"] * pos["ball"])
    com_xy = sm.Matrix([com_all.dot(N.x), com_all.dot(N.y)]) / total_mass
    # linear momentum and angular momentum about the origin O (for the flight self-checks)
    lin = sum((b.linear_momentum(N) for b in bodies), 0 * N.x)
    ang = sum((b.angular_momentum(O, N) for b in bodies), 0 * N.z)
    momentum = sm.Matrix([com_xy[0], com_xy[1], lin.dot(N.x), lin.dot(N.y), ang.dot(N.z)])

    # ----- replace functions of t by plain symbols --------------------------------------------
    qs = sm.symbols(" ".join(f"q_{i}" for i in range(nq)), real=True)
    us = sm.symbols(" ".join(f"u_{i}" for i in range(nq)), real=True)
    fv = sm.symbols(" ".join(trunk_input_names()), real=True)
    repl = {}
    k = 0
    for name in TRUNK_FUNCTIONS:
        for level in range(3):
            repl[fn[name][level](q3)] = fv[k]
            k += 1
    repl2 = dict(zip(qf, qs)) | dict(zip(uf, us))

    def plain(expr):
        return expr.xreplace(repl).xreplace(repl2)

    # the contact law on the plain symbols: penetration delta = rho - y; while delta > 0,
    # Ry = kv delta - cv delta y' (never pulling), Rx = (-kh (x - x0) - ch x') Ry
    law = []
    for i, name in enumerate(CONTACT_POINTS):
        x, y, xd, yd = (plain(e) for e in contact_rows[i])
        delta = P[f"rho_{name}"] - y
        push = P[f"kv_{name}"] * delta - P[f"cv_{name}"] * delta * yd
        ry = sm.Piecewise((push, sm.And(delta > 0, push > 0)), (0, True))
        rx = (-P[f"kh_{name}"] * (x - x0[i]) - P[f"ch_{name}"] * xd) * ry
        law += [rx, ry]
    spring_laws = [plain(e) for e in spring_laws]

    out = {
        "M": plain(M), "F": plain(F), "KE": plain(KE), "PE": plain(PE),
        "contact": plain(sm.Matrix(contact_rows)), "momentum": plain(momentum),
        "q": qs, "u": us, "p": [P[n] for n in constant_names()], "fv": fv, "tau": tau, "x0": x0,
        "R": R, "contact_law": law, "W": spring_syms, "spring_law": spring_laws,
    }
    allowed = (set(qs) | set(us) | set(out["p"]) | set(fv) | set(tau) | set(x0) | set(R)
               | set(spring_syms))
    for key in ("M", "F", "KE", "PE", "contact", "momentum", "contact_law", "spring_law"):
        expr = sm.Matrix(out[key]) if isinstance(out[key], list) else out[key]
        leftover = expr.free_symbols - allowed
        funcs = expr.atoms(sm.Function) - {a for a in expr.atoms(sm.Function)
                                             if a.func in (sm.sin, sm.cos, sm.Max, sm.Piecewise)}
        if leftover or expr.atoms(sm.Derivative) or funcs:
            raise RuntimeError(f"{key}: unresolved {leftover or expr.atoms(sm.Derivative) or funcs}")
    return out


# ---------------------------------------------------------------------------------------------
# Stage 2: code generation
# ---------------------------------------------------------------------------------------------


def _function_source(sm, name, args, arg_syms, outputs, shapes, pre=None):
    """Python source of `def name(*args)` returning numpy arrays of the given shapes.

    ``arg_syms`` is a list of symbol sequences, one per argument (unpacked from the arrays);
    ``outputs`` is a list of flat expression lists, one per returned array; ``pre`` an optional
    list of (symbol, expression) evaluated first (the contact forces)."""
    from sympy.printing.pycode import PythonCodePrinter

    printer = PythonCodePrinter({"fully_qualified_modules": True, "standard": "python3"})
    lines = [f"def {name}({', '.join(args)}):"]
    for arg, syms in zip(args, arg_syms):
        lines.append(f"    {', '.join(str(s) for s in syms)}, = {arg}")
    if pre:
        repls, reduced = sm.cse([e for _, e in pre], symbols=sm.numbered_symbols("y"),
                                order="none")
        for sym, expr in repls:
            lines.append(f"    {sym} = {printer.doprint(expr)}")
        for (sym, _), expr in zip(pre, reduced):
            lines.append(f"    {sym} = {printer.doprint(expr)}")
    flat = [e for group in outputs for e in group]
    repls, reduced = sm.cse(flat, symbols=sm.numbered_symbols("x"), order="none")
    for sym, expr in repls:
        lines.append(f"    {sym} = {printer.doprint(expr)}")
    k = 0
    results = []
    for i, (group, shape) in enumerate(zip(outputs, shapes)):
        lines.append(f"    out{i} = numpy.zeros({len(group)})")
        for j in range(len(group)):
            expr = reduced[k]
            k += 1
            if expr != 0:
                lines.append(f"    out{i}[{j}] = {printer.doprint(expr)}")
        results.append(f"out{i}.reshape({shape})")
    lines.append(f"    return {', '.join(results)}")
    return "\n".join(lines) + "\n"


def generate_source() -> str:
    """Derive the model and return the source of the generated module."""
    import sympy as sm

    t0 = time.perf_counter()
    d = derive()
    t1 = time.perf_counter()
    n = len(COORDINATES)
    base = ["q", "u", "p", "fv"]
    base_syms = [d["q"], d["u"], d["p"], d["fv"]]
    parts = [
        '"""Generated by tests/oracle/kane_model.py; do not edit."""',
        "import math", "import numpy",
        f"COORDINATES = {COORDINATES!r}",
        f"CONSTANTS = {constant_names()!r}",
        f"TRUNK_INPUTS = {trunk_input_names()!r}",
        _function_source(sm, "mass_matrix_forcing", base + ["tau", "x0"],
                         base_syms + [d["tau"], d["x0"]],
                         [list(d["M"]), list(d["F"])], [(n, n), (n,)],
                         pre=list(zip(d["R"] + d["W"], d["contact_law"] + d["spring_law"]))),
        _function_source(sm, "contact_forces", base + ["x0"], base_syms + [d["x0"]],
                         [list(d["contact_law"])], [(len(CONTACT_POINTS), 2)]),
        _function_source(sm, "energy", base, base_syms, [[d["KE"], d["PE"]]], [(2,)]),
        _function_source(sm, "contact_kinematics", base, base_syms, [list(d["contact"])],
                         [(len(CONTACT_POINTS), 4)]),
        _function_source(sm, "momentum", base, base_syms, [list(d["momentum"])], [(5,)]),
    ]
    t2 = time.perf_counter()
    parts.append(f"DERIVE_SECONDS = {t1 - t0:.1f}\nCODEGEN_SECONDS = {t2 - t1:.1f}")
    return "\n\n".join(parts) + "\n"


# ---------------------------------------------------------------------------------------------
# Stage 3: the cache
# ---------------------------------------------------------------------------------------------


def source_hash() -> str:
    """Hash of this file (the derivation source) and the sympy version."""
    import sympy

    h = hashlib.sha256(Path(__file__).read_bytes())
    h.update(sympy.__version__.encode())
    return h.hexdigest()[:16]


def cache_dir() -> Path:
    """``$FASTBOWL_CACHE/oracle`` if set, else ``<repo>/.fastbowl-cache/oracle`` (git-ignored)."""
    root = os.environ.get("FASTBOWL_CACHE")
    base = Path(root) if root else Path(__file__).resolve().parents[2] / ".fastbowl-cache"
    return base / "oracle"


def load():
    """Import the generated module, deriving and caching it first if needed."""
    folder = cache_dir()
    path = folder / f"kane_oracle_{source_hash()}.py"
    if not path.exists():
        folder.mkdir(parents=True, exist_ok=True)
        source = generate_source()
        # write-then-rename so that concurrent test processes never import a half-written file
        fd, tmp = tempfile.mkstemp(dir=folder, suffix=".tmp")
        with os.fdopen(fd, "w") as fh:
            fh.write(source)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
        for stale in folder.glob("kane_oracle_*.py"):  # derivations of older sources
            if stale != path:
                stale.unlink(missing_ok=True)
    modname = f"_fastbowl_kane_oracle_{source_hash()}"
    if modname in sys.modules:
        return sys.modules[modname]
    spec = importlib.util.spec_from_file_location(modname, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    sys.modules[modname] = module
    return module


if __name__ == "__main__":
    start = time.perf_counter()
    mod = load()
    print(f"oracle module ready in {time.perf_counter() - start:.1f} s "
          f"(derive {mod.DERIVE_SECONDS} s, codegen {mod.CODEGEN_SECONDS} s): {cache_dir()}")
