"""Numbers for the Kane oracle, read straight from a bowler TOML (docs/bowler-format.md).

Deliberately not through ``fastbowl.bowler``/``fastbowl.model``: reading the file a second time
also checks the core's reading of it. ``OracleModel`` wraps the generated module of
``kane_model.py`` with these numbers: ``mass_matrix_forcing(q, u, tau, x0)`` etc.
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import numpy as np

import kane_model

#: thesis body letter -> bowler-file segment name
RIGID_SEGMENTS = {
    "a": "front_toes", "b": "front_foot", "c": "front_shank", "d": "front_thigh",
    "e": "trunk_head", "f": "front_upper_arm", "g": "front_forearm_hand",
    "h": "bowling_upper_arm", "i": "bowling_forearm", "j": "bowling_hand",
    "k": "back_thigh", "l": "back_shank", "m": "back_foot", "x": "back_toes",
}
WOBBLING_MASSES = {"wc": "front_shank", "wd": "front_thigh", "we": "trunk", "wk": "back_thigh",
                   "wl": "back_shank"}
#: contact point -> (foot, point) in [contact.<foot>.<point>]
CONTACT_TABLES = {"P1": ("front", "toe"), "P2": ("front", "mtp"), "P4": ("front", "heel"),
                  "P22": ("back", "toe"), "P21": ("back", "mtp"), "P20": ("back", "heel")}
#: trunk function -> ([trunk_functions.<name>], constant added)
TRUNK_TABLES = {"ARE": ("pelvis_orientation", -math.pi / 2),
                "ASE": ("shoulder_orientation", math.pi / 2),
                "lr": ("pelvis_length", 0.0), "ls": ("shoulder_length", 0.0),
                "le": ("trunk_head_length", 0.0), "lsr": ("hip_shoulder_length", 0.0)}


def builtin_bowler_path(name: str = "felton2014") -> Path:
    """The built-in bowler file, found next to the package (not through its loader)."""
    import fastbowl.bowlers

    return Path(fastbowl.bowlers.__file__).resolve().parent / f"{name}.toml"


def constants_from_bowler(data: dict) -> dict[str, float]:
    """The oracle's constants (``kane_model.constant_names()``) from a parsed bowler file."""
    seg, wob = data["segments"], data["wobbling"]
    c: dict[str, float] = {}
    for letter, name in RIGID_SEGMENTS.items():
        c[f"m_{letter}"] = seg[name]["mass"]
        c[f"I_{letter}"] = seg[name]["inertia"]
    for letter, name in WOBBLING_MASSES.items():
        c[f"m_{letter}"] = wob[name]["mass"]
        c[f"I_{letter}"] = wob[name]["inertia"]
        c[f"kw_{letter}"] = wob[name]["stiffness"]
        c[f"cw_{letter}"] = wob[name]["damping"]
    c["m_ball"] = data["ball"]["mass"]
    c["k_ball"] = data["ball"]["stiffness"]
    c["c_ball"] = data["ball"]["damping"]
    c["ball_from_wrist"] = data["ball"]["distance_from_wrist"]
    # where the hand's reaction to the ball spring acts (see kane_model.py): the spring's anchor
    # G = P17 + q19_0 J1 on the hand (the lead's corrected spec)
    c["ball_reaction_anchor"] = 1.0
    c["ball_reaction_at_ball"] = 0.0

    for sym, name in [("la", "front_toes"), ("lb1", "front_foot"), ("lc", "front_shank"),
                      ("ld", "front_thigh"), ("lf", "front_upper_arm"),
                      ("lg", "front_forearm_hand"), ("lh", "bowling_upper_arm"),
                      ("li", "bowling_forearm"), ("lj", "bowling_hand"), ("lk", "back_thigh"),
                      ("ll", "back_shank"), ("lm1", "back_foot"), ("lx", "back_toes")]:
        c[sym] = seg[name]["length"]
    c["lb2"] = seg["front_foot"]["mtp_heel"]
    c["thetaF"] = seg["front_foot"]["triangle_angle"]
    c["lm2"] = seg["back_foot"]["mtp_heel"]
    c["thetaB"] = seg["back_foot"]["triangle_angle"]

    for letter in "acdfghijklx":
        c[f"com_{letter}"] = seg[RIGID_SEGMENTS[letter]]["com"]
    c["com_b_heel"] = seg["front_foot"]["com_along_heel"]
    c["com_b_normal"] = seg["front_foot"]["com_normal"]
    c["com_m_heel"] = seg["back_foot"]["com_along_heel"]
    c["com_m_normal"] = seg["back_foot"]["com_normal"]
    # the trunk's COMs stay at a fixed fraction of the variable length (thesis section 4.2.1)
    c["frac_e"] = seg["trunk_head"]["com"] / seg["trunk_head"]["length"]
    c["frac_we"] = wob["trunk"]["com"] / wob["trunk"]["length"]
    for letter in ("wc", "wd", "wk", "wl"):
        c[f"com_{letter}"] = wob[WOBBLING_MASSES[letter]]["com"]

    for point, (foot, where) in CONTACT_TABLES.items():
        tab = data["contact"][foot][where]
        c[f"rho_{point}"] = tab["natural_length"]
        c[f"kv_{point}"] = tab["vertical_stiffness"]
        c[f"cv_{point}"] = tab["vertical_damping"]
        c[f"kh_{point}"] = tab["horizontal_stiffness"]
        c[f"ch_{point}"] = tab["horizontal_damping"]
    c["g"] = data["gravity"]["g"]
    missing = set(kane_model.constant_names()) - set(c)
    assert not missing, missing
    return c


