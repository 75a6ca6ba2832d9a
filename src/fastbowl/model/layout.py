"""Fixed layout of the thesis model: coordinate, angle, point and body indices.

The model is the planar 16-segment body of Felton (2014), Appendix 12: the root is the front toe
P1 (q1, q2), the orientation root is the trunk (q3), every other body hangs off them through
joints. We keep all 13 joints as "full" coordinates (q21..q29 of the Autolev code, then its
prescribed angles AXM, AML, ALK, AGF); a simulation mode decides which are free and which are
driven by a time history.
"""

from __future__ import annotations

from fastbowl.bowler import JOINTS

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
