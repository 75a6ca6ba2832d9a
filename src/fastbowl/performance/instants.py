"""Key instants and the ball release velocity (thesis sections 5.5.1, 5.6.6, 7.2.2.2).

- Front foot contact (FFC): the first force sample whose vertical force exceeds 25 N.
- Ball release (BR): the first marker frame after FFC at which the ball-marker-to-wrist-centre
  distance has grown by more than 2 cm over its value while the ball was held. "While held" is
  taken as the median distance from FFC up to that frame (robust to marker noise; the grip is
  at a steady distance). The search starts at FFC.
- Release-window start (section 7.2.2.2): the last frame before BR at which the distance was
  still "constant", taken as within ``hold_tolerance`` (default 5 mm) of the held value.
- Ball release velocity: a least-squares fit over 10 frames from BR of x(t) = x0 + vx t
  (no horizontal force) and y(t) = y0 + vy t + g t²/2 (gravity only), at t = 0 = BR.
"""

from __future__ import annotations

import numpy as np

from fastbowl.errors import InputError

RELEASE_GROWTH_M = 0.02
RELEASE_FIT_FRAMES = 10


def ball_release_frame(dist: np.ndarray, start: int, src: str,
                       growth: float = RELEASE_GROWTH_M, hold_tolerance: float = 0.005) -> tuple[int, int, float]:
    """(release frame, release-window start frame, held distance m) from the distance series (n,)."""
    for k in range(start + 1, dist.size):
        held = float(np.median(dist[start:k]))
        if dist[k] - held > growth:
            w = k - 1
            while w > start and abs(dist[w] - held) > hold_tolerance:
                w -= 1
            return k, w, held
    raise InputError(src, "ball marker", f"the ball-to-wrist distance never grows by more than "
                     f"{growth * 100:.0f} cm after front foot contact: no ball release in the trial")


def release_velocity(t: np.ndarray, ball: np.ndarray, g: float = -9.81) -> tuple[np.ndarray, float]:
    """Ball velocity (2,) m/s at t[0] from positions ball (n, 2) m at times t (n,) s.

    Returns (velocity, RMS fit residual in m).
    """
    tt = t - t[0]
    a = np.column_stack([np.ones_like(tt), tt])
    cx, rx, *_ = np.linalg.lstsq(a, ball[:, 0], rcond=None)
    cy, ry, *_ = np.linalg.lstsq(a, ball[:, 1] - 0.5 * g * tt ** 2, rcond=None)
    res = np.concatenate([ball[:, 0] - a @ cx, ball[:, 1] - 0.5 * g * tt ** 2 - a @ cy])
    return np.array([cx[1], cy[1]]), float(np.sqrt(np.mean(res ** 2)))


#: marker frames before the detected release searched for the instant the ball left the hand
RELEASE_SEARCH_FRAMES = 4


def _ballistic_fit(t, ball, t0, g):
    """x = x0 + vx tau, y = y0 + vy tau + g tau^2 / 2 (tau = t - t0): ((x0, y0), (vx, vy), rms)."""
    tau = t - t0
    a = np.column_stack([np.ones_like(tau), tau])
    cx, *_ = np.linalg.lstsq(a, ball[:, 0], rcond=None)
    cy, *_ = np.linalg.lstsq(a, ball[:, 1] - 0.5 * g * tau ** 2, rcond=None)
    res = np.concatenate([ball[:, 0] - a @ cx, ball[:, 1] - 0.5 * g * tau ** 2 - a @ cy])
    return np.array([cx[0], cy[0]]), np.array([cx[1], cy[1]]), float(np.sqrt(np.mean(res ** 2)))


