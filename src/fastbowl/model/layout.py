"""The one table of names and orders of the thesis model; every array size is derived here.

The model is the planar 16-segment body of Felton (2014), Appendix 12: the root is the front toe
P1 (q1, q2), the orientation root is the trunk (q3), every other body hangs off them through
joints. We keep all 13 joints as "full" coordinates (q21..q29 of the Autolev code, then its
prescribed angles AXM, AML, ALK, AGF); a simulation mode decides which are free and which are
driven by a time history.

This module owns: the joint order (``JOINTS``), the anatomical angle <-> joint coordinate mapping
(``ANATOMICAL``), the order of the anatomical angles the muscle kernels read (``MUSCLE_ANGLES``),
the torque generators (``GENERATOR_TABLE``), the coordinates, absolute angles, points, bodies,
springs and contact points, and the sizes derived from them (``N_JOINTS``, ``N_GEN``...). It
imports nothing from the package (bowler.py, muscles/, subject/, performance/ import it), and its
tables are frozen into the compiled kernels (fastbowl.simulate.jitcache hashes it).
"""

from __future__ import annotations

import math

# ---- joints ----------------------------------------------------------------------------------
#: The 13 joints, in the order of the simulator's joint coordinates (q21..q29, then AXM, AML, ALK,
#: AGF of the Autolev code).
JOINTS = (
    "front_mtp", "front_ankle", "front_knee", "front_hip", "back_hip", "front_shoulder",
    "bowling_wrist", "bowling_elbow", "bowling_shoulder", "back_mtp", "back_ankle", "back_knee",
    "front_elbow",
)
N_JOINTS = len(JOINTS)                       # 13
#: joints the torque generators and passive torques act on (q21..q29), free in torque mode
TORQUE_JOINTS = JOINTS[:9]
N_TORQUE_JOINTS = len(TORQUE_JOINTS)         # 9
#: joints driven by their angle history in both modes
DRIVEN_IN_TORQUE_MODE = JOINTS[9:]

#: Anatomical angle A of each joint from its coordinate q and the massless segments' orientations
#: ARE (pelvis) and ASE (shoulders), functions of the trunk angle (conventions.md section 5):
#: ``A = sign * q + offset + F`` with F the named function's value (None: no function). Appendix 12:
#: AABF = pi + q21, ABCF = pi + q22, ACDF = pi - q23, ADRF = ARE + q24 - pi, AKRF = ARE + q25 - pi,
#: AFSE = pi + ASE + q26, AJIF = pi - q27, AIHF = pi - q28, AHSE = pi + ASE + q29; the four
#: angle-driven joints mirror their front/bowling partners (pi + AXM, pi + AML, pi - ALK, pi - AGF).
ANATOMICAL = {
    "front_mtp": (1.0, math.pi, None),
    "front_ankle": (1.0, math.pi, None),
    "front_knee": (-1.0, math.pi, None),
    "front_hip": (1.0, -math.pi, "ARE"),
    "back_hip": (1.0, -math.pi, "ARE"),
    "front_shoulder": (1.0, math.pi, "ASE"),
    "bowling_wrist": (-1.0, math.pi, None),
    "bowling_elbow": (-1.0, math.pi, None),
    "bowling_shoulder": (1.0, math.pi, "ASE"),
    "back_mtp": (1.0, math.pi, None),
    "back_ankle": (1.0, math.pi, None),
    "back_knee": (-1.0, math.pi, None),
    "front_elbow": (-1.0, math.pi, None),
}
#: The inverse, joint -> (sign, constant, (function, sign) or None):
#: ``q = sign * A + constant + function_sign * F`` (sign is +-1, so it is its own inverse).
ANATOMICAL_TO_Q = {j: (s, -s * c, None if f is None else (f, -s))
                   for j, (s, c, f) in ANATOMICAL.items()}


