"""Butcher tableaus of the explicit Runge-Kutta methods the integrator can use.

Each states its order. The choice of default is measured, not assumed: see bench/integrators.py
and docs/simulator.md.
"""

from __future__ import annotations

import numpy as np

from fastbowl.simulate.integrator import Tableau


def _tab(a, b, bhat, c, order, fsal, adaptive=True):
    a = np.array(a, dtype=float)
    b = np.array(b, dtype=float)
    e = b - np.array(bhat, dtype=float) if adaptive else np.zeros_like(b)
    return Tableau(a, b, e, np.array(c, dtype=float), order, fsal, adaptive)


def kutta_merson() -> Tableau:
    """Merson (1957) 4th-order, 5 stages, with Merson's error estimate (the thesis's integrator)."""
    a = [[0, 0, 0, 0, 0],
         [1 / 3, 0, 0, 0, 0],
         [1 / 6, 1 / 6, 0, 0, 0],
         [1 / 8, 0, 3 / 8, 0, 0],
         [1 / 2, 0, -3 / 2, 2, 0]]
    b = [1 / 6, 0, 0, 2 / 3, 1 / 6]
    bhat = [1 / 10, 0, 3 / 10, 2 / 5, 1 / 5]  # E = (2k1 - 9k3 + 8k4 - k5) h / 30
    return _tab(a, b, bhat, [0, 1 / 3, 1 / 3, 1 / 2, 1], 3, False)


def dopri5() -> Tableau:
    """Dormand & Prince (1980) 5(4), 7 stages, first-same-as-last."""
    a = [[0, 0, 0, 0, 0, 0, 0],
         [1 / 5, 0, 0, 0, 0, 0, 0],
         [3 / 40, 9 / 40, 0, 0, 0, 0, 0],
         [44 / 45, -56 / 15, 32 / 9, 0, 0, 0, 0],
         [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729, 0, 0, 0],
         [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656, 0, 0],
         [35 / 384, 0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84, 0]]
    b = [35 / 384, 0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84, 0]
    bhat = [5179 / 57600, 0, 7571 / 16695, 393 / 640, -92097 / 339200, 187 / 2100, 1 / 40]
    return _tab(a, b, bhat, [0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1, 1], 4, True)


def bogacki_shampine() -> Tableau:
    """Bogacki & Shampine (1989) 3(2), 4 stages, first-same-as-last."""
    a = [[0, 0, 0, 0], [1 / 2, 0, 0, 0], [0, 3 / 4, 0, 0], [2 / 9, 1 / 3, 4 / 9, 0]]
    b = [2 / 9, 1 / 3, 4 / 9, 0]
    bhat = [7 / 24, 1 / 4, 1 / 3, 1 / 8]
    return _tab(a, b, bhat, [0, 1 / 2, 3 / 4, 1], 2, True)


def rk4() -> Tableau:
    """Classical 4th-order Runge-Kutta at a fixed step (no error control)."""
    a = [[0, 0, 0, 0], [1 / 2, 0, 0, 0], [0, 1 / 2, 0, 0], [0, 0, 1, 0]]
    b = [1 / 6, 1 / 3, 1 / 3, 1 / 6]
    return _tab(a, b, b, [0, 1 / 2, 1 / 2, 1], 4, False, adaptive=False)


METHODS = {"kutta_merson": kutta_merson, "dopri5": dopri5, "bs3": bogacki_shampine, "rk4": rk4}
ORDERS = {"kutta_merson": 4, "dopri5": 5, "bs3": 3, "rk4": 4}  # order of the propagated solution
