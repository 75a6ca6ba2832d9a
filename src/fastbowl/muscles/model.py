"""Joint torques of the torque-driven bowler: the assembly the simulator's right-hand side calls.

Inputs (all float64, SI):

- ``ang[13]``, ``angvel[13]``: anatomical angles (rad) and their time derivatives (rad/s), in the
  order layout.ANGLES (Appendix 12 formulas; conventions.md section 5).
- ``theta_cc[12]``: CC angles (rad) of the 12 generators with an SEC, in the order layout.GENERATORS.
- ``gen[13, GEN_NCOL]``: packed generator rows (fastbowl.muscles.torque_surface); rows 0..11 as
  GENERATORS, row 12 the bowling shoulder extensor, of which only column T0 (the constant C = 71 Nm
  of eq 6.13) is used.
- ``act[13, 7]``: activation profiles (fastbowl.muscles.activation), rows as ACTIONS.
- ``passive[PAS_N]``: passive parameters (fastbowl.muscles.passive).

Outputs: ``tau_out[9]`` generalised torques (Nm) on q21..q29 in the order TAU_COORDS, each in the
q-POSITIVE sense (the Autolev ``TORQUE(parent/child, T z)`` gives +T on that coordinate), and
``dcc_out[12]`` = d(theta_CC)/dt = -omega_CC (rad/s).

Each generator works on its OWN angle, which grows as its muscle group lengthens:
``theta = GEN_OFFSET + GEN_SIGN * ang[GEN_ANGLE]`` (the offset is packed column THOFF so a bowler
file can change the reading). The generator's torque T = k_SEC theta_SEC >= 0 (normally) acts to
shorten the group, i.e. to decrease theta; by virtual work its generalised torque is
``-d(theta)/dq * T = GEN_TAU_SIGN * T`` on coordinate GEN_TAU. docs/torque-model.md has the table
and the reasoning.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from fastbowl.model import layout as _L
from fastbowl.muscles.activation import activation_level
from fastbowl.muscles.layout import (
    ACTIONS, ANGLE_CODES, ANGLES, BOWLING_SHOULDER, GEN_OFFSET, GENERATORS, N_SEC, N_TAU, TAU_COORDS,
    TAU_JOINTS,
)
from fastbowl.muscles.passive import (
    ANK_NEUTRAL, RE_ANKLE, RE_HIP, RE_KNEE, bowling_elbow_torque, front_mtp_torque,
    riener_edrich_ankle, riener_edrich_hip, riener_edrich_knee,
)
from fastbowl.muscles.sec import (initial_theta_cc, solve_omega_cc, solve_omega_cc_joint_a,
                                  solve_omega_cc_stage)
from fastbowl.muscles.torque_surface import KSEC, T0, THOFF, WHI, WLO, diff_activation

PI = math.pi
TWO_PI = 2.0 * math.pi

#: d(anatomical angle)/d(its q) for ang[0..8] (the sign of fastbowl.model.layout.ANATOMICAL):
#: AABF = pi + q21, ABCF = pi + q22, ACDF = pi - q23, ADRF = ARE + q24 - pi, AKRF = ARE + q25 - pi,
#: AFSE = pi + ASE + q26, AHSE = pi + ASE + q29, AIHF = pi - q28, AJIF = pi - q27.
ANGLE_DQ = np.array([_L.ANATOMICAL[j][0] for j in ANGLES[:N_TAU]])
#: Centre of the 2 pi window each angle is wrapped into before use (rad); the front shoulder's
#: AFSE runs from ~180 deg (arm overhead) through 360 deg (arm hanging) into hyperextension.
ANGLE_CENTRE = np.array([PI, PI, PI, PI, PI, 1.5 * PI, PI, PI, PI, PI, PI, PI, PI])

_SEC_ROWS = _L.GENERATOR_TABLE[:N_SEC]
#: Index into ``ang`` of each generator's anatomical angle.
GEN_ANGLE = np.array([ANGLES.index(joint) for _, joint, _, _ in _SEC_ROWS], dtype=np.int64)
#: +1: own angle = the Autolev 'F'-form angle (+ offset); -1: own angle = offset - that angle.
GEN_SIGN = np.array([sign for _, _, _, sign in _SEC_ROWS])
#: tau_out index each generator acts on.
GEN_TAU = np.array([TAU_JOINTS.index(joint) for _, joint, _, _ in _SEC_ROWS], dtype=np.int64)
#: Sign of the generator torque on its coordinate: -d(own angle)/dq.
GEN_TAU_SIGN = -GEN_SIGN * ANGLE_DQ[GEN_ANGLE]
#: The bowling shoulder extensor drives AHSE up (the arm circumducts back -> over -> forward), +q29.
BOWLING_SHOULDER_TAU = TAU_JOINTS.index(_L.GENERATOR_TABLE[BOWLING_SHOULDER][1])
BOWLING_SHOULDER_SIGN = _L.GENERATOR_TABLE[BOWLING_SHOULDER][3]

DEG = 180.0 / math.pi


@njit(cache=True)
def wrap(x, centre):
    """x (rad) wrapped into [centre - pi, centre + pi)."""
    return x - TWO_PI * math.floor((x - centre + PI) / TWO_PI)


@njit(cache=True)
def generator_angle(i, ang, gen):
    """Own angle (rad) of SEC generator i."""
    k = GEN_ANGLE[i]
    return gen[i, THOFF] + GEN_SIGN[i] * wrap(ang[k], ANGLE_CENTRE[k])


@njit(cache=True)
def _passive(ang, angvel, passive, pas_out):
    """Passive torques (Nm) in their own senses into pas_out[5]:
    front MTP (q21), ankle (+ plantarflexing), knee (+ flexing), hip (+ flexing), elbow (q28)."""
    q21 = wrap(ang[0], PI) - PI
    pas_out[0] = front_mtp_torque(q21, passive)
    phi_a = (wrap(ang[1], PI) - passive[ANK_NEUTRAL]) * DEG
    phi_k = (PI - wrap(ang[2], PI)) * DEG
    phi_h = (PI - wrap(ang[3], PI)) * DEG
    pas_out[1] = riener_edrich_ankle(phi_a, phi_k, passive[RE_ANKLE:RE_ANKLE + 7])
    pas_out[2] = riener_edrich_knee(phi_a, phi_k, phi_h, passive[RE_KNEE:RE_KNEE + 11])
    pas_out[3] = riener_edrich_hip(phi_k, phi_h, passive[RE_HIP:RE_HIP + 7])
    q28 = PI - wrap(ang[7], PI)
    pas_out[4] = bowling_elbow_torque(q28, -angvel[7], passive)


@njit(cache=True)
def joint_torques_detail(t, ang, angvel, theta_cc, gen, act, passive, tau_out, dcc_out,
                         gen_torque_out, omega_out, pas_out):
    """:func:`joint_torques` plus diagnostics: gen_torque_out[13] each generator's torque (Nm,
    >= 0 when its SEC is stretched; row 12 the bowling shoulder), omega_out[12] CC velocities
    (rad/s, + concentric), pas_out[5] passive torques (see ``_passive``)."""
    for j in range(N_TAU):
        tau_out[j] = 0.0
    for i in range(N_SEC):
        p = gen[i]
        th = generator_angle(i, ang, gen)
        a = activation_level(t, act[i])
        w = solve_omega_cc(a, th, theta_cc[i], p)
        torque = p[KSEC] * (th - theta_cc[i])
        dcc_out[i] = -w
        omega_out[i] = w
        gen_torque_out[i] = torque
        tau_out[GEN_TAU[i]] += GEN_TAU_SIGN[i] * torque
    tb = gen[BOWLING_SHOULDER, T0] * activation_level(t, act[BOWLING_SHOULDER])
    gen_torque_out[BOWLING_SHOULDER] = tb
    tau_out[BOWLING_SHOULDER_TAU] += BOWLING_SHOULDER_SIGN * tb
    _passive(ang, angvel, passive, pas_out)
    tau_out[0] += pas_out[0]
    tau_out[1] += pas_out[1]       # phi_A = ABCF - neutral, d(phi_A)/d(q22) = +1
    tau_out[2] += pas_out[2]       # phi_K = pi - ACDF = q23
    tau_out[3] -= pas_out[3]       # phi_H = pi - ADRF, d(phi_H)/d(q24) = -1
    tau_out[7] += pas_out[4]


@njit(cache=True, inline="always")
def _add_passive(ang, angvel, passive, tau_out):
    """Add the passive torques (front MTP, Riener & Edrich ankle/knee/hip, bowling elbow) to
    tau_out without allocating."""
    q21 = wrap(ang[0], PI) - PI
    tau_out[0] += front_mtp_torque(q21, passive)
    phi_a = (wrap(ang[1], PI) - passive[ANK_NEUTRAL]) * DEG
    phi_k = (PI - wrap(ang[2], PI)) * DEG
    phi_h = (PI - wrap(ang[3], PI)) * DEG
    tau_out[1] += riener_edrich_ankle(phi_a, phi_k, passive[RE_ANKLE:RE_ANKLE + 7])
    tau_out[2] += riener_edrich_knee(phi_a, phi_k, phi_h, passive[RE_KNEE:RE_KNEE + 11])
    tau_out[3] -= riener_edrich_hip(phi_k, phi_h, passive[RE_HIP:RE_HIP + 7])
    q28 = PI - wrap(ang[7], PI)
    tau_out[7] += bowling_elbow_torque(q28, -angvel[7], passive)


@njit(cache=True, inline="always")
def _bowling_shoulder_and_passive(t, ang, angvel, gen, act, passive, tau_out):
    """The lone bowling-shoulder extensor (T = T0 A(t), section 6.2.3) and the passive torques."""
    tau_out[BOWLING_SHOULDER_TAU] += (BOWLING_SHOULDER_SIGN * gen[BOWLING_SHOULDER, T0]
                                      * activation_level(t, act[BOWLING_SHOULDER]))
    _add_passive(ang, angvel, passive, tau_out)


@njit(cache=True, inline="always")
def _joint_torques(t, ang, angvel, theta_cc, gen, act, passive, tau_out, dcc_out, joint_a):
    for j in range(N_TAU):
        tau_out[j] = 0.0
    for i in range(N_SEC):
        p = gen[i]
        th = generator_angle(i, ang, gen)
        a = activation_level(t, act[i])
        if joint_a:
            wj = min(max(-GEN_SIGN[i] * angvel[GEN_ANGLE[i]], p[WLO]), p[WHI])
            w = solve_omega_cc_joint_a(a, diff_activation(wj, p), th, theta_cc[i], p)
        else:
            w = solve_omega_cc(a, th, theta_cc[i], p)
        dcc_out[i] = -w
        tau_out[GEN_TAU[i]] += GEN_TAU_SIGN[i] * p[KSEC] * (th - theta_cc[i])
    _bowling_shoulder_and_passive(t, ang, angvel, gen, act, passive, tau_out)


@njit(cache=True)
def joint_torques_stage(t, ang, angvel, theta_cc, gen, act, passive, tau_out, dcc_out, hg,
                        joint_a):
    """:func:`joint_torques` (``joint_a`` False) or :func:`joint_torques_joint_a` (True), with
    the CC angles optionally taken implicitly, as in a diagonally implicit Runge-Kutta stage.

    hg = 0: exactly those functions (theta_cc given). hg > 0: on entry theta_cc holds each
    stage's explicit part r, and the CC angle is the stage value theta_CC = r - hg omega_CC with
    omega_CC from the balance at that theta_CC (sec.solve_omega_cc_stage); theta_cc is
    overwritten with it, and dcc_out = -omega_CC, the torques use it. The model is unchanged:
    only where in the step the balance is evaluated.
    """
    if hg <= 0.0:
        _joint_torques(t, ang, angvel, theta_cc, gen, act, passive, tau_out, dcc_out, joint_a)
        return
    for j in range(N_TAU):
        tau_out[j] = 0.0
    for i in range(N_SEC):
        p = gen[i]
        th = generator_angle(i, ang, gen)
        a = activation_level(t, act[i])
        a_diff = -1.0
        if joint_a:
            wj = min(max(-GEN_SIGN[i] * angvel[GEN_ANGLE[i]], p[WLO]), p[WHI])
            a_diff = diff_activation(wj, p)
        w = solve_omega_cc_stage(a, a_diff, th, theta_cc[i], hg, p)
        theta_cc[i] = theta_cc[i] - hg * w
        dcc_out[i] = -w
        tau_out[GEN_TAU[i]] += GEN_TAU_SIGN[i] * p[KSEC] * (th - theta_cc[i])
    _bowling_shoulder_and_passive(t, ang, angvel, gen, act, passive, tau_out)


@njit(cache=True)
def joint_torques(t, ang, angvel, theta_cc, gen, act, passive, tau_out, dcc_out):
    """Generalised torques on q21..q29 (tau_out[9], Nm, q-positive) and d(theta_CC)/dt
    (dcc_out[12], rad/s) at time t (s from FFC). Allocates nothing."""
    _joint_torques(t, ang, angvel, theta_cc, gen, act, passive, tau_out, dcc_out, False)


@njit(cache=True)
def joint_torques_joint_a(t, ang, angvel, theta_cc, gen, act, passive, tau_out, dcc_out):
    """As :func:`joint_torques`, but each generator's differential activation a(omega) is taken
    at its joint's concentric velocity (the thesis's own justification for fitting on joint
    velocities, section 6.2.1.3) rather than at the CC velocity: the CC solve is then monotone
    and closed-form. Selected by ``[torque] differential_activation_velocity = "joint"``."""
    _joint_torques(t, ang, angvel, theta_cc, gen, act, passive, tau_out, dcc_out, True)


@njit(cache=True)
def initial_cc_kernel(t0, ang, angvel, gen, act, theta_cc_out):
    """theta_CC at t0 for the 12 SEC generators (eq 4.10): omega_CC = the generator's concentric
    joint velocity, theta_CC from the torque balance A(t0) T_MVC = k_SEC theta_SEC."""
    for i in range(N_SEC):
        k = GEN_ANGLE[i]
        th = generator_angle(i, ang, gen)
        th_dot = GEN_SIGN[i] * angvel[k]
        theta_cc_out[i] = initial_theta_cc(activation_level(t0, act[i]), th, th_dot, gen[i])


def initial_cc_angles(ang0, angvel0, gen, act, t0: float = 0.0) -> np.ndarray:
    """Initial CC angles theta_cc0 (float64[12], rad) from the anatomical angles ang0 (rad) and
    their rates angvel0 (rad/s) at t0 (s from FFC, normally 0)."""
    out = np.empty(N_SEC)
    initial_cc_kernel(float(t0), np.ascontiguousarray(ang0, dtype=np.float64),
                      np.ascontiguousarray(angvel0, dtype=np.float64),
                      np.ascontiguousarray(gen, dtype=np.float64),
                      np.ascontiguousarray(act, dtype=np.float64), out)
    return out


# Python-side builders live in fastbowl.muscles.pack; re-exported here for the simulator.
from fastbowl.muscles.pack import (  # noqa: E402
    pack_activations, pack_generators, pack_passive, pack_torque_model,
)

__all__ = [
    "ACTIONS", "ANGLES", "GENERATORS", "TAU_COORDS", "joint_torques", "joint_torques_detail",
    "initial_cc_angles", "initial_cc_kernel", "pack_generators", "pack_activations", "pack_passive",
    "pack_torque_model",
]