def anatomical_angle(joint: str, q, f=0.0):
    """A from q (and F, the value of the joint's function of the trunk angle; ignored for a joint
    without one); numpy arrays or floats. Evaluated as ``(sign * q + offset) + F``."""
    s, c, func = ANATOMICAL[joint]
    a = s * q + c
    return a if func is None else a + f


def joint_coordinate(joint: str, a, f=0.0, *, rate: bool = False):
    """q from A (the inverse of anatomical_angle); ``rate``: dq/dt from dA/dt and dF/dt (no
    constant; F ignored for a joint without a function). Evaluated as
    ``(sign * A + constant) + function_sign * F``."""
    s, c, fs = ANATOMICAL_TO_Q[joint]
    q = s * a + (0.0 if rate else c)
    return q if fs is None else q + fs[1] * f


#: Order of the anatomical angles the muscle kernels read (``ang[N_JOINTS]``, fastbowl.muscles):
#: the torque-driven joints grouped by limb, then the angle-driven ones. Autolev names in
#: MUSCLE_ANGLE_CODES.
MUSCLE_ANGLES = ("front_mtp", "front_ankle", "front_knee", "front_hip", "back_hip",
                 "front_shoulder", "bowling_shoulder", "bowling_elbow", "bowling_wrist",
                 "back_mtp", "back_ankle", "back_knee", "front_elbow")
MUSCLE_ANGLE_CODES = ("AABF", "ABCF", "ACDF", "ADRF", "AKRF", "AFSE", "AHSE", "AIHF", "AJIF",
                      "-", "-", "-", "-")

# ---- torque generators (thesis section 6.2) --------------------------------------------------
#: (action, joint, flexor or extensor, sign): each generator works on its own angle
#: ``offset + sign * A`` of its joint's anatomical angle A, which grows as its muscle group
#: lengthens: +1 for the flexor (the Autolev 'F'-form angle; the ankle's dorsiflexor), -1 for the
#: extensor (2 pi - F; the plantarflexor). The first N_SEC have a series elastic component (rows of
#: the CC angles); the last, the bowling shoulder extensor, is a lone torque T0 A(t) (6.2.3) whose
#: sign is that of its torque on its coordinate (+1: it drives AHSE up, +q29).
GENERATOR_TABLE = (
    ("front_ankle_dorsiflexion", "front_ankle", "flexor", 1.0),
    ("front_ankle_plantarflexion", "front_ankle", "extensor", -1.0),
    ("front_knee_flexion", "front_knee", "flexor", 1.0),
    ("front_knee_extension", "front_knee", "extensor", -1.0),
    ("front_hip_flexion", "front_hip", "flexor", 1.0),
    ("front_hip_extension", "front_hip", "extensor", -1.0),
    ("back_hip_flexion", "back_hip", "flexor", 1.0),
    ("back_hip_extension", "back_hip", "extensor", -1.0),
    ("front_shoulder_flexion", "front_shoulder", "flexor", 1.0),
    ("front_shoulder_extension", "front_shoulder", "extensor", -1.0),
    ("bowling_wrist_flexion", "bowling_wrist", "flexor", 1.0),
    ("bowling_wrist_extension", "bowling_wrist", "extensor", -1.0),
    ("bowling_shoulder_extension", "bowling_shoulder", "extensor", 1.0),
)
#: rows of the packed generator and activation arrays (gen, act): every action
ACTIONS = tuple(g[0] for g in GENERATOR_TABLE)
N_GEN = len(ACTIONS)                          # 13
#: the generators with a series elastic component (order of the CC angles theta_cc, dcc)
SEC_GENERATORS = ACTIONS[:-1]
N_SEC = len(SEC_GENERATORS)                   # 12
#: row of the bowling shoulder extensor
BOWLING_SHOULDER_GEN = ACTIONS.index("bowling_shoulder_extension")
#: columns of an activation profile (fastbowl.muscles.activation): a0, a1, ts1, tr1, a2, ts2, tr2
ACTIVATION_COLUMNS = ("a0", "a1", "ts1", "tr1", "a2", "ts2", "tr2")
N_ACT_PAR = len(ACTIVATION_COLUMNS)           # 7

