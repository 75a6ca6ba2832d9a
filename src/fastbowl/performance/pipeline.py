"""``fastbowl process``: one C3D trial → a performance folder (docs/performance-format.md).

Stages (each in its own module): read and validate the C3D → force plates → joint centres
from the label map (gaps filled or refused) → model axes and sagittal projection → key
instants → segment and joint angles → quintic smoothing splines → force filtering → COM →
ball release velocity → initial conditions → write the folder all-or-nothing.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from fastbowl.errors import InputError
from fastbowl.model import layout as L
from fastbowl.performance import angles as ang
from fastbowl.performance.axes import fill_gaps, model_frame, parse_axis, to_model
from fastbowl.performance.c3d_read import C3DTrial, read_c3d
from fastbowl.performance.com import whole_body_com
from fastbowl.performance.filters import butter_zero_lag, welch_cutoff
from fastbowl.performance.forceplates import (CONTACT_THRESHOLD_N, contact_onset, crossing_time, first_above,
                                              noise_floor, plate_forces, signed_extreme)
from fastbowl.performance.instants import RELEASE_FIT_FRAMES, ball_release_frame, release_instant
from fastbowl.performance.labelmap import POINTS, load_map, resolve_points, sides
from fastbowl.performance.splines import smooth

SERIES = ang.JOINTS + ("trunk", "pelvis_orientation", "shoulder_orientation") + ang.LENGTHS


@dataclass
class Options:
    """User choices for :func:`process_trial` (CLI flags of ``fastbowl process``)."""

    markers: str | None = None  # label-map TOML
    up: str | None = None  # lab axis, e.g. "+z"; default: the force plate normal
    direction: str | None = None  # lab axis of the run-up; default: hip-centre displacement
    plate: int | None = None  # 1-based force plate; default: the only one that is loaded
    max_gap: int = 5  # longest marker gap (frames) filled by cubic interpolation
    force_sign: str = "auto"
    pseudo: str = "cubic4"  # spline pseudo data rule (splines.error_sigma)
    frames: tuple[int, int] | None = None  # 0-based [first, last) marker frames to analyse
    extra: dict = field(default_factory=dict)


def _choose_plate(trial: C3DTrial, plates, plate: int | None):
    src = trial.path
    if not plates:
        raise InputError(src, "FORCE_PLATFORM", "no force plate in the file: fastbowl needs the front "
                         "foot's ground reaction force")
    if plate is not None:
        if not 1 <= plate <= len(plates):
            raise InputError(src, "--plate", f"plate {plate} does not exist (file has {len(plates)})")
        return plates[plate - 1]
    rate = trial.analog_rate
    loaded = [p for p in plates if contact_onset(p.vertical, noise_floor(p.vertical, rate)) is not None]
    if not loaded:
        peaks = ", ".join(f"plate {p.index + 1}: {p.vertical.max():.1f} N" for p in plates)
        raise InputError(src, "FORCE_PLATFORM", f"no force plate's vertical force ever exceeds "
                         f"{CONTACT_THRESHOLD_N:.0f} N (and 5 noise SDs) above its noise floor "
                         f"({peaks}): no front foot contact")
    if len(loaded) > 1:
        raise InputError(src, "FORCE_PLATFORM", f"plates {[p.index + 1 for p in loaded]} are all "
                         "loaded; say which one the front foot struck with --plate N")
    return loaded[0]


def _crop(trial: C3DTrial, first: int, last: int) -> tuple[C3DTrial, int]:
    """The trial restricted to marker frames [first, last) (0-based), and ``first``."""
    from dataclasses import replace

    n = trial.n_frames
    if not 0 <= first < last <= n or last - first < 20:
        raise InputError(trial.path, "--frames", f"{first}:{last} is not a range of at least 20 "
                         f"frames inside 0:{n}")
    spf = trial.samples_per_frame
    an = trial.analogs[:, first * spf:last * spf] if trial.analogs.size else trial.analogs
    return replace(trial, points=trial.points[first:last], residuals=trial.residuals[first:last],
                   analogs=an), first


def _clean_markers(trial: C3DTrial) -> np.ndarray:
    """Marker positions with invalid samples set to NaN: residual < 0, or exactly (0, 0, 0)."""
    pts = trial.points.copy()
    bad = (trial.residuals < 0) | np.all(pts == 0.0, axis=2)
    pts[bad] = np.nan
    return pts


def process_trial(path: str, bowler: dict, opts: Options | None = None) -> dict:
    """Process one trial; returns everything the performance folder holds (see folder.py)."""
    opts = opts or Options()
    trial = read_c3d(path)
    src = trial.path
    offset = 0
    if opts.frames is not None:
        trial, offset = _crop(trial, *opts.frames)
    meta = bowler.get("meta", {})
    side = sides(meta.get("front_leg", "left"), meta.get("bowling_arm", "right"))
    fp, fa = trial.point_rate, trial.analog_rate
    spf = trial.samples_per_frame

    # --- force plate and front foot contact ---
    plate = _choose_plate(trial, plate_forces(trial, opts.force_sign), opts.plate)
    floor = noise_floor(plate.vertical, fa)
    j_ffc = contact_onset(plate.vertical, floor)
    if j_ffc is None:
        raise InputError(src, f"force plate {plate.index + 1}",
                         f"vertical force never exceeds {floor.threshold:.0f} N above its noise floor "
                         f"({floor.baseline:.1f} N; peak {plate.vertical.max():.1f} N): no front foot contact")
    if j_ffc == 0:
        raise InputError(src, f"force plate {plate.index + 1}", "vertical force is already above "
                         f"{CONTACT_THRESHOLD_N:.0f} N at the first sample: the recording starts after contact")
    # the instant the force crossed baseline + 25 N, between the two samples around it
    t_ffc = crossing_time(plate.vertical - floor.baseline, j_ffc, CONTACT_THRESHOLD_N, fa)
    i_ffc = j_ffc // spf

    # --- joint centres, gaps ---
    label_map = load_map(opts.markers)
    raw, used = resolve_points(trial.labels, _clean_markers(trial), label_map, side, src)
    fills = []
    for name in POINTS:
        raw[name], f = fill_gaps(name, raw[name], opts.max_gap, src, used[name])
        fills += f

    # --- axes ---
    up = parse_axis(opts.up, src, "--up") if opts.up else plate.normal_up
    direction = parse_axis(opts.direction, src, "--direction") if opts.direction else None
    hip_centre = 0.5 * (raw["front_hip"] + raw["back_hip"])
    frame = model_frame(hip_centre, up, direction, src)
    xyz = {k: to_model(v, frame) for k, v in raw.items()}
    p2 = {k: v[:, :2] for k, v in xyz.items()}
    force = to_model(plate.force, frame)  # (n_samples, 3): x run-up, y up, z mediolateral

    n = trial.n_frames
    t = np.arange(n) / fp  # file time of each frame (s)

    # --- ball release ---
    dist = np.linalg.norm(raw["ball"] - raw["bowling_wrist"], axis=1)
    k_br, k_win, held = ball_release_frame(dist, i_ffc, src)
    if k_br + RELEASE_FIT_FRAMES > n:
        raise InputError(src, "ball marker", f"ball release at frame {k_br} leaves fewer than "
                         f"{RELEASE_FIT_FRAMES} frames to fit the release velocity (file has {n})")
    g = float(bowler.get("gravity", {}).get("g", -9.81))
    rel = release_instant(t, p2["ball"], k_br, g, dist=dist)
    t_br = rel["time"]
    v_ball, ball_rms = rel["velocity"], rel["fit_rms_m"]
    # the release window (7.2.2.2) starts at a frame with the ball still held: at least one
    # frame before the frame at or before the release instant
    k_win = max(0, min(k_win, int(np.floor(t_br * fp + 1e-9)) - 1))

    # --- angles and their splines ---
    th = ang.segment_angles(p2)
    series = {**ang.anatomical(th, i_ffc), **ang.trunk_and_massless(p2, th, i_ffc)}
    splines = {k: smooth(t, series[k], impact_index=i_ffc, pseudo=opts.pseudo) for k in SERIES}

    # --- forces ---
    jw0 = max(0, j_ffc - int(0.05 * fa))
    j_hit = first_above(plate.vertical - floor.baseline, floor.threshold)
    after = np.flatnonzero(plate.vertical[j_hit:] - floor.baseline < floor.threshold)
    j_off = j_hit + int(after[0]) if after.size else None
    jw1 = min(force.shape[0], (j_off if j_off is not None else force.shape[0]) + int(0.05 * fa))
    cut = {}
    filt = np.empty_like(force[:, :2])
    for c, name in ((0, "horizontal"), (1, "vertical")):
        co = welch_cutoff(force[jw0:jw1, c], fa, fallback_hz=80.0 if c == 0 else 66.0)
        cut[name] = co
        filt[:, c] = butter_zero_lag(force[:, c], fa, co.cutoff_hz)
    ta = np.arange(force.shape[0]) / fa
    j_br = int(round(t_br * fa))
    seg = slice(j_ffc, j_br + 1)
    imp = integrate(ta, filt, t_ffc, t_br)
    imp_raw = integrate(ta, force[:, :2], t_ffc, t_br)
    peak = [signed_extreme(filt[seg, 0]), signed_extreme(filt[seg, 1])]

    # --- centre of mass (the model's: every body, the ball included) ---
    com, mass = whole_body_com(p2, bowler)
    com_spl = [smooth(t, com[:, c], impact_index=i_ffc, pseudo=opts.pseudo) for c in (0, 1)]
    v_com_ffc_spline = np.array([s(t_ffc, 1) for s in com_spl])
    v_com_br_spline = np.array([s(t_br, 1) for s in com_spl])
    net = imp + np.array([0.0, mass * g * (t_br - t_ffc)])
    v_pre, pre_rms, n_pre = _preimpact_velocity(t, com, i_ffc, t_ffc, g)
    in_flight = pre_rms is not None and pre_rms < PREIMPACT_MAX_RMS_M
    v_com_ffc = v_pre if in_flight else v_com_ffc_spline
    # at release by the impulse-momentum theorem: the plate sees every force on the bowler but
    # gravity (the back foot is off the ground, 7.2.2.5), the wobbling masses' motion included
    v_com_br = v_com_ffc + net / mass

    # --- initial conditions at FFC (Autolev q-values, bowler-file [initial]) ---
    a_ffc = {k: float(splines[k](t_ffc)) for k in SERIES}
    w_ffc = {k: float(splines[k](t_ffc, 1)) for k in SERIES}
    q, qd = _q_from_anatomical(a_ffc), _q_from_anatomical(w_ffc, velocity=True)
    # the trunk (free in the model: its state at FFC starts the simulation) from the flight
    # before contact, where the spline, smoothing across the impact, is biased
    trunk_fit = _preimpact_rate(t, series["trunk"], i_ffc, t_ffc) if in_flight else None
    if trunk_fit is not None:
        a_ffc["trunk"], w_ffc["trunk"] = trunk_fit["angle"], trunk_fit["rate"]
    # the front toe: its smoothing spline (impact-edited) at FFC, not one noisy sample
    toe = np.array([float(smooth(t, p2["front_toe"][:, c], impact_index=i_ffc, pseudo=opts.pseudo)(t_ffc))
                    for c in (0, 1)])

    return {
        "trial": trial, "plate": plate, "frame": frame, "used": used, "fills": fills,
        "t": t, "t_ffc": t_ffc, "i_ffc": i_ffc, "j_ffc": j_ffc, "t_br": t_br, "k_br": k_br,
        "k_win": k_win, "held": held, "j_off": j_off, "dist": dist,
        "series": series, "splines": splines, "xyz": xyz,
        "force": force, "force_filtered": filt, "cutoffs": cut, "impulse": imp, "impulse_raw": imp_raw,
        "net_impulse": net, "mass": mass, "g": g, "com": com, "com_splines": com_spl,
        "v_com_ffc": v_com_ffc, "v_com_br": v_com_br, "v_com_pre": v_pre, "pre_rms": pre_rms,
        "v_com_ffc_spline": v_com_ffc_spline, "v_com_br_spline": v_com_br_spline,
        "in_flight": in_flight, "peak": peak, "noise_floor": floor, "release": rel,
        "n_pre": n_pre, "v_ball": v_ball, "ball_rms": ball_rms,
        "ffc_angles": a_ffc, "ffc_velocities": w_ffc, "q_ffc": q, "qd_ffc": qd, "toe_ffc": toe,
        "trunk_fit": trunk_fit,
        "direction_given": direction is not None, "up_given": opts.up is not None,
        "frame_offset": offset, "pseudo": opts.pseudo,
    }


PREIMPACT_FRAMES = 15
PREIMPACT_MAX_RMS_M = 0.002


def integrate(t: np.ndarray, f: np.ndarray, t0: float, t1: float) -> np.ndarray:
    """The integral of the samples f (n, k) at times t (n,) from t0 to t1 (trapezoidal, with the
    end values interpolated linearly: the instants fall between samples)."""
    inside = (t > t0) & (t < t1)
    tt = np.concatenate([[t0], t[inside], [t1]])
    ff = np.vstack([[np.interp(t0, t, f[:, c]) for c in range(f.shape[1])], f[inside],
                    [np.interp(t1, t, f[:, c]) for c in range(f.shape[1])]])
    return np.trapezoid(ff, tt, axis=0)


def _preimpact_velocity(t, com, i_ffc, t_ffc, g):
    """COM velocity at contact from a ballistic fit of the frames just before it.

    Fits x = x0 + vx τ, y = y0 + vy τ + g τ²/2 (τ = t − t_ffc) to up to 15 frames (50 ms at
    300 Hz; more frames, less noise: in flight the COM is exactly ballistic) before the
    contact frame. Only a bowler in flight moves so; the RMS residual (m) tells whether he was.
    Returns (velocity (2,) or None, rms or None, frames used).
    """
    lo = max(0, i_ffc - PREIMPACT_FRAMES)
    idx = np.arange(lo, i_ffc)
    if idx.size < 5:
        return None, None, int(idx.size)
    tau = t[idx] - t_ffc
    a = np.column_stack([np.ones_like(tau), tau])
    cx, *_ = np.linalg.lstsq(a, com[idx, 0], rcond=None)
    cy, *_ = np.linalg.lstsq(a, com[idx, 1] - 0.5 * g * tau ** 2, rcond=None)
    r = np.concatenate([com[idx, 0] - a @ cx, com[idx, 1] - 0.5 * g * tau ** 2 - a @ cy])
    return np.array([cx[1], cy[1]]), float(np.sqrt(np.mean(r ** 2))), int(idx.size)


TRUNK_MIN_FRAMES = 5


def _preimpact_rate(t, y, i_ffc, t_ffc):
    """A series' value and rate at contact from a straight line through the frames before it.

    In flight the trunk turns at an almost constant rate; a smoothing spline through contact
    averages that rate with the impact's (the trunk's rate at FFC from the quintic spline was
    biased by +0.1 rad/s, up to 0.19, at 1 mm marker noise on the built-in bowler's delivery).
    The window (TRUNK_MIN_FRAMES up to PREIMPACT_FRAMES frames ending at the last frame before
    contact) is chosen from the data: for each length N the line's rate at t_ffc has variance
    sigma^2 / S_tt (sigma: the series' measured noise, splines.noise_sd) and, under a constant
    second derivative a, bias a (t_ffc - mean t); a and its variance come from a parabola
    through all the frames (sigma from the whole series: more samples), a^2 is estimated as max(0, a^2 - var a); the N of least estimated
    mean squared error is used. Returns {"angle", "rate", "frames", "rate_sd"} or None (fewer
    than TRUNK_MIN_FRAMES frames)."""
    from fastbowl.performance.splines import noise_sd

    hi = i_ffc if t[i_ffc] <= t_ffc + 1e-12 else i_ffc - 1
    lo = max(0, hi + 1 - PREIMPACT_FRAMES)
    idx = np.arange(lo, hi + 1)
    if idx.size < TRUNK_MIN_FRAMES:
        return None
    tau, yy = t[idx] - t_ffc, np.asarray(y, float)[idx]
    sigma = noise_sd([np.asarray(y, float)])
    A2 = np.vander(tau, 3, increasing=True)
    c2, *_ = np.linalg.lstsq(A2, yy, rcond=None)
    var_c2 = sigma ** 2 * np.linalg.inv(A2.T @ A2)[2, 2]
    a2 = max(0.0, (2 * c2[2]) ** 2 - 4 * var_c2)  # (second derivative)^2, noise removed
    best = None
    for n in range(TRUNK_MIN_FRAMES, idx.size + 1):
        tt, yn = tau[-n:], yy[-n:]
        c, *_ = np.linalg.lstsq(np.column_stack([np.ones(n), tt]), yn, rcond=None)
        stt = float(np.sum((tt - tt.mean()) ** 2))
        mse = sigma ** 2 / stt + a2 * tt.mean() ** 2
        if best is None or mse < best[0]:
            best = (mse, float(c[0]), float(c[1]), n, float(np.sqrt(sigma ** 2 / stt)))
    _, angle, rate, n, sd = best
    return {"angle": angle, "rate": rate, "frames": int(n), "rate_sd": sd}


def _q_from_anatomical(a: dict[str, float], velocity: bool = False) -> dict[str, float]:
    """Autolev q-values (rad) of the nine torque-driven joints from anatomical angles at FFC.

    Inverts conventions.md §5 (q24 = ADRF − ARE + π, q26 = AFSE − π − ASE, ...). With
    ``velocity`` the constants drop out. Angles are wrapped into [−π, π).
    """
    fun = {"ARE": a["pelvis_orientation"], "ASE": a["shoulder_orientation"]}
    q = {}
    for j in L.TORQUE_JOINTS:
        f = L.ANATOMICAL_TO_Q[j][2]
        q[j] = L.joint_coordinate(j, a[j], 0.0 if f is None else fun[f[0]], rate=velocity)
    if velocity:
        return {k: float(v) for k, v in q.items()}
    return {k: float((v + np.pi) % (2 * np.pi) - np.pi) for k, v in q.items()}
