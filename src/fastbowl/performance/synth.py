"""Write a synthetic C3D trial from a fastbowl simulation (``fastbowl synth``).

Input: a simulation result with ``time`` (n,) s from front foot contact at a fixed step,
``points`` name → (n, 2) m and ``velocities`` name → (n, 2) m/s in model axes (x run-up, y up),
``grf`` with ``"front_total"`` (n, 2) N (and optionally per contact point, e.g. "front_toe"),
and ``release_time`` (s).

What is written (docs/performance.md "Synthetic trials"):

- **Lab axes**: lab X = mediolateral (the model's z, towards the bowler's left), lab Y = the
  run-up direction (model x), lab Z = up (model y); millimetres. A lab whose run-up is along
  +Y is common (Vicon) and makes ``fastbowl process`` find the direction itself.
- **Markers** at ``point_rate`` (300 Hz, thesis 5.2): the joint centres under the default label
  map's joint-centre labels (LAJC, RKJC, ..., BALL) for a right-arm bowler with the left leg in
  front (mirrored for a left-armer), each with a constant mediolateral coordinate (left side
  +, right side −, midline 0) so the file looks like a body; the planar model has none.
- **A flight phase before contact** of ``pre_contact_s`` (0.05 s): every point moves with its
  velocity at contact under gravity, p(t) = p0 + v0 t + g t²/2 (t < 0), with zero force, so that
  contact detection sees the force rise from zero.
- **Force plate**: one type-2 plate (Kistler 9287B size, 0.9 × 0.6 m, long side along the run-up,
  surface at Z = 0, centred 0.2 m ahead of the front toe at contact), channels Fx, Fy, Fz (N),
  Mx, My, Mz (N·mm) in the plate's axes (x = lab Y, y = lab X, z down) at ``analog_rate``
  (1500 Hz); the channels hold the reaction on the bowler, the same sign convention as the
  Qualisys sample file; moments about the plate centre from the per-point forces when the
  result has them, else with the force at the front MTP.
- **Noise**: Gaussian, standard deviation ``noise_mm`` per marker coordinate and
  ``force_noise_n`` per force channel, from ``numpy.random.default_rng(seed)``.
"""

from __future__ import annotations

import numpy as np

from fastbowl.performance.labelmap import sides

#: model point → joint-centre label template ({F} front leg, {B} back leg, {W} bowling arm,
#: {N} front arm), the first alternative of the default label map.
LABELS = {
    "front_toe": "{F}TOE", "front_mtp": "{F}MTP", "front_heel": "{F}HEE", "front_ankle": "{F}AJC",
    "front_knee": "{F}KJC", "front_hip": "{F}HJC", "back_hip": "{B}HJC", "back_knee": "{B}KJC",
    "back_ankle": "{B}AJC", "back_heel": "{B}HEE", "back_mtp": "{B}MTP", "back_toe": "{B}TOE",
    "front_shoulder": "{N}SJC", "front_elbow": "{N}EJC", "front_hand": "{N}HND",
    "bowling_shoulder": "{W}SJC", "bowling_elbow": "{W}EJC", "bowling_wrist": "{W}WJC",
    "bowling_hand_end": "{W}HND", "head_top": "HEADTOP", "ball": "BALL",
    "hip_centre": "HIPC", "shoulder_centre": "SHOC", "com": "COM",
}
_ML = {"hip": 0.10, "knee": 0.10, "ankle": 0.10, "heel": 0.10, "mtp": 0.10, "toe": 0.10,
       "shoulder": 0.18, "elbow": 0.22, "hand": 0.22, "wrist": 0.22, "hand_end": 0.22}


def _ml_offset(name: str, side: dict[str, str]) -> float:
    """Constant mediolateral coordinate (m, + = bowler's left) of a model point."""
    if name in ("ball",):
        name = "bowling_wrist"
    for prefix, key in (("front_", "F"), ("back_", "B"), ("bowling_", "W")):
        if name.startswith(prefix):
            part = name[len(prefix):]
            letter = side[key] if prefix != "front_" or part not in ("shoulder", "elbow", "hand") else side["N"]
            return _ML.get(part, 0.0) * (1.0 if letter == "L" else -1.0)
    return 0.0


def resample_result(res, point_rate: float, analog_rate: float, pre_contact_s: float, g: float = -9.81):
    """Marker (n_frames, …) and force (n_samples, …) series at the C3D rates, flight prepended.

    Returns (t_frames (nf,), points {name: (nf, 2)}, t_samples (ns,), grf {name: (ns, 2)}).
    Times are from front foot contact; the simulation is linearly interpolated (its step
    should divide the analog period).
    """
    t = np.asarray(res.time, dtype=float)
    spf = int(round(analog_rate / point_rate))
    n_pre = int(round(pre_contact_s * point_rate))
    ns = int(np.floor((t[-1] - t[0]) * analog_rate + 1e-9)) + 1
    ts = t[0] + np.arange(-n_pre * spf, ns) / analog_rate
    nf = ts.size // spf
    ts = ts[: nf * spf]
    tf = ts[::spf]
    pts = {}
    for name, p in res.points.items():
        p = np.asarray(p, dtype=float)
        v0 = np.asarray(res.velocities[name], dtype=float)[0]
        out = np.empty((tf.size, 2))
        pre = tf < t[0]
        dt = tf[pre] - t[0]
        out[pre] = p[0] + np.outer(dt, v0) + np.outer(0.5 * g * dt ** 2, [0.0, 1.0])
        post = ~pre
        out[post] = np.column_stack([np.interp(tf[post], t, p[:, c]) for c in (0, 1)])
        pts[name] = out
    grf = {}
    for name, f in res.grf.items():
        f = np.asarray(f, dtype=float)
        if f.ndim != 2 or f.shape[0] != t.size:
            continue
        out = np.zeros((ts.size, 2))
        post = ts >= t[0]
        out[post] = np.column_stack([np.interp(ts[post], t, f[:, c]) for c in (0, 1)])
        grf[name] = out
    return tf, pts, ts, grf


