"""The nine-parameter maximal voluntary torque surface (thesis eqs 6.1-6.5; conventions.md section 7).

    T_MVC(theta, omega) = T_theta(theta) * T_omega(omega) * a(omega)

``theta`` is the JOINT angle (rad, thesis convention), ``omega`` the contractile-component angular
velocity (rad/s, positive = concentric). All functions are vectorised over numpy arrays and
broadcast their arguments. This module is the single reference implementation; compiled copies
(the simulator's) are tested against it.

The formulas are used exactly as printed: ``T_theta`` is not clipped at zero far from the optimum
angle, and ``T_omega`` goes negative above ``omega_max``.
"""

from __future__ import annotations

import numpy as np
from scipy.special import expit

#: Ratio of the eccentric to the concentric slope of T_omega at omega = 0 (Huxley 1957; thesis).
K_ECC = 4.3
#: Tmax / T0 when Tmax is not given (Dudley et al. 1990; Table 6.1).
TMAX_OVER_T0 = 1.4
#: Maximum differential activation (thesis section 6.2.1.3).
A_MAX = 1.0

#: Parameter names in the order the fit and the bowler file use them.
PARAMETER_NAMES = ("T0", "Tmax", "omega_max", "omega_c", "a_min", "m", "omega_1", "k2", "theta_opt")


def t_theta(theta, k2, theta_opt):
    """Torque-angle factor (eq 6.2): ``1 - k2 (theta - theta_opt)^2`` (dimensionless).

    theta, theta_opt in rad; k2 in 1/rad^2.
    """
    theta = np.asarray(theta, dtype=float)
    return 1.0 - k2 * (theta - theta_opt) ** 2


def t_omega(omega, T0, omega_max, omega_c, Tmax=None, k_ecc=K_ECC):
    """Tetanic torque-velocity relation (eqs 6.3, 6.4), Nm.

    Concentric (omega >= 0): ``C / (omega_c + omega) - Tc`` with ``Tc = T0 omega_c / omega_max``
    and ``C = Tc (omega_max + omega_c)``. Eccentric (omega < 0): ``E / (omega_e - omega) + Tmax``
    with ``omega_e = (Tmax - T0) omega_max omega_c / (k T0 (omega_max + omega_c))`` and
    ``E = -(Tmax - T0) omega_e``. T_omega(0) = T0, T_omega(omega_max) = 0, T_omega(-inf) = Tmax.

    omega, omega_max, omega_c in rad/s; T0, Tmax in Nm (Tmax defaults to 1.4 T0).
    """
    omega = np.asarray(omega, dtype=float)
    if Tmax is None:
        Tmax = TMAX_OVER_T0 * T0
    tc = T0 * omega_c / omega_max
    c = tc * (omega_max + omega_c)
    omega_e = (Tmax - T0) * omega_max * omega_c / (k_ecc * T0 * (omega_max + omega_c))
    e = -(Tmax - T0) * omega_e
    # Evaluate each branch only where it applies so neither divides by ~zero elsewhere.
    conc = omega >= 0.0
    w_conc = np.where(conc, omega, 0.0)
    w_ecc = np.where(conc, -1.0, omega)
    return np.where(conc, c / (omega_c + w_conc) - tc, e / (omega_e - w_ecc) + Tmax)


def activation(omega, a_min, m, omega_1, a_max=A_MAX):
    """Differential activation (eq 6.5, Forrester et al. 2011), dimensionless.

    ``a_min + (a_max - a_min) / (1 + exp(-(omega - omega_1) / m))``; omega, omega_1, m in rad/s.
    """
    omega = np.asarray(omega, dtype=float)
    return a_min + (a_max - a_min) * expit((omega - omega_1) / m)


def t_mvc(theta, omega, T0, omega_max, omega_c, a_min, m, omega_1, k2, theta_opt,
          Tmax=None, k_ecc=K_ECC):
    """Maximal voluntary torque (eq 6.1), Nm, at joint angle theta (rad) and CC velocity omega (rad/s).

    Tmax defaults to 1.4 * T0; k_ecc is the eccentric/concentric slope ratio (4.3).
    """
    return (t_theta(theta, k2, theta_opt)
            * t_omega(omega, T0, omega_max, omega_c, Tmax=Tmax, k_ecc=k_ecc)
            * activation(omega, a_min, m, omega_1))


def t_mvc_from_params(theta, omega, params):
    """``t_mvc`` with the parameters given as a mapping with the keys of ``PARAMETER_NAMES``."""
    return t_mvc(theta, omega, params["T0"], params["omega_max"], params["omega_c"],
                 params["a_min"], params["m"], params["omega_1"], params["k2"],
                 params["theta_opt"], Tmax=params.get("Tmax"))


def isometric_peak(T0, a_min, m, omega_1):
    """Peak isometric MVC torque T0 * a(0), Nm (the T_iso that Appendix 6 used)."""
    return T0 * float(activation(0.0, a_min, m, omega_1))
