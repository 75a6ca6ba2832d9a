"""The equations of motion at one state, for checks against independent derivations."""

from __future__ import annotations

import numpy as np

from fastbowl.simulate.kernel import NQ, TRUNK, assemble, kinematics, new_work, trunk_functions


def full_mass_matrix_forcing(model, t: float, q: np.ndarray, u: np.ndarray, tau: np.ndarray,
                             x0: np.ndarray, ball_on: bool = True, contact_on: bool = True):
    """Mass matrix M (33 x 33) and forcing F (33,) of the full model: M udot = F.

    q, u: the 33 full coordinates and speeds (layout.COORDS; the 13 joints are all coordinates
    here); tau: 13 joint torques (q-positive sense) added to the joint rows; x0: touchdown x of
    the 6 contact points (front toe, MTP, heel, back toe, MTP, heel; NaN = use the current x).
    F contains gravity, contact, wobbling and hand-ball springs, joint torques and the
    velocity-product (bias) terms. ``t`` is unused (the full system has no explicit time).
    """
    q = np.asarray(q, float)
    u = np.asarray(u, float)
    if q.shape != (NQ,) or u.shape != (NQ,):
        raise ValueError(f"q and u must have shape ({NQ},)")
    w = new_work()
    w.q[:] = q
    w.u[:] = u
    w.tau[:] = np.asarray(tau, float)
    trunk_functions(model.kd, q[TRUNK], w.fv, w.fd, w.fdd)
    kinematics(model.kd, w)
    assemble(model.kd, w, np.asarray(x0, float), ball_on, contact_on)
    return w.M.copy(), w.F.copy()
