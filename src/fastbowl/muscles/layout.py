"""Names and orders of the muscle kernels' arrays, all from the one table in
:mod:`fastbowl.model.layout` (no numba, no numpy)."""

from fastbowl.model import layout as _L

#: Anatomical angles in ``ang`` (float64[13]); the Autolev code names are in ANGLE_CODES.
ANGLES = _L.MUSCLE_ANGLES
ANGLE_CODES = _L.MUSCLE_ANGLE_CODES

#: Generalised coordinates of ``tau_out`` (float64[9]) and their joints.
TAU_JOINTS = _L.TORQUE_JOINTS
TAU_COORDS = tuple(f"q{21 + i}" for i in range(len(TAU_JOINTS)))
N_TAU = len(TAU_JOINTS)

#: The 12 generators with a series elastic component (order of theta_cc, dcc_out, gen/act rows).
GENERATORS = _L.SEC_GENERATORS
#: Rows of ``gen`` and ``act``: the 12 generators, then the bowling shoulder extensor (row 12).
ACTIONS = _L.ACTIONS
N_SEC = _L.N_SEC
N_GEN = _L.N_GEN
BOWLING_SHOULDER = _L.BOWLING_SHOULDER_GEN

#: Default angle offset of each SEC generator (rad; the packed column THOFF unless a bowler file
#: gives ``theta_offset``): F-form 0, E-form 2 pi (E = 2 pi - F); the shoulders are shifted by
#: pi (flexor: AFSE - pi, extensor: 3 pi - AFSE), see docs/torque-model.md.
_PI = 3.141592653589793
GEN_OFFSET = (0.0, 2 * _PI, 0.0, 2 * _PI, 0.0, 2 * _PI, 0.0, 2 * _PI, -_PI, 3 * _PI, 0.0, 2 * _PI)
