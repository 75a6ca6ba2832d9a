"""Passive joint torques (thesis section 6.3; conventions.md section 10) as compiled kernels.

Every function returns the torque in the sense stated in its docstring; fastbowl.muscles.model
turns them into generalised torques on q21..q29.

Riener and Edrich (1999), 'generic subject' (thesis eqs 6.14-6.16). The published equations take
angles in DEGREES and give Nm: phi_A ankle, plantarflexion positive; phi_K knee, flexion positive;
phi_H hip, flexion positive; each moment is positive in the direction of increasing angle. The
coefficients are the published ones (the thesis OCR is garbled in places; felton2014.toml
[riener_edrich_passive]); a public reimplementation (Miller et al. 2012 sprinting code) has the same
numbers and the same sign conventions.

Packed passive array (float64[PAS_N]):

    ===========  =================================================================  ========
    index        meaning                                                            unit
    ===========  =================================================================  ========
    MTP_K        front MTP torsional spring stiffness (95868)                       Nm/rad
    MTP_Q0       q21 at which the MTP spring is unloaded (the initial q21)          rad
    EL_KS        bowling elbow spring stiffness k_es (193)                          Nm/rad
    EL_KD        bowling elbow damping k_ed (0.39)                                  Nm s/rad
    EL_P1        elbow limit magnitude p1 (20)                                      Nm
    EL_P2        elbow limit rate p2 (30)                                           1/rad
    EL_P3        elbow limit location p3 (0.24 = 14 deg hyperextension)             rad
    EL_NAT       elbow natural angle N (0.03): the spring rests at q28 = -N         rad
    ANK_NEUTRAL  ABCF at which phi_A = 0 (shank perpendicular to MTP-heel line)     rad
    RE_ANKLE     7 ankle coefficients c1, a1, k1, c2, a2, k2, offset                deg-based
    RE_KNEE      11 knee coefficients c1, a1, k1, h1, c2, a2, k2, h2, offset, c3, k3  deg-based
    RE_HIP       7 hip coefficients c1, k1, h1, c2, k2, h2, offset                  deg-based
    ===========  =================================================================  ========
"""

from __future__ import annotations

import math

from numba import njit

MTP_K, MTP_Q0, EL_KS, EL_KD, EL_P1, EL_P2, EL_P3, EL_NAT, ANK_NEUTRAL = range(9)
RE_ANKLE = 9
RE_KNEE = RE_ANKLE + 7
RE_HIP = RE_KNEE + 11
PAS_N = RE_HIP + 7

ANKLE_KEYS = ("c1", "a1", "k1", "c2", "a2", "k2", "offset")
KNEE_KEYS = ("c1", "a1", "k1", "h1", "c2", "a2", "k2", "h2", "offset", "c3", "k3")
HIP_KEYS = ("c1", "k1", "h1", "c2", "k2", "h2", "offset")

#: Largest exponent used (keeps exp finite far outside the range of motion; e^60 ~ 1e26).
_EXP_CAP = 60.0


@njit(cache=True)
def _exp(x):
    return math.exp(x if x < _EXP_CAP else _EXP_CAP)


@njit(cache=True)
def riener_edrich_ankle(phi_a, phi_k, c):
    """Passive ankle moment (Nm, + = plantarflexing); phi_a plantarflexion, phi_k knee flexion, deg.

    P_A = exp(c1 + a1 phA + k1 phK) - exp(c2 + a2 phA + k2 phK) + offset; c = packed ankle block.
    """
    return (_exp(c[0] + c[1] * phi_a + c[2] * phi_k) - _exp(c[3] + c[4] * phi_a + c[5] * phi_k)
            + c[6])


@njit(cache=True)
def riener_edrich_knee(phi_a, phi_k, phi_h, c):
    """Passive knee moment (Nm, + = flexing); angles in deg (ankle plantarflexion, knee and hip flexion).

    P_K = exp(c1 + a1 phA + k1 phK + h1 phH) - exp(c2 + a2 phA + k2 phK + h2 phH) + offset
          + exp(c3 + k3 phK)
    """
    return (_exp(c[0] + c[1] * phi_a + c[2] * phi_k + c[3] * phi_h)
            - _exp(c[4] + c[5] * phi_a + c[6] * phi_k + c[7] * phi_h)
            + c[8] + _exp(c[9] + c[10] * phi_k))


@njit(cache=True)
def riener_edrich_hip(phi_k, phi_h, c):
    """Passive hip moment (Nm, + = flexing); phi_k knee flexion, phi_h hip flexion, deg.

    P_H = exp(c1 + k1 phK + h1 phH) - exp(c2 + k2 phK + h2 phH) + offset
    """
    return _exp(c[0] + c[1] * phi_k + c[2] * phi_h) - _exp(c[3] + c[4] * phi_k + c[5] * phi_h) + c[6]


@njit(cache=True)
def front_mtp_torque(q21, pas):
    """Front MTP spring torque on q21 (Nm): -k (q21 - q21_0) (section 6.3.2); q21 in rad."""
    return -pas[MTP_K] * (q21 - pas[MTP_Q0])


@njit(cache=True)
def bowling_elbow_torque(q28, q28_dot, pas):
    """Bowling elbow passive torque on q28 (Nm), eq 6.17 as read (conventions.md section 10).

    theta_E = q28 (rad; negative in hyperextension, AIHF = pi - q28 > pi):
    P_E = -k_es (theta_E + N) - k_ed dtheta_E/dt + p1 exp(p2 (-theta_E - p3)).
    The linear damped spring rests at q28 = -N (1.7 deg hyperextension, the recorded initial elbow
    angle); the exponential term is positive (pushes towards flexion) and reaches p1 where the
    hyperextension equals p3 (0.24 rad = 194 deg anatomical, the Table 8.2 limit).
    """
    return (-pas[EL_KS] * (q28 + pas[EL_NAT]) - pas[EL_KD] * q28_dot
            + pas[EL_P1] * _exp(pas[EL_P2] * (-q28 - pas[EL_P3])))
