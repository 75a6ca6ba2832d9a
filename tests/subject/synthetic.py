"""Synthetic dynamometer data from a known torque surface (for fit tests).

The protocol imitates the thesis's (section 6.2.1.1): isometric trials at 7 joint angles, then
concentric and eccentric isovelocity trials from 50 deg/s in 50 deg/s steps up to the joint's
maximum (strength_protocol), 12 samples per trial inside the constant-velocity window.
Noise: 3% multiplicative Gaussian per sample; 10% of the trials (at least one) at 85% effort.
"""

import math

import numpy as np

from fastbowl.subject.torque_surface import t_mvc_from_params

# Table 6.3 columns (Tmax = 1.4 T0 as everywhere in the thesis), SI units
TABLE_6_3 = {
    "plantarflexion": dict(T0=226, omega_max=20.1, omega_c=5.10, a_min=0.80, m=0.20, omega_1=-0.14, k2=2.0, theta_opt=4.32),
    "dorsiflexion": dict(T0=47, omega_max=10.6, omega_c=2.42, a_min=0.78, m=0.10, omega_1=-0.05, k2=0.64, theta_opt=2.40),
    "knee_flexion": dict(T0=188, omega_max=22.0, omega_c=3.35, a_min=0.76, m=0.18, omega_1=-0.06, k2=0.264, theta_opt=2.55),
    "knee_extension": dict(T0=430, omega_max=25.8, omega_c=4.74, a_min=0.76, m=0.26, omega_1=-0.04, k2=0.8, theta_opt=4.04),
    "hip_flexion": dict(T0=172, omega_max=34.4, omega_c=7.83, a_min=0.89, m=0.15, omega_1=-0.37, k2=0.29, theta_opt=2.70),
    "hip_extension": dict(T0=611, omega_max=15.4, omega_c=2.30, a_min=0.70, m=0.77, omega_1=1.56, k2=0.3, theta_opt=4.30),
    "shoulder_flexion": dict(T0=103, omega_max=28.9, omega_c=7.74, a_min=0.82, m=0.21, omega_1=-0.22, k2=0.2, theta_opt=3.65),
    "shoulder_extension": dict(T0=113, omega_max=30.0, omega_c=5.5, a_min=0.83, m=0.18, omega_1=-0.22, k2=0.3, theta_opt=3.00),
}
for p in TABLE_6_3.values():
    p["Tmax"] = 1.4 * p["T0"]

# strength_protocol.isovelocity_max_velocity_deg_s
MAX_SPEED_DEG_S = {"ankle": 300, "knee": 400, "hip": 250, "shoulder": 275}


def joint_of(action):
    return {"plantarflexion": "ankle", "dorsiflexion": "ankle"}.get(action, action.split("_")[0])


def protocol(action):
    """(angle range (rad), list of isovelocity speeds (rad/s)) for an action."""
    p = TABLE_6_3[action]
    # a range of motion of 1.2 rad containing theta_opt off-centre (real ranges rarely centre on it)
    lo, hi = p["theta_opt"] - 0.7, p["theta_opt"] + 0.5
    top = MAX_SPEED_DEG_S[joint_of(action)]
    speeds = list(range(50, top + 1, 50))
    if speeds[-1] != top:
        speeds.append(top)  # the shoulder's last increment was 25 deg/s
    return (lo, hi), [math.radians(s) for s in speeds]


def make_data(action, seed, noise=0.03, submax_fraction=0.10, submax_level=0.85, samples=12):
    """Rows (angle, velocity, torque, trial) and the true parameters."""
    rng = np.random.default_rng(seed)
    p = TABLE_6_3[action]
    (lo, hi), speeds = protocol(action)
    trials = [("iso", np.array([a]), 0.0) for a in np.linspace(lo, hi, 7)]
    for w in speeds:
        window = np.linspace(lo + 0.1 * (hi - lo), hi - 0.1 * (hi - lo), samples)
        trials.append((f"con{math.degrees(w):.0f}", window, w))
        trials.append((f"ecc{math.degrees(w):.0f}", window, -w))
    n_sub = max(1, round(submax_fraction * len(trials)))
    sub = set(rng.choice(len(trials), size=n_sub, replace=False).tolist())
    rows = []
    for i, (name, angles, w) in enumerate(trials):
        true = t_mvc_from_params(angles, np.full_like(angles, w), p)
        effort = submax_level if i in sub else 1.0
        torque = true * effort * (1.0 + noise * rng.standard_normal(angles.shape))
        for a, t in zip(angles, torque):
            rows.append((float(a), float(w), float(max(t, 0.0)), f"{name}_{i}"))
    return rows, p


def write_csv(path, rows):
    with open(path, "w") as fh:
        fh.write("angle_rad,velocity_rad_s,torque_Nm,trial\n")
        for a, w, t, name in rows:
            fh.write(f"{a:.6f},{w:.6f},{t:.4f},{name}\n")
