"""Nine-parameter maximal voluntary torque T_MVC(theta, omega) as compiled kernels.

Thesis eqs 6.1-6.5 (conventions.md section 7):

    T_MVC(theta, omega) = T_theta(theta) * T_omega(omega) * a(omega)

- ``theta`` is the generator's JOINT angle (rad; not the CC angle, after Lewis 2011), in the
  generator's own convention (it grows as the muscle group lengthens; see docs/torque-model.md).
- ``omega`` is the contractile-component (CC) angular velocity (rad/s), positive = concentric
  (shortening), negative = eccentric (lengthening).
- T_theta = max(0, 1 - k2 (theta - theta_opt)^2): the quadratic of King et al. (2006), clipped at
  zero so that a generator far from its optimum angle gives no torque instead of a negative
  (pushing) one. This is the one deliberate change from the printed formula.
- Concentric (omega >= 0): T_omega = C / (omega_c + omega) - Tc, Tc = T0 omega_c / omega_max,
  C = Tc (omega_max + omega_c)  (Hill hyperbola; negative above omega_max, -> -Tc as omega -> inf).
- Eccentric (omega < 0): T_omega = E / (omega_e - omega) + Tmax,
  omega_e = (Tmax - T0) omega_max omega_c / (k T0 (omega_max + omega_c)), E = -(Tmax - T0) omega_e,
  k = 4.3 is the eccentric/concentric slope ratio at omega = 0, Tmax = 1.4 T0.
- a(omega) = a_min + (1 - a_min) / (1 + exp(-(omega - omega_1) / m))  (a_max = 1).

Packed generator row (float64[GEN_NCOL]); one row per generator, rows stacked into ``gen``:

    ==  ============  =====================================================  ========
    col name          meaning                                                unit
    ==  ============  =====================================================  ========
     0  T0            isometric tetanic torque                               Nm
     1  TMAX          eccentric asymptote (1.4 T0 in the thesis)             Nm
     2  WMAX          omega_max, zero-torque concentric velocity             rad/s
     3  WC            omega_c, Hill asymptote                                rad/s
     4  AMIN          a_min of the differential activation                   -
     5  M             m, sigmoid rate                                        rad/s
     6  W1            omega_1, sigmoid midpoint                              rad/s
     7  K2            k2, torque-angle width                                 1/rad^2
     8  THOPT         theta_opt, optimum joint angle (own convention)        rad
     9  KSEC          series elastic stiffness k_SEC                         Nm/rad
    10  KECC          eccentric/concentric slope ratio k (4.3)               -
    11  WLO           lowest CC velocity the solver may return (clamp)       rad/s
    12  WHI           highest CC velocity the solver may return (clamp)      rad/s
    13  TC            Tc = T0 omega_c / omega_max            (derived)       Nm
    14  CC            C = Tc (omega_max + omega_c)           (derived)       Nm rad/s
    15  WE            omega_e                                (derived)       rad/s
    16  EE            E = -(Tmax - T0) omega_e               (derived)       Nm rad/s
    17  THOFF         offset of the own angle, see fastbowl.muscles.model    rad
    18  PLO           T_omega(WLO) a(WLO)                    (derived)       Nm
    19  PHI           T_omega(WHI) a(WHI)                    (derived)       Nm
    20  YLO           T_omega(WHI)                           (derived)       Nm
    21  YHI           T_omega(WLO)                           (derived)       Nm
    22  AZERO         a(0)                                   (derived)       -
    23  INVM          1 / m                                  (derived)       s/rad
    ==  ============  =====================================================  ========

Use :func:`pack_surface_row` to fill a row (it computes the derived columns; edit a row only
through it, or the derived columns go stale).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

(T0, TMAX, WMAX, WC, AMIN, M, W1, K2, THOPT, KSEC, KECC, WLO, WHI, TC, CC, WE, EE, THOFF, PLO,
 PHI, YLO, YHI, AZERO, INVM) = range(24)
GEN_NCOL = 24

#: Eccentric/concentric slope ratio at omega = 0 (Huxley 1957, thesis section 6.2.1.3).
K_ECC = 4.3
#: Tmax / T0 when Tmax is not given (Dudley et al. 1990, Table 6.1).
TMAX_OVER_T0 = 1.4


def pack_surface_row(T0_, omega_max, omega_c, a_min, m, omega_1, k2, theta_opt, Tmax=None,
                     k_sec=0.0, k_ecc=K_ECC, omega_lo=None, omega_hi=None, theta_offset=0.0):
    """One packed generator row (float64[GEN_NCOL]) from the nine parameters (SI units).

    ``omega_lo``/``omega_hi`` (rad/s) bound the CC velocity the SEC solve may return; defaults
    -omega_max and +omega_max (see fastbowl.muscles.sec).
    """
    if Tmax is None:
        Tmax = TMAX_OVER_T0 * T0_
    row = np.zeros(GEN_NCOL)
    row[T0], row[TMAX], row[WMAX], row[WC] = T0_, Tmax, omega_max, omega_c
    row[AMIN], row[M], row[W1], row[K2], row[THOPT] = a_min, m, omega_1, k2, theta_opt
    row[KSEC], row[KECC] = k_sec, k_ecc
    row[WLO] = -omega_max if omega_lo is None else omega_lo
    row[WHI] = omega_max if omega_hi is None else omega_hi
    tc = T0_ * omega_c / omega_max
    row[TC] = tc
    row[CC] = tc * (omega_max + omega_c)
    we = (Tmax - T0_) * omega_max * omega_c / (k_ecc * T0_ * (omega_max + omega_c))
    row[WE] = we
    row[EE] = -(Tmax - T0_) * we
    row[THOFF] = theta_offset
    row[INVM] = 1.0 / m
    row[PLO] = t_omega(row[WLO], row) * diff_activation(row[WLO], row)
    row[PHI] = t_omega(row[WHI], row) * diff_activation(row[WHI], row)
    row[YLO] = t_omega(row[WHI], row)
    row[YHI] = t_omega(row[WLO], row)
    row[AZERO] = diff_activation(0.0, row)
    return row


@njit(cache=True)
def t_theta(theta, p):
    """Torque-angle factor max(0, 1 - k2 (theta - theta_opt)^2) (-); theta in rad."""
    d = theta - p[THOPT]
    v = 1.0 - p[K2] * d * d
    return v if v > 0.0 else 0.0


@njit(cache=True)
def t_omega(omega, p):
    """Tetanic torque-velocity relation T_omega (Nm) at CC velocity omega (rad/s, + concentric)."""
    if omega >= 0.0:
        return p[CC] / (p[WC] + omega) - p[TC]
    return p[EE] / (p[WE] - omega) + p[TMAX]


@njit(cache=True)
def dt_omega(omega, p):
    """dT_omega/domega (Nm s/rad); one-sided (concentric) at omega = 0."""
    if omega >= 0.0:
        d = p[WC] + omega
        return -p[CC] / (d * d)
    d = p[WE] - omega
    return p[EE] / (d * d)


@njit(cache=True)
def diff_activation(omega, p):
    """Differential activation a(omega) (-), eq 6.5 with a_max = 1."""
    x = (omega - p[W1]) / p[M]
    if x >= 0.0:
        s = 1.0 / (1.0 + math.exp(-x))
    else:
        e = math.exp(x)
        s = e / (1.0 + e)
    return p[AMIN] + (1.0 - p[AMIN]) * s


@njit(cache=True)
def d_diff_activation(omega, p):
    """da/domega (s/rad)."""
    x = (omega - p[W1]) / p[M]
    if x >= 0.0:
        s = 1.0 / (1.0 + math.exp(-x))
    else:
        e = math.exp(x)
        s = e / (1.0 + e)
    return (1.0 - p[AMIN]) * s * (1.0 - s) / p[M]


@njit(cache=True)
def t_mvc(theta, omega, p):
    """Maximal voluntary torque T_MVC (Nm) at joint angle theta (rad), CC velocity omega (rad/s)."""
    return t_theta(theta, p) * t_omega(omega, p) * diff_activation(omega, p)


@njit(cache=True)
def dt_mvc_domega(theta, omega, p):
    """dT_MVC/domega (Nm s/rad) at fixed theta; one-sided (concentric) at omega = 0."""
    return t_theta(theta, p) * (dt_omega(omega, p) * diff_activation(omega, p)
                                + t_omega(omega, p) * d_diff_activation(omega, p))


@njit(cache=True)
def p_and_dp(omega, p):
    """(P, dP/domega) with P(omega) = T_omega(omega) a(omega) (Nm, Nm s/rad): one exp, for the
    Newton iteration of the SEC solve; the derivative is one-sided (concentric) at omega = 0."""
    x = (omega - p[W1]) / p[M]
    if x >= 0.0:
        s = 1.0 / (1.0 + math.exp(-x))
    else:
        e = math.exp(x)
        s = e / (1.0 + e)
    a = p[AMIN] + (1.0 - p[AMIN]) * s
    da = (1.0 - p[AMIN]) * s * (1.0 - s) / p[M]
    if omega >= 0.0:
        d = p[WC] + omega
        tw = p[CC] / d - p[TC]
        dtw = -p[CC] / (d * d)
    else:
        d = p[WE] - omega
        tw = p[EE] / d + p[TMAX]
        dtw = p[EE] / (d * d)
    return tw * a, dtw * a + tw * da


@njit(cache=True)
def omega_of_t_omega(y, p):
    """Inverse of T_omega: the CC velocity (rad/s) at which T_omega = y (Nm), -Tc < y < Tmax,
    and d(omega)/dy (rad/s/Nm). T_omega is strictly decreasing, so the inverse is unique."""
    if y <= p[T0]:
        r = 1.0 / (y + p[TC])
        return p[CC] * r - p[WC], -p[CC] * r * r
    r = 1.0 / (y - p[TMAX])
    return p[WE] - p[EE] * r, p[EE] * r * r
