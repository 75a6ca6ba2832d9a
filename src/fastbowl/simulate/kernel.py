"""The compiled core, by role (this module re-exports them; api.py and integrator.py import it):

- fastbowl.simulate.kinematics: the work arrays, trunk functions, drivers, anatomical angles;
- fastbowl.simulate.reference: the full-coordinate reference path (kinematics, assemble,
  reduce_system, driving_torques), kept readable;
- fastbowl.simulate.free: the free-coordinate fast path the integrator runs (free_tables,
  free_system);
- fastbowl.simulate.linalg: the Cholesky solves;
- fastbowl.forces: the force laws (foot contact, wobbling masses, hand-ball grip), each once.

All functions are numba-compiled; nothing symbolic and no Python objects in the hot path.
"""

from fastbowl.simulate.free import (MAXNZ, FreeTables, free_system, free_tables,  # noqa: F401
                                    full_from_free)
from fastbowl.simulate.kinematics import (ANGLE_J, BALL_ALONG, BALL_PERP, J0, NA, NB, NF,  # noqa: F401
                                          NP, NQ, TRUNK, Work, anatomical_angles, eval_driver,
                                          fill_driven, new_work, trunk_functions)
from fastbowl.simulate.linalg import cholesky_solve, envelope_cholesky_solve  # noqa: F401
from fastbowl.simulate.reference import (assemble, driving_torques, kinematics,  # noqa: F401
                                         reduce_system)
