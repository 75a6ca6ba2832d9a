"""The performance folder: write it from :func:`pipeline.process_trial`, read it back.

Format: docs/performance-format.md. Files: ``performance.json``, ``angles.csv`` /
``angles.sto`` (smoothed), ``angles_raw.csv``, ``grf.csv`` / ``grf.sto``, ``markers.csv``.
Times in the tables are seconds from front foot contact; angles rad; lengths m; forces N.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from fastbowl import __version__
from fastbowl.io import atomic_output_dir, write_csv, write_json, write_sto
from fastbowl.performance.angles import Q_NAMES
from fastbowl.performance.labelmap import POINTS
from fastbowl.performance.pipeline import SERIES

FORMAT_VERSION = 1

#: the columns of each table of the folder (written in this order; the reader requires them all)
COLUMNS = {
    "angles": ("time",) + tuple(SERIES),
    "grf": ("time", "fx", "fy", "fx_raw", "fy_raw", "fz_raw"),
    "markers": ("time",) + tuple(f"{p}_{c}" for p in POINTS for c in "xyz") + ("com_x", "com_y"),
}


def summary(r: dict, bowler_name: str) -> dict:
    """The performance.json document for a processed trial ``r``."""
    t_ffc, t_br = r["t_ffc"], r["t_br"]
    fp = r["trial"].point_rate
    off = r.get("frame_offset", 0)
    v_ball = r["v_ball"]
    co = r["cutoffs"]
    res_rad = {k: r["splines"][k].mean_residual for k in SERIES}
    imp, imp_raw = r["impulse"], r["impulse_raw"]
    change = 100.0 * (imp - imp_raw) / np.where(np.abs(imp_raw) > 0, np.abs(imp_raw), 1.0)
    frame = r["frame"]
    in_flight = r["in_flight"]
    v_init = r["v_com_ffc"]
    v_from = ("ballistic fit of the frames before contact (the bowler was in flight)" if in_flight
              else "derivative of the COM spline at contact")
    floor = r["noise_floor"]
    rel = r["release"]
    return {
        "format": "fastbowl-performance", "format_version": FORMAT_VERSION,
        "fastbowl_version": __version__,
        "source": {"c3d": r["trial"].path, "bowler": bowler_name, "points": r["used"],
                   "gap_fills": [{**g, "first_frame": g["first_frame"] + off, "last_frame": g["last_frame"] + off}
                                for g in r["fills"]], "c3d_warnings": r["trial"].warnings, "force_plate": r["plate"].index + 1,
                   "force_plate_type": r["plate"].type, "force_sign_flipped": r["plate"].flipped},
        "axes": {"model_x_in_lab": frame[0], "model_y_in_lab": frame[1], "model_z_in_lab": frame[2],
                 "up_from": "--up" if r["up_given"] else f"force plate {r['plate'].index + 1} normal",
                 "run_up_from": "--direction" if r["direction_given"] else "hip-centre displacement"},
        "rates": {"point_hz": fp, "analog_hz": r["trial"].analog_rate},
        "instants": {
            "ffc_file_time_s": t_ffc + off / fp, "ffc_frame": r["i_ffc"] + off,
            "ffc_analog_sample": r["j_ffc"] + off * r["trial"].samples_per_frame,
            "release_time_s": t_br - t_ffc, "release_frame": r["k_br"] + off,
            "release_detected_time_s": r["k_br"] / fp - t_ffc,
            "release_from": ("the ball's free-flight path fitted back to where it leaves the in-hand "
                             "path (between frames), from the 2 cm rule's frame (5.5.1)"
                             if rel["method"] == "free flight" else
                             "where the ball-wrist distance starts to grow (no in-hand curvature "
                             "above the marker noise), from the 2 cm rule's frame (5.5.1)"),
            "ffc_threshold_N": floor.threshold,
            "force_noise_floor": {"baseline_N": floor.baseline, "sd_N": floor.sd,
                                  "samples": floor.samples},
            "release_window_start_time_s": r["k_win"] / fp - t_ffc,
            "release_window_start_frame": r["k_win"] + off,
            "analysed_frames": [off, off + r["trial"].n_frames],
            "ball_wrist_held_distance_m": r["held"],
            "front_foot_off_time_s": None if r["j_off"] is None else r["j_off"] / r["trial"].analog_rate - t_ffc,
        },
        "contact_time_s": t_br - t_ffc,
        "release_time_s": t_br - t_ffc,
        "ball_release_velocity_mps": v_ball, "ball_release_speed_mps": float(np.hypot(*v_ball)),
        "ball_release_fit_rms_m": r["ball_rms"],
        "ball_release_fit_frames": [rel["fit_first_frame"] + off, rel["fit_first_frame"] + off + rel["frames"]],
        "mass_kg": r["mass"],
        "com_velocity_ffc_mps": r["v_com_ffc"], "com_velocity_release_mps": r["v_com_br"],
        "com_velocity_from": (f"the whole body's COM, ball included (the model's): at FFC {v_from}; "
                              "at release the FFC value plus the net impulse FFC -> release over "
                              "the mass"),
        "com_velocity_ffc_preimpact_mps": r["v_com_pre"],
        "com_velocity_markers_mps": {"ffc": r["v_com_ffc_spline"], "release": r["v_com_br_spline"]},
        "com_preimpact_fit": {"frames": r["n_pre"], "rms_m": r["pre_rms"],
                              "in_flight": bool(in_flight)},
        "impulse_Ns": imp, "net_impulse_Ns": r["net_impulse"],
        "impulse_from_com_velocity_Ns": r["mass"] * (r["v_com_br_spline"] - r["v_com_ffc_spline"]),
        "impulse_unfiltered_Ns": imp_raw, "impulse_filter_change_percent": change,
        "peak_grf_N": r["peak"],
        "force_filter": {
            "type": "Butterworth low-pass, 4th order forwards + backwards (8th order, zero lag)",
            "horizontal": {"cutoff_hz": co["horizontal"].cutoff_hz,
                           "signal_below_cutoff_percent": co["horizontal"].signal_below_percent,
                           "cutoff_from_fallback": co["horizontal"].from_fallback},
            "vertical": {"cutoff_hz": co["vertical"].cutoff_hz,
                         "signal_below_cutoff_percent": co["vertical"].signal_below_percent,
                         "cutoff_from_fallback": co["vertical"].from_fallback},
        },
        "spline": {"method": "quintic smoothing spline, error-variance smoothing (thesis 5.6.1)",
                   "pseudo_data": r.get("pseudo", "cubic4"),
                   "mean_residual_rad": res_rad,
                   "mean_residual_deg": {k: float(np.degrees(v)) for k, v in res_rad.items()
                                         if not k.endswith("_length")},
                   "mean_residual_m": {k: v for k, v in res_rad.items() if k.endswith("_length")}},
        "ffc": {"angles": r["ffc_angles"], "velocities": r["ffc_velocities"]},
        "initial": {
            "front_toe": r["toe_ffc"], "com_velocity": v_init, "com_velocity_from": v_from,
            "trunk_angle": r["ffc_angles"]["trunk"],
            "trunk_angular_velocity": r["ffc_velocities"]["trunk"],
            "trunk_from": (f"a line through the {r['trunk_fit']['frames']} frames of flight before contact"
                           if r.get("trunk_fit") else "the trunk spline at contact"),
            "front_toe_from": "the toe's smoothing spline at contact",
            "joints": {k: {"angle": r["q_ffc"][k], "velocity": r["qd_ffc"][k], "q": Q_NAMES[k]}
                       for k in r["q_ffc"]},
        },
    }


def write_folder(out: str, r: dict, bowler_name: str, provenance: dict | None = None) -> Path:
    """Write the performance folder for processed trial ``r`` all-or-nothing; return its path.
    ``provenance``: performance.json's ``provenance`` (fastbowl.provenance)."""
    t = r["t"] - r["t_ffc"]
    fa = r["trial"].analog_rate
    doc = summary(r, bowler_name)
    if provenance is not None:
        doc["provenance"] = provenance
    with atomic_output_dir(out) as tmp:
        write_json(tmp / "performance.json", doc)
        cols = list(COLUMNS["angles"])
        smooth_tab = np.column_stack([t] + [r["splines"][k](r["t"]) for k in SERIES])
        raw_tab = np.column_stack([t] + [r["series"][k] for k in SERIES])
        write_csv(tmp / "angles.csv", cols, smooth_tab)
        write_sto(tmp / "angles.sto", "fastbowl performance angles (smoothed; rad, m)", cols, smooth_tab)
        write_csv(tmp / "angles_raw.csv", cols, raw_tab)
        ta = np.arange(r["force"].shape[0]) / fa - r["t_ffc"]
        gcols = list(COLUMNS["grf"])
        gtab = np.column_stack([ta, r["force_filtered"], r["force"]])
        write_csv(tmp / "grf.csv", gcols, gtab)
        write_sto(tmp / "grf.sto", "fastbowl performance ground reaction force (N)", gcols, gtab)
        mcols = list(COLUMNS["markers"])
        mtab = np.column_stack([t] + [r["xyz"][p] for p in POINTS] + [r["com"]])
        write_csv(tmp / "markers.csv", mcols, mtab)
    return Path(out)