# ---- generalised coordinates (full set, 33) ----------------------------------------------------
COORDS = (
    "toe_x", "toe_y", "trunk",                        # q1, q2, q3
    "wc_rot", "wc_along", "wc_perp",                  # q4, q5, q6 front-shank wobbling mass
    "wd_rot", "wd_along", "wd_perp",                  # q7, q8, q9 front thigh
    "we_rot", "we_along", "we_perp",                  # q10, q11, q12 trunk
    "wk_rot", "wk_along", "wk_perp",                  # q13, q14, q15 back thigh
    "wl_rot", "wl_along", "wl_perp",                  # q16, q17, q18 back shank
    "ball_along", "ball_perp",                        # q19, q20 ball relative to the hand end
) + JOINTS                                            # q21..q29, AXM, AML, ALK, AGF
NQ = len(COORDS)
CI = {name: i for i, name in enumerate(COORDS)}
JOINT0 = CI[JOINTS[0]]          # index of the first joint coordinate
N_ALWAYS_FREE = JOINT0          # root, trunk, wobbling and ball are always free

# ---- functions of the trunk angle ----------------------------------------------------------------
FUNCS = ("ARE", "ASE", "lr", "ls", "le", "lsr")
FI = {n: i for i, n in enumerate(FUNCS)}
FUNC_SOURCES = ("pelvis_orientation", "shoulder_orientation", "pelvis_length", "shoulder_length",
                "trunk_head_length", "hip_shoulder_length")

# ---- absolute angles: name, parent, (coordinate, sign), (function, sign), constant key ---------
#: simprot(A, B, 3, q) in Autolev means theta_B = theta_A + q.
ANGLES = (
    ("e", None, ("trunk", 1.0), None, None),
    ("r", "e", None, ("ARE", -1.0), None),
    ("s", "e", None, ("ASE", -1.0), None),
    ("d", "r", ("front_hip", -1.0), None, None),
    ("c", "d", ("front_knee", -1.0), None, None),
    ("b", "c", ("front_ankle", -1.0), None, None),
    ("a", "b", ("front_mtp", -1.0), None, None),
    ("tf", "b", None, None, "front_triangle"),
    ("k", "r", ("back_hip", -1.0), None, None),
    ("l", "k", ("back_knee", -1.0), None, None),
    ("m", "l", ("back_ankle", -1.0), None, None),
    ("x", "m", ("back_mtp", -1.0), None, None),
    ("tb", "m", None, None, "back_triangle"),
    ("f", "s", ("front_shoulder", -1.0), None, None),
    ("g", "f", ("front_elbow", -1.0), None, None),
    ("h", "s", ("bowling_shoulder", -1.0), None, None),
    ("i", "h", ("bowling_elbow", -1.0), None, None),
    ("j", "i", ("bowling_wrist", -1.0), None, None),
    ("wc", "c", ("wc_rot", 1.0), None, None),
    ("wd", "d", ("wd_rot", 1.0), None, None),
    ("we", "e", ("we_rot", 1.0), None, None),
    ("wk", "k", ("wk_rot", 1.0), None, None),
    ("wl", "l", ("wl_rot", 1.0), None, None),
)
AI = {a[0]: i for i, a in enumerate(ANGLES)}