def release_instant(t: np.ndarray, ball: np.ndarray, k_br: int, g: float = -9.81,
                    fit_frames: int = RELEASE_FIT_FRAMES, search_frames: int = RELEASE_SEARCH_FRAMES,
                    step: float = 2e-5, dist: np.ndarray | None = None) -> dict:
    """The instant the ball left the hand, between marker frames, and its velocity then.

    The 2 cm rule (:func:`ball_release_frame`, 5.5.1) finds a frame ``k_br`` at which the ball
    has certainly left the hand; it is late by the time the ball takes to move 2 cm from the
    hand (two frames at 300 Hz on the built-in bowler). After release the ball flies under
    gravity alone (5.6.6); before it, it moves with the hand, which accelerates it along a
    curve. Its velocity is continuous at release, so the in-hand path leaves the free-flight
    path tangentially: the ball's deviation from the free-flight fit is A (t_r - t)^2 / 2 before
    the release t_r and 0 after. ``t_r`` is the least-squares fit of that model (A free, t_r on
    a ``step`` grid) to the ``search_frames`` frames before ``k_br`` and the fit frames, with the
    free-flight fit redone on the frames after ``t_r`` (twice).

    When the fit runs to its earliest candidate (no in-hand curvature above the marker noise) and
    the ball-wrist distance ``dist`` is given, t_r is where that distance starts to grow
    (:func:`distance_growth_instant`) instead.

    Returns {"time": t_r (s, the file's time base), "velocity": (2,) m/s at t_r, "fit_rms_m",
    "fit_first_frame", "frames": frames fitted, "method"}.
    """
    k_fit = k_br
    lo = max(0, k_br - search_frames)
    t_r = float(t[k_br])
    for _ in range(2):
        sl = slice(k_fit, min(t.size, k_fit + fit_frames))
        p0, v0, _ = _ballistic_fit(t[sl], ball[sl], t[k_fit], g)
        idx = np.arange(lo, sl.stop)
        tau = t[idx] - t[k_fit]
        free = np.column_stack([p0[0] + v0[0] * tau, p0[1] + v0[1] * tau + 0.5 * g * tau ** 2])
        e = ball[idx] - free
        grid = np.arange(t[lo], t[k_br] + 0.5 * step, step)
        best, t_best = np.inf, float(t[k_br])
        for tr in grid:
            h = np.where(t[idx] < tr, 0.5 * (tr - t[idx]) ** 2, 0.0)
            hh = float(h @ h)
            if hh == 0.0:
                ss = float(np.sum(e * e))
            else:
                amp = (h @ e) / hh
                ss = float(np.sum((e - np.outer(h, amp)) ** 2))
            if ss < best:
                best, t_best = ss, float(tr)
        t_r = t_best
        k_new = int(np.searchsorted(t, t_r, side="right"))
        if k_new == k_fit:
            break
        k_fit = min(k_new, k_br)
    method = "free flight"
    if t_r <= t[lo] + step and dist is not None:
        # no in-hand curvature seen above the noise (the fit ran to its earliest candidate):
        # the instant the ball-wrist distance starts to grow instead
        t_r, method = distance_growth_instant(t, dist, k_br, step=step), "distance growth"
        k_fit = min(int(np.searchsorted(t, t_r, side="right")), k_br)
    sl = slice(k_fit, min(t.size, k_fit + fit_frames))
    p0, v0, rms = _ballistic_fit(t[sl], ball[sl], t_r, g)
    return {"time": t_r, "velocity": v0, "fit_rms_m": rms, "fit_first_frame": int(k_fit),
            "frames": int(sl.stop - sl.start), "method": method}


def distance_growth_instant(t: np.ndarray, dist: np.ndarray, k_br: int, before: int = 6,
                            after: int = 3, step: float = 2e-5) -> float:
    """The instant the ball-wrist distance starts to grow (s): d = h before it, h + b tau +
    c tau^2 after (tau = t - t_r), least squares over ``before`` frames before the 2 cm frame
    ``k_br`` to ``after`` frames after it (t_r on a ``step`` grid). Biased late by about a
    frame (the growth starts slowly); the fallback of :func:`release_instant`."""
    idx = np.arange(max(0, k_br - before), min(t.size, k_br + after + 1))
    tt, dd = t[idx], dist[idx]
    best, t_best = np.inf, float(t[k_br])
    for tr in np.arange(tt[0], t[k_br], step):
        tau = np.clip(tt - tr, 0.0, None)
        a = np.column_stack([np.ones_like(tt), tau, tau * tau])
        c, *_ = np.linalg.lstsq(a, dd, rcond=None)
        ss = float(np.sum((a @ c - dd) ** 2))
        if ss < best:
            best, t_best = ss, float(tr)
    return t_best