def write_synthetic_c3d(path: str, res, front_leg: str = "left", bowling_arm: str = "right",
                        noise_mm: float = 0.0, force_noise_n: float = 0.0, seed: int = 0,
                        point_rate: float = 300.0, analog_rate: float = 1500.0,
                        pre_contact_s: float = 0.05, g: float = -9.81) -> dict:
    """Write the C3D; returns a dict of what was written (labels, frames, plate corners, truth times)."""
    import ezc3d

    rng = np.random.default_rng(seed)
    side = sides(front_leg, bowling_arm)
    tf, pts, ts, grf = resample_result(res, point_rate, analog_rate, pre_contact_s, g)
    names = [n for n in LABELS if n in pts]
    labels = [LABELS[n].format(**side) for n in names]
    nf, nm = tf.size, len(names)

    def lab(p2: np.ndarray, ml: float) -> np.ndarray:
        # model (x run-up, y up) + mediolateral → lab (X ml, Y run-up, Z up), metres
        return np.column_stack([np.full(p2.shape[0], ml), p2[:, 0], p2[:, 1]])

    xyz = np.empty((3, nm, nf))
    for k, n in enumerate(names):
        xyz[:, k, :] = lab(pts[n], _ml_offset(n, side)).T
    xyz += rng.normal(0.0, noise_mm * 1e-3, xyz.shape) if noise_mm > 0 else 0.0
    data = np.ones((4, nm, nf))
    data[:3] = xyz * 1000.0

    # --- force plate (type 2), plate axes x = lab Y, y = lab X, z = −lab Z ---
    i0 = int(np.argmin(np.abs(tf - 0.0)))
    toe = pts["front_toe"][i0] if "front_toe" in pts else np.zeros(2)
    centre = np.array([0.0, toe[0] + 0.2, 0.0])
    hx, hy = 0.45, 0.30
    c1 = centre + np.array([hy, hx, 0.0])
    corners = np.column_stack([c1, c1 - [0, 2 * hx, 0], c1 - [2 * hy, 2 * hx, 0], c1 - [2 * hy, 0, 0]])
    rot = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])  # columns: plate axes in lab
    f2 = grf.get("front_total", np.zeros((ts.size, 2)))
    f_lab = np.column_stack([np.zeros(ts.size), f2[:, 0], f2[:, 1]])
    # moments about the plate centre from the per-point forces (else all at the front MTP)
    m_lab = np.zeros_like(f_lab)
    per_point = [k for k in grf if k != "front_total" and k.startswith("front_") and k in res.points]
    spf = int(round(analog_rate / point_rate))
    if per_point:
        for k in per_point:
            p = np.column_stack([np.full(ts.size, _ml_offset(k, side)),
                                 np.repeat(pts[k][:, 0], spf), np.repeat(pts[k][:, 1], spf)])
            fk = np.column_stack([np.zeros(ts.size), grf[k][:, 0], grf[k][:, 1]])
            m_lab += np.cross(p - centre, fk)
    elif "front_mtp" in pts:
        p = np.column_stack([np.full(ts.size, _ml_offset("front_mtp", side)),
                             np.repeat(pts["front_mtp"][:, 0], spf), np.repeat(pts["front_mtp"][:, 1], spf)])
        m_lab = np.cross(p - centre, f_lab)
    f_plate = f_lab @ rot  # = (rotᵀ f)ᵀ
    m_plate = m_lab @ rot * 1000.0  # N·mm
    if force_noise_n > 0:
        f_plate = f_plate + rng.normal(0.0, force_noise_n, f_plate.shape)
    analogs = np.concatenate([f_plate.T, m_plate.T])[None, :, :]

    c = ezc3d.c3d()
    pp = c["parameters"]
    pp["POINT"]["RATE"]["value"] = [float(point_rate)]
    pp["POINT"]["LABELS"]["value"] = tuple(labels)
    pp["POINT"]["UNITS"]["value"] = ["mm"]
    pp["ANALOG"]["RATE"]["value"] = [float(analog_rate)]
    pp["ANALOG"]["LABELS"]["value"] = ("Fx1", "Fy1", "Fz1", "Mx1", "My1", "Mz1")
    pp["ANALOG"]["UNITS"]["value"] = ["N", "N", "N", "Nmm", "Nmm", "Nmm"]
    fp = pp["FORCE_PLATFORM"]
    fp["USED"]["value"] = [1]
    fp["TYPE"]["value"] = [2]
    fp["ZERO"]["value"] = [0, 0]
    fp["CORNERS"]["value"] = (corners * 1000.0).reshape(3, 4, 1)
    fp["ORIGIN"]["value"] = np.zeros((3, 1))
    fp["CHANNEL"]["value"] = np.arange(1, 7).reshape(6, 1)
    fp["CAL_MATRIX"]["value"] = np.zeros((6, 6, 1))
    c.add_parameter("MANUFACTURER", "COMPANY", "fastbowl")
    c.add_parameter("MANUFACTURER", "SOFTWARE", "fastbowl synth")
    c["data"]["points"] = data
    c["data"]["analogs"] = analogs
    c.write(str(path))
    return {"labels": labels, "n_frames": nf, "frame_times_s": tf, "sample_times_s": ts,
            "release_time_s": float(res.release_time), "corners_m": corners}