def read_table(path: str | Path, required=()) -> dict[str, np.ndarray]:
    """A CSV table of the folder as column name → (n,) array, checked (fastbowl.schema.read_csv:
    UTF-8, every ``required`` column, whole rows of finite numbers, time strictly increasing)."""
    from fastbowl.schema import read_csv

    return read_csv(path, required=required, increasing="time", min_rows=2)


def check_performance(perf: dict, src: str) -> None:
    """The keys of performance.json that the commands read (fourier, simulate --performance,
    match --performance, determine): present, of their type, finite, times positive."""
    from fastbowl.schema import number, table, vector

    for key in ("contact_time_s", "release_time_s"):
        number(perf, key, src, "", positive=True)
    for key in ("peak_grf_N", "com_velocity_ffc_mps", "com_velocity_release_mps",
                "ball_release_velocity_mps", "impulse_Ns", "net_impulse_Ns"):
        vector(perf, key, 2, src, "")
    number(perf, "mass_kg", src, "", positive=True)
    init = table(perf, "initial", src)
    for key in ("front_toe", "com_velocity"):
        vector(init, key, 2, src, "initial")
    for key in ("trunk_angle", "trunk_angular_velocity"):
        number(init, key, src, "initial")
    joints = table(init, "joints", src, "initial")
    for j in joints:
        jt = table(joints, j, src, "initial.joints")
        for key in ("angle", "velocity"):
            number(jt, key, src, f"initial.joints.{j}")


def read_folder(path: str | Path) -> dict:
    """Read a performance folder: {"performance": dict, "angles": table, "grf": table, "markers": table}."""
    from fastbowl.errors import InputError
    from fastbowl.schema import load_json

    p = Path(path)
    if not (p / "performance.json").is_file():
        raise InputError(str(p), "performance.json", "not a performance folder (no performance.json)")
    perf = load_json(p / "performance.json")
    if perf.get("format") != "fastbowl-performance":
        raise InputError(str(p / "performance.json"), "format", "not a fastbowl performance file")
    if perf.get("format_version") != FORMAT_VERSION:
        raise InputError(str(p / "performance.json"), "format_version",
                         f"version {perf.get('format_version')} (this fastbowl reads {FORMAT_VERSION})")
    check_performance(perf, str(p / "performance.json"))
    out = {"performance": perf}
    for name in ("angles", "grf", "markers"):
        f = p / f"{name}.csv"
        if not f.is_file():
            raise InputError(str(p), f"{name}.csv", "missing")
        out[name] = read_table(f, required=COLUMNS[name])
    return out