# ---- points: name -> (parent, angle, perpendicular?, length spec) -----------------------------
# length spec: ("const", key, scale) | ("func", function, scale_key_or_number) | ("coord", coordinate)
# Keys are resolved from the bowler in build.py. Public names (second element) are what results show.
POINTS = (
    # joint centres and contact points
    ("P1", "front_toe", None, None, 0, None),
    ("P2", "front_mtp", "P1", "a", 0, ("const", "la", 1.0)),
    ("P3", "front_ankle", "P2", "b", 0, ("const", "lb1", 1.0)),
    ("P4", "front_heel", "P2", "tf", 0, ("const", "lb2", 1.0)),
    ("P5", "front_knee", "P3", "c", 0, ("const", "lc", 1.0)),
    ("P6", "front_hip", "P5", "d", 0, ("const", "ld", 1.0)),
    ("P7", "hip_centre", "P6", "r", 0, ("func", "lr", 0.5)),
    ("P8", "back_hip", "P6", "r", 0, ("func", "lr", 1.0)),
    ("P9", "shoulder_centre", "P7", "e", 0, ("func", "lsr", 1.0)),
    ("P10", "head_top", "P7", "e", 0, ("func", "le", 1.0)),
    ("P11", "front_shoulder", "P9", "s", 0, ("func", "ls", 0.5)),
    ("P12", "front_elbow", "P11", "f", 0, ("const", "lf", 1.0)),
    ("P13", "front_hand", "P12", "g", 0, ("const", "lg", 1.0)),
    ("P14", "bowling_shoulder", "P9", "s", 0, ("func", "ls", -0.5)),
    ("P15", "bowling_elbow", "P14", "h", 0, ("const", "lh", 1.0)),
    ("P16", "bowling_wrist", "P15", "i", 0, ("const", "li", 1.0)),
    ("P17", "bowling_hand_end", "P16", "j", 0, ("const", "lj", 1.0)),
    ("P18", "back_knee", "P8", "k", 0, ("const", "lk", -1.0)),
    ("P19", "back_ankle", "P18", "l", 0, ("const", "ll", -1.0)),
    ("P21", "back_mtp", "P19", "m", 0, ("const", "lm1", -1.0)),
    ("P20", "back_heel", "P21", "tb", 0, ("const", "lm2", 1.0)),
    ("P22", "back_toe", "P21", "x", 0, ("const", "lx", -1.0)),
    ("BALLa", None, "P17", "j", 0, ("coord", "ball_along")),
    ("BALL", "ball", "BALLa", "j", 1, ("coord", "ball_perp")),
    # where the hand holds the ball (the hand-ball springs' anchor on the hand)
    ("GRIP", None, "P17", "j", 0, ("const", "ball_rest", 1.0)),
    # centres of mass of the rigid bodies
    ("AO", None, "P2", "a", 0, ("const", "com_a", -1.0)),
    ("BOa", None, "P2", "tf", 0, ("const", "com_b_along", 1.0)),
    ("BO", None, "BOa", "tf", 1, ("const", "com_b_normal", -1.0)),
    ("CO", None, "P5", "c", 0, ("const", "com_c", -1.0)),
    ("DO", None, "P6", "d", 0, ("const", "com_d", -1.0)),
    ("EO", None, "P7", "e", 0, ("func", "le", "frac_e")),
    ("FO", None, "P11", "f", 0, ("const", "com_f", 1.0)),
    ("GO", None, "P12", "g", 0, ("const", "com_g", 1.0)),
    ("HO", None, "P14", "h", 0, ("const", "com_h", 1.0)),
    ("IO", None, "P15", "i", 0, ("const", "com_i", 1.0)),
    ("JO", None, "P16", "j", 0, ("const", "com_j", 1.0)),
    ("KO", None, "P8", "k", 0, ("const", "com_k", -1.0)),
    ("LO", None, "P18", "l", 0, ("const", "com_l", -1.0)),
    ("MOa", None, "P21", "tb", 0, ("const", "com_m_along", 1.0)),
    ("MO", None, "MOa", "tb", 1, ("const", "com_m_normal", -1.0)),
    ("XO", None, "P21", "x", 0, ("const", "com_x", -1.0)),
    # wobbling masses: bottom attachment (offset by two coordinates), COM, top end
    ("P23a", None, "P3", "c", 0, ("coord", "wc_along")),
    ("P23", None, "P23a", "c", 1, ("coord", "wc_perp")),
    ("WCO", None, "P23", "wc", 0, ("const", "lwco", 1.0)),
    ("P24", None, "P23", "wc", 0, ("const", "lc", 1.0)),
    ("P25a", None, "P5", "d", 0, ("coord", "wd_along")),
    ("P25", None, "P25a", "d", 1, ("coord", "wd_perp")),
    ("WDO", None, "P25", "wd", 0, ("const", "lwdo", 1.0)),
    ("P26", None, "P25", "wd", 0, ("const", "ld", 1.0)),
    ("P31a", None, "P7", "e", 0, ("coord", "we_along")),
    ("P31", None, "P31a", "e", 1, ("coord", "we_perp")),
    ("WEO", None, "P31", "we", 0, ("func", "lsr", "frac_we")),
    ("P32", None, "P31", "we", 0, ("func", "lsr", 1.0)),
    ("P29a", None, "P18", "k", 0, ("coord", "wk_along")),
    ("P29", None, "P29a", "k", 1, ("coord", "wk_perp")),
    ("WKO", None, "P29", "wk", 0, ("const", "lwko", 1.0)),
    ("P30", None, "P29", "wk", 0, ("const", "lk", 1.0)),
    ("P27a", None, "P19", "l", 0, ("coord", "wl_along")),
    ("P27", None, "P27a", "l", 1, ("coord", "wl_perp")),
    ("WLO", None, "P27", "wl", 0, ("const", "lwlo", 1.0)),
    ("P28", None, "P27", "wl", 0, ("const", "ll", 1.0)),
)
PI = {p[0]: i for i, p in enumerate(POINTS)}
PUBLIC_POINTS = tuple((p[1], PI[p[0]]) for p in POINTS if p[1] is not None)