def fourier(table: dict, x: float) -> tuple[float, float, float]:
    """f, df/dx, d2f/dx2 of a0 + sum_n [a_n cos(n w x) + b_n sin(n w x)] at x."""
    w = table["omega"]
    f, d1, d2 = table["a0"], 0.0, 0.0
    for n, (an, bn) in enumerate(zip(table["a"], table["b"]), start=1):
        c, s = math.cos(n * w * x), math.sin(n * w * x)
        f += an * c + bn * s
        d1 += n * w * (-an * s + bn * c)
        d2 += -((n * w) ** 2) * (an * c + bn * s)
    return f, d1, d2


class OracleModel:
    """The generated Kane model with one bowler's numbers attached."""

    def __init__(self, bowler_path: Path | str, constants: dict[str, float] | None = None):
        self.path = Path(bowler_path)
        with open(self.path, "rb") as fh:
            self.data = tomllib.load(fh)
        self.constants = constants_from_bowler(self.data)
        if constants:
            self.constants.update(constants)
        self.module = kane_model.load()
        self.p = np.array([self.constants[n] for n in kane_model.constant_names()])
        self.frozen_trunk = None

    def with_constants(self, **changes) -> "OracleModel":
        """A copy with some constants replaced (e.g. damping or contact off)."""
        new = object.__new__(OracleModel)
        new.path, new.data, new.module = self.path, self.data, self.module
        new.constants = dict(self.constants, **changes)
        new.p = np.array([new.constants[n] for n in kane_model.constant_names()])
        new.frozen_trunk = self.frozen_trunk
        return new

    def with_frozen_trunk(self, q3: float) -> "OracleModel":
        """A copy whose six trunk functions are held at their values at q3 (zero derivatives).
        Only then is the model invariant under a rigid rotation, so that the angular momentum
        about the COM is conserved in flight."""
        new = self.with_constants()
        values = self.trunk_inputs(q3)
        values[1::3] = 0.0
        values[2::3] = 0.0
        new.frozen_trunk = values
        return new

    def trunk_inputs(self, q3: float) -> np.ndarray:
        """Value, first and second q3-derivative of ARE, ASE, lr, ls, le, lsr at q3 (18,)."""
        if self.frozen_trunk is not None:
            return self.frozen_trunk.copy()
        out = []
        for name in kane_model.TRUNK_FUNCTIONS:
            table, offset = TRUNK_TABLES[name]
            f, d1, d2 = fourier(self.data["trunk_functions"][table], q3)
            out += [f + offset, d1, d2]
        return np.array(out)

    def mass_matrix_forcing(self, q, u, tau, x0):
        """M (33, 33) and F (33,) with M u' = F."""
        return self.module.mass_matrix_forcing(q, u, self.p, self.trunk_inputs(q[2]), tau, x0)

    def accelerations(self, q, u, tau, x0):
        M, F = self.mass_matrix_forcing(q, u, tau, x0)
        return np.linalg.solve(M, F)

    def energy(self, q, u):
        """(kinetic, potential) in J; potential = gravity + wobbling springs k s^4/4 + ball spring."""
        return self.module.energy(q, u, self.p, self.trunk_inputs(q[2]))

    def contact_kinematics(self, q, u):
        """(6, 4): x, y, x', y' of P1, P2, P4, P22, P21, P20."""
        return self.module.contact_kinematics(q, u, self.p, self.trunk_inputs(q[2]))

    def contact_forces(self, q, u, x0):
        """(6, 2): horizontal and vertical ground force on P1, P2, P4, P22, P21, P20 (N)."""
        return self.module.contact_forces(q, u, self.p, self.trunk_inputs(q[2]), x0)

    def momentum(self, q, u):
        """(5,): COM x, y (m), linear momentum x, y (kg m/s), angular momentum about O (kg m2/s)."""
        return self.module.momentum(q, u, self.p, self.trunk_inputs(q[2]))

    def total_mass(self) -> float:
        c = self.constants
        return sum(c[f"m_{b}"] for b in kane_model.RIGID + kane_model.WOBBLING) + c["m_ball"]
