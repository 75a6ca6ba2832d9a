"""Foot-ground contact (thesis eqs 4.2-4.4) and the touchdown / take-off bookkeeping.

Each contact point (layout.CONTACTS: toe, MTP and heel of each foot) has five parameters
(``contact_par`` row: natural length, vertical stiffness kv, vertical damping cv, horizontal
stiffness kh, horizontal damping ch). A point below its natural length (penetration
pen = natural length - y > 0) is pushed up by a spring-damper whose damping scales with the
penetration, Ry = kv pen - cv pen vy (eq 4.2), and the ground cannot pull (Ry >= 0); the
horizontal force scales with the vertical one, Rx = (-kh (x - x0) - ch vx) Ry (eqs 4.3-4.4),
with x0 the point's touchdown position, so both vanish at touchdown and take-off.

The touchdown position is discrete state, carried between integration steps and never changed
inside one (initial_contact, contact_update).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from fastbowl.model.layout import N_CONTACT


@njit(cache=True, inline="always")
def penetration(natural_length, y):
    """How far (m) a contact point at height y is below its natural length (> 0: in contact)."""
    return natural_length - y


@njit(cache=True, inline="always")
def contact_force(natural_length, kv, cv, kh, ch, x, y, vx, vy, x0):
    """(on, Rx, Ry): the ground reaction (N) on a contact point at (x, y) m moving at (vx, vy) m/s
    that touched down at x0 (NaN: touching down during this step, the horizontal spring then acts
    from the current x). ``on``: the point is in contact (pen > 0 with kv > 0); else Rx = Ry = 0."""
    pen = penetration(natural_length, y)
    if pen > 0.0 and kv > 0.0:
        ry = kv * pen - cv * pen * vy
        if ry < 0.0:
            ry = 0.0
        xr = x0
        if xr != xr:  # NaN: touching down during this step
            xr = x
        rx = (-kh * (x - xr) - ch * vx) * ry
        return True, rx, ry
    return False, 0.0, 0.0


@njit(cache=True, inline="always")
def contact_energy(natural_length, kv, y):
    """Energy (J) stored in a contact point's vertical spring at height y (the damping and the
    horizontal force are dissipative or carry no potential of their own)."""
    pen = penetration(natural_length, y)
    if pen > 0.0:
        return 0.5 * kv * pen * pen
    return 0.0


@njit(cache=True, no_cpython_wrapper=True, no_cfunc_wrapper=True, _nrt=False)
def initial_contact(kd, w, x0, inside, pen_prev, xprev):
    """Contact state at the first state (kinematics in w): a point already below its natural
    length is in contact, touched down where it is."""
    for i in range(N_CONTACT):
        p = kd.contact_pt[i]
        pen_prev[i] = penetration(kd.contact_par[i, 0], w.pos[p, 1])
        xprev[i] = w.pos[p, 0]
        if pen_prev[i] > 0.0:
            inside[i] = True
            x0[i] = xprev[i]


@njit(cache=True, no_cpython_wrapper=True, no_cfunc_wrapper=True, _nrt=False)
def contact_update(kd, w, x0, inside, pen_prev, xprev, bounces):
    """After an accepted step (kinematics at the new state in w): touchdown/take-off bookkeeping.
    A touchdown inside the step sets x0 where the penetration crossed zero (linear between the
    steps); a take-off resets x0 to NaN and counts a bounce.

    Returns True if the discrete state changed (the right-hand side must be re-evaluated).
    """
    changed = False
    for i in range(N_CONTACT):
        p = kd.contact_pt[i]
        pen = penetration(kd.contact_par[i, 0], w.pos[p, 1])
        xx = w.pos[p, 0]
        if pen > 0.0 and not inside[i]:
            # touchdown inside the last step: x0 where the penetration crossed zero (linear)
            lam = 1.0
            if pen_prev[i] < 0.0:
                lam = -pen_prev[i] / (pen - pen_prev[i])
            x0[i] = xprev[i] + lam * (xx - xprev[i])
            inside[i] = True
            changed = True
        elif pen <= 0.0 and inside[i]:
            inside[i] = False
            x0[i] = np.nan
            bounces[i] += 1
            changed = True
        pen_prev[i] = pen
        xprev[i] = xx
    return changed