# ---- bodies with mass: name, segment key in the bowler, COM point, angle (None = particle) -----
BODIES = (
    ("front_toes", "segments", "AO", "a"),
    ("front_foot", "segments", "BO", "b"),
    ("front_shank", "segments", "CO", "c"),
    ("front_thigh", "segments", "DO", "d"),
    ("trunk_head", "segments", "EO", "e"),
    ("front_upper_arm", "segments", "FO", "f"),
    ("front_forearm_hand", "segments", "GO", "g"),
    ("bowling_upper_arm", "segments", "HO", "h"),
    ("bowling_forearm", "segments", "IO", "i"),
    ("bowling_hand", "segments", "JO", "j"),
    ("back_thigh", "segments", "KO", "k"),
    ("back_shank", "segments", "LO", "l"),
    ("back_foot", "segments", "MO", "m"),
    ("back_toes", "segments", "XO", "x"),
    ("front_shank", "wobbling", "WCO", "wc"),
    ("front_thigh", "wobbling", "WDO", "wd"),
    ("trunk", "wobbling", "WEO", "we"),
    ("back_thigh", "wobbling", "WKO", "wk"),
    ("back_shank", "wobbling", "WLO", "wl"),
    ("ball", "ball", "BALL", None),
)

# ---- wobbling springs: (rigid-side point, wobbling-side point, wobbling element) ---------------
SPRINGS = (
    ("P3", "P23", "front_shank"), ("P5", "P24", "front_shank"),
    ("P5", "P25", "front_thigh"), ("P6", "P26", "front_thigh"),
    ("P7", "P31", "trunk"), ("P9", "P32", "trunk"),
    ("P19", "P27", "back_shank"), ("P18", "P28", "back_shank"),
    ("P18", "P29", "back_thigh"), ("P8", "P30", "back_thigh"),
)
#: springs grouped per wobbling element (pairs of spring indices), in the WOBBLING order of the bowler
WOBBLE_SPRING_PAIRS = {"front_shank": (0, 1), "front_thigh": (2, 3), "trunk": (4, 5),
                       "back_shank": (6, 7), "back_thigh": (8, 9)}

# ---- contact points: (point, foot, point name) ------------------------------------------------
CONTACTS = (
    ("P1", "front", "toe"), ("P2", "front", "mtp"), ("P4", "front", "heel"),
    ("P22", "back", "toe"), ("P21", "back", "mtp"), ("P20", "back", "heel"),
)
N_CONTACT = len(CONTACTS)                     # 6
N_SPRINGS = len(SPRINGS)                      # 10

