"""Figure of a fitted torque surface over the dynamometer data (like thesis Figure 6.6)."""

from __future__ import annotations

import io

import numpy as np

from fastbowl.subject.fit import FitResult, surface
from fastbowl.subject.dynamometer import DynamometerData


def render_fit_png(data: DynamometerData, fit: FitResult, title: str) -> bytes:
    """PNG bytes: the fitted surface (deg, deg/s, Nm) with the measured points on it."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    th = np.linspace(data.angle.min(), data.angle.max(), 40)
    w = np.linspace(min(data.velocity.min(), 0.0), max(data.velocity.max(), 0.0), 40)
    TH, W = np.meshgrid(th, w)
    T = surface(fit.params, TH, W)
    fig = plt.figure(figsize=(8, 6), dpi=100)
    ax = fig.add_subplot(projection="3d")
    ax.plot_surface(np.degrees(TH), np.degrees(W), T, cmap="viridis", alpha=0.6, linewidth=0)
    pred = surface(fit.params, data.angle, data.velocity)
    below = data.torque <= pred
    ax.scatter(np.degrees(data.angle[below]), np.degrees(data.velocity[below]), data.torque[below],
               s=6, c="k", label="data below the surface")
    ax.scatter(np.degrees(data.angle[~below]), np.degrees(data.velocity[~below]), data.torque[~below],
               s=6, c="r", label="data above the surface")
    ax.set_xlabel("joint angle [deg]")
    ax.set_ylabel("joint angular velocity [deg/s]")
    ax.set_zlabel("torque [Nm]")
    ax.set_title(f"{title}: T0 {fit.params['T0']:.0f} Nm, WRMS {fit.wrms_nm:.1f} Nm "
                 f"({fit.wrms_percent_of_tmax:.1f}% of Tmax)")
    ax.legend(loc="upper left", fontsize=8)
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    plt.close(fig)
    return buf.getvalue()
