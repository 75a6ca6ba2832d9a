"""Figures of the section-10.3 studies (``fastbowl study --plot``), from study.json alone."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from fastbowl.report.figures import _plt


def plot(question: str, doc: dict, out: Path) -> list[Path]:
    fn = {"initial-conditions": _initial_conditions, "activation-noise": _activation_noise,
          "segments": _segments, "com-direction": _com_direction,
          "strength": _strength}.get(question)
    return fn(doc, Path(out)) if fn else []


def _save(fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    _plt().close(fig)
    return path


def _initial_conditions(doc, out):
    plt = _plt()
    res = doc["results"]
    rows = res["local_sensitivities"][:12][::-1]
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.5))
    ax[0].barh([f"{r['input']} (±{r['half_range']:g} {r['unit']})" for r in rows],
               [r["effect_over_half_range_mps"] for r in rows], color="tab:blue")
    ax[0].axvline(0, color="k", lw=0.8)
    ax[0].set_xlabel("change in ball release speed over the half-range (m/s)")
    ax[0].set_title("Initial conditions: local sensitivities")
    st = res["sample"]["ball_speed_mps"]
    nominal = res["nominal"]["ball_speed_mps"]
    ax[1].set_title(f"Uniform sample, n = {res['sample']['n']}")
    if st.get("n"):
        ax[1].errorbar([0], [st["mean"]], yerr=[[st["mean"] - st["p5"]], [st["p95"] - st["mean"]]],
                       fmt="o", capsize=6, label="mean, 5-95 %")
        ax[1].plot([0], [nominal], "k*", ms=12, label="nominal")
        ax[1].set_xticks([])
        ax[1].set_ylabel("ball release speed (m/s)")
        ax[1].legend()
    return [_save(fig, out / "initial_conditions.png")]


def _activation_noise(doc, out):
    plt = _plt()
    rob = doc.get("robust_optimum")
    fig, axes = plt.subplots(1, 2 if rob else 1, figsize=(12 if rob else 6.5, 4.5))
    ax = axes[0] if rob else axes
    for label, r in doc["results"].items():
        sd = [row["timing_sd_ms"] for row in r["sweep"]]
        m = [row["ball_speed_mps"].get("mean", math.nan) for row in r["sweep"]]
        s = [row["ball_speed_mps"].get("sd", math.nan) for row in r["sweep"]]
        ax.errorbar(sd, m, yerr=s, capsize=4, marker="o", label=f"{label} technique (mean ± SD)")
        ax.axhline(r["nominal_ball_speed_mps"], ls="--", lw=0.8)
    ax.set_xlabel("activation timing noise SD (ms)")
    ax.set_ylabel("ball release speed (m/s)")
    ax.set_title(f"Activation noise (level SD {doc['level_sd']:g})")
    ax.legend()
    if rob:
        ax = axes[1]
        for k, (label, r) in enumerate((("nominal optimum", rob["nominal"]),
                                        ("robust optimum", rob["robust"]))):
            st = r["under_noise_ball_speed_mps"]
            if st.get("n"):
                ax.errorbar([k], [st["mean"]], yerr=[[st["mean"] - st["p5"]], [st["p95"] - st["mean"]]],
                            fmt="o", capsize=6, color=f"C{k}", label=f"{label}: under noise (mean, 5-95 %)")
            ax.plot([k], [r["noise_free_ball_speed_mps"]], "*", ms=12, color=f"C{k}",
                    label=f"{label}: noise-free")
        ax.set_xticks([0, 1], ["nominal", "robust"])
        ax.set_xlim(-0.6, 1.6)
        ax.set_ylabel("ball release speed (m/s)")
        ax.set_title(f"Robust vs nominal optimum ({rob['timing_sd_ms']:g} ms noise)")
        ax.legend(fontsize=8)
    return [_save(fig, out / "activation_noise.png")]


def _strength(doc, out):
    plt = _plt()
    rows = [r for r in doc["results"]["ranking"] if r.get("spread_mps") is not None][::-1]
    keys = [k for k in rows[0] if k.startswith("gain_at_")] if rows else []
    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    y = np.arange(len(rows))
    for k, key in enumerate(keys):
        ax.barh(y + 0.4 * k - 0.2, [r[key] or 0.0 for r in rows], height=0.4, label=key.replace("_", " "))
    ax.set_yticks(y, [r["joint"] for r in rows])
    ax.axvline(0, color="k", lw=0.8)
    ax.set_xlabel("ball release speed gain after re-optimising technique (m/s)")
    ax.set_title("Strength of each joint")
    ax.legend()
    return [_save(fig, out / "strength.png")]


def _segments(doc, out):
    plt = _plt()
    rows = [r for r in doc["results"]["sensitivities"] if math.isfinite(r["sensitivity_mps_per_percent"])][:15][::-1]
    fig, ax = plt.subplots(figsize=(7.5, 5))
    ax.barh([f"{r['segment']} {r['property']}" for r in rows],
            [r["sensitivity_mps_per_percent"] for r in rows], color="tab:green")
    ax.axvline(0, color="k", lw=0.8)
    ax.set_xlabel("ball release speed per 1 % change (m/s)")
    ax.set_title("Body segment parameters: sensitivity")
    return [_save(fig, out / "segments.png")]


def _com_direction(doc, out):
    plt = _plt()
    rows = doc["results"]["rows"]
    a = np.array([r["direction_deg"] for r in rows])
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    for key, lab in (("front_knee_ffc_deg", "at FFC"), ("front_knee_min_deg", "minimum"),
                     ("front_knee_release_deg", "at release")):
        ax[0].plot(a, [r[key] for r in rows], marker="o", label=lab)
    ax[0].set_xlabel("COM velocity direction at FFC (deg from horizontal)")
    ax[0].set_ylabel("front knee angle (deg, 180 = straight)")
    ax[0].axvline(doc["results"]["nominal_direction_deg"], color="k", ls="--", lw=0.8)
    ax[0].legend()
    ax[1].plot(a, [r["ball_speed_mps"] for r in rows], marker="o", color="tab:red")
    ax[1].axvline(doc["results"]["nominal_direction_deg"], color="k", ls="--", lw=0.8)
    ax[1].set_xlabel("COM velocity direction at FFC (deg from horizontal)")
    ax[1].set_ylabel("ball release speed (m/s)")
    fig.suptitle(f"COM direction at constant speed {doc['inputs'][0]['speed_mps']:.2f} m/s")
    return [_save(fig, out / "com_direction.png")]
