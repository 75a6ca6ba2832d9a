"""Which parameters the data determine: the score's local curvature at a search's optimum.

Beyond the thesis (it reports the found values, not how well the data pin them). Method: a
Gauss-Newton model of the score in scaled parameters u = (x - low) / (high - low) (each bound
range is 1), from the Jacobian J of the score's signed residual vector r
(``fastbowl.scoring.residuals``: |r| is the score without its penalties) by forward finite
differences of step :data:`STEP` (backward at the upper bound): n + 1 runs.

    score(u)^2 ~ |r0 + J du|^2 + lam |du|^2

The ``lam`` term is the bound box as a weak prior: it alone raises the score by the threshold at
one full range from the optimum, so a direction the data do not see gets the whole range. The
interval of a parameter is its **profile**: the values it can take with every other parameter
re-optimised while the modelled score stays within :data:`THRESHOLD_PP` (0.1 percentage point)
of the optimum's score. The profile, not the marginal (others held), because the question is
whether some other combination of parameters can make up for a change: a marginal interval is
never wider than the profile and calls a parameter determined when another can take its place.
For a quadratic model the profile half-width is sqrt(C_ii c) with C = (J^T J + lam I)^-1 and
c = (s0 + 0.1)^2 - s0^2 (s0 = |r0|), centred on the optimum: the search's optimum is taken as
the minimum (it found none better; the gradient term is dropped, as Gauss-Newton does at
convergence). ``model_minimum_percent`` says how far below s0 the linear model itself would go.
Two parameters are strongly correlated when |C_ij| / sqrt(C_ii C_jj) > :data:`CORRELATION`
(they trade off against each other).

Noise (:func:`noise_check`): an optimum fitted to noisy data scores below the truth, so the truth
can lie outside a sharp 0.1-pp interval. Replicates of the recording made from the optimum's
own run, with the noise measured on the recording, give the score excess Delta that noise of
that level produces; ``noise_interval`` is the profile at that excess. A parameter is
``identified`` when its 0.1-pp interval is narrower than :data:`IDENTIFIED_FRACTION` of its
bound range and (with a noise check) its noise interval lies inside it (Delta <= c: the noise
moves the optimum no further than the interval reaches); ``determined_within_noise`` when the
noise interval alone is narrower than that fraction.

The model is local: twin experiments test it (docs/match.md, docs/determine.md).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np

STEP = 0.01                 # finite-difference step, fraction of each bound range
THRESHOLD_PP = 0.1          # the interval: the score within 0.1 percentage point of the optimum
IDENTIFIED_FRACTION = 0.5   # identified: the interval narrower than half the bound range
CORRELATION = 0.9           # strongly correlated pair: |r| above this
NOISE_REPLICATES = 4        # re-noised replicates of the optimum's own trials (noise check)


def jacobian(residual: Callable[[np.ndarray], np.ndarray | None], x: np.ndarray, bounds: np.ndarray,
             skip: Sequence[int] = (), step: float = STEP, r0: np.ndarray | None = None):
    """(r0, J in scaled units (m, n), failed parameter indices): forward differences of
    ``residual`` (x -> vector, or None for a failed run) at x. ``skip``: parameters left out
    (inert: their column is 0)."""
    x = np.asarray(x, dtype=float)
    lo, hi = bounds[:, 0], bounds[:, 1]
    rng = hi - lo
    if r0 is None:
        r0 = residual(x)
    if r0 is None:
        raise ValueError("the reference run failed: no curvature")
    J = np.zeros((r0.size, x.size))
    failed = []
    for i in range(x.size):
        if i in skip or rng[i] <= 0:
            continue
        h = step if x[i] + step * rng[i] <= hi[i] else -step
        xi = x.copy()
        xi[i] = x[i] + h * rng[i]
        ri = residual(xi)
        if ri is None or ri.shape != r0.shape or not np.all(np.isfinite(ri)):
            failed.append(i)
            continue
        J[:, i] = (ri - r0) / h
    return r0, J, failed


def analyse(r0: np.ndarray, J: np.ndarray, x: np.ndarray, bounds: np.ndarray,
            names: Sequence[str], score: float | None = None, *, threshold: float = THRESHOLD_PP,
            fraction: float = IDENTIFIED_FRACTION, correlation: float = CORRELATION,
            skip: Sequence[int] = (), failed: Sequence[int] = (), noise: dict | None = None) -> dict:
    """The ``identifiability`` block of match.json / determine.json from r0 and J (scaled).

    ``score``: the optimum's score (%, penalties included); default |r0|. ``noise``: the noise
    check (see :func:`noise_check`): {"residuals": [e_k (same layout as r0)], **what to report}."""
    x = np.asarray(x, dtype=float)
    lo, hi = bounds[:, 0], bounds[:, 1]
    rng = hi - lo
    s0 = float(np.linalg.norm(r0)) if score is None else float(score)
    base = float(np.linalg.norm(r0))
    c_prior = (base + threshold) ** 2 - base ** 2
    lam = c_prior  # the threshold reached at one full range (the prior of the bound box)
    H = J.T @ J + lam * np.eye(x.size)
    C = np.linalg.inv(H)
    g = J.T @ r0
    # diagnostic: the model's own minimum of |r|^2 + lam |du|^2 (below |r0|^2 when the linear
    # model sees a descent the search did not find: the model is only local)
    f_min = float(r0 @ r0 - g @ C @ g)
    # the search's optimum is taken as the minimum (it found none better): the interval is
    # centred on it and the score may rise by the threshold, c = (|r0| + 0.1)^2 - |r0|^2
    c = c_prior
    half = np.sqrt(np.clip(np.diag(C), 0.0, None) * c)
    sd = np.sqrt(np.clip(np.diag(C), 0.0, None))
    corr = C / np.outer(sd, sd)
    check = noise_check(J, C, noise["residuals"], base) if noise and noise.get("residuals") else None
    half_n = None if check is None else np.sqrt(np.clip(np.diag(C), 0.0, None) * check["excess"])
    params = {}
    for i, name in enumerate(names):
        centre = x[i]
        a, b = centre - half[i] * rng[i], centre + half[i] * rng[i]
        inert = i in skip
        narrow = 2 * half[i] < fraction
        extra = {}
        if half_n is not None:
            an, bn = centre - half_n[i] * rng[i], centre + half_n[i] * rng[i]
            # identified: the interval narrow, and the noise moves the optimum no further than
            # the interval reaches (the noise interval inside the 0.1-pp interval: the truth
            # lies inside the interval, as far as the replicates say)
            narrow = narrow and half_n[i] <= half[i] * (1.0 + 1e-9)
            extra = {"noise_interval": [float(max(an, lo[i])), float(min(bn, hi[i]))],
                     "noise_interval_fraction_of_range": float(min(1.0, 2 * half_n[i])),
                     "noise_shift_fraction_of_range": float(check["shift_rms"][i]),
                     "determined_within_noise": bool(not inert and i not in failed
                                                     and 2 * half_n[i] < fraction)}
        params[name] = {
            "value": float(x[i]), "bounds": [float(lo[i]), float(hi[i])],
            "interval": [float(max(a, lo[i])), float(min(b, hi[i]))],
            "interval_unclipped": [float(a), float(b)],
            "interval_fraction_of_range": float(min(1.0, 2 * half[i])),
            "identified": bool(not inert and i not in failed and narrow),
            **extra,
            **({"inert": True} if inert else {}),
            **({"failed_runs": True} if i in failed else {}),
        }
    pairs = []
    n = x.size
    for i in range(n):
        for j in range(i + 1, n):
            if abs(corr[i, j]) > correlation:
                pairs.append({"a": names[i], "b": names[j], "r": float(corr[i, j])})
    pairs.sort(key=lambda d: -abs(d["r"]))
    ident = [nm for nm, d in params.items() if d["identified"]]
    noise_doc = None
    if noise is not None and check is None:  # asked for, but every replicate failed
        noise_doc = {**{k: v for k, v in noise.items() if k != "residuals"}, "replicates": 0,
                     "within_threshold": None, "determined_within_noise": []}
    if check is not None:
        noise_doc = {**{k: v for k, v in noise.items() if k != "residuals"},
                     "replicates": len(noise["residuals"]),
                     "excess_squared_percent": check["excesses"],
                     "excess_pp": check["excess_pp"],
                     "within_threshold": bool(check["excess"] <= c * (1.0 + 1e-9)),
                     "determined_within_noise": [nm for nm, d in params.items()
                                                 if d.get("determined_within_noise")]}
    return {
        "method": ("Gauss-Newton curvature of the score's residuals in scaled parameters, forward "
                   f"differences of {STEP:g} of each range; profile intervals where the modelled "
                   f"score stays within {threshold:g} percentage point of the optimum; the bound "
                   "box as a prior that reaches the threshold at one full range"),
        "threshold_pp": threshold, "identified_fraction": fraction, "correlation": correlation,
        "score_percent": s0, "residual_norm_percent": base, "model_minimum_percent": math.sqrt(max(f_min, 0.0)),
        "runs": int(n + 1),
        "identified": ident, "n_identified": len(ident), "n_parameters": n,
        "parameters": params, "correlated_pairs": pairs, "noise": noise_doc,
        "rank": int(np.linalg.matrix_rank(J)) if J.size else 0,
    }


def noise_check(J: np.ndarray, C: np.ndarray, residuals: Sequence[np.ndarray], base: float) -> dict:
    """The score excess that noise of the measured level produces, from replicates.

    Each e_k is the residual vector of the optimum's own run against a replicate of the
    recording: the optimum simulated, written as a synthetic trial with the marker and force
    noise measured on the recording, processed again (the optimum plays the truth of a twin
    experiment whose truth is known). In the local model r(u) = e_k + J u the replicate's own
    optimum is du_k = -C J^T e_k and lies below the truth by Delta_k = (J^T e_k)^T C (J^T e_k)
    in squared score; a parameter's profile interval at a score excess Delta holds the truth
    whenever Delta >= Delta_k (|du_k,i| <= sqrt(C_ii Delta_k), Cauchy-Schwarz). The excess used
    is the largest of the K replicates: a further replicate exceeds it with probability
    1 / (K + 1). Returns {"excess", "excesses", "excess_pp", "shift_rms" (per parameter,
    fraction of its range)}."""
    G = np.array([J.T @ np.asarray(e, float) for e in residuals])
    D = np.einsum("ki,ij,kj->k", G, C, G)
    shifts = G @ C  # C symmetric: each row is -du_k
    excess = float(max(D.max(), 0.0))
    return {"excess": excess, "excesses": [float(d) for d in D],
            "excess_pp": float(math.sqrt(base * base + excess) - base),
            "shift_rms": np.sqrt(np.mean(shifts ** 2, axis=0))}


def measured_noise(performance: dict, markers: dict) -> dict:
    """The noise of a processed trial, measured: markers (m), the pseudo-data SD of every
    marker coordinate in ``markers.csv`` (``fastbowl.performance.splines.noise_sd``); forces
    (N), the plate's noise floor SD before contact (``instants.force_noise_floor.sd_N``)."""
    from fastbowl.performance.splines import noise_sd

    cols = [np.asarray(v, float) for k, v in markers.items()
            if k[-2:] in ("_x", "_y") and not k.startswith("com_")]
    floor = (performance.get("instants") or {}).get("force_noise_floor") or {}
    return {"markers_m": noise_sd(cols), "force_N": float(floor.get("sd_N", 0.0))}


def replicate_folder(result, bowler, performance: dict, noise: dict, folder, seed) -> None:
    """A replicate of a recording: the run ``result`` (dense output, e.g. output_dt 1/1500 s and
    0.05 s after release) written as a synthetic trial (``fastbowl synth``'s writer at the
    recording's rates) with the measured ``noise`` (:func:`measured_noise`), then processed
    with ``bowler`` into the performance folder ``folder``."""
    from pathlib import Path

    from fastbowl.performance.folder import write_folder
    from fastbowl.performance.pipeline import process_trial
    from fastbowl.performance.synth import write_synthetic_c3d

    meta = bowler.get("meta", {})
    rates = performance.get("rates") or {}
    c3d = Path(str(folder) + ".c3d")
    write_synthetic_c3d(str(c3d), result, front_leg=meta.get("front_leg", "left"),
                        bowling_arm=meta.get("bowling_arm", "right"), noise_mm=1e3 * noise["markers_m"],
                        force_noise_n=noise["force_N"], seed=seed,
                        g=float(bowler.get("gravity", {}).get("g", -9.81)),
                        point_rate=float(rates.get("point_hz", 300.0)),
                        analog_rate=float(rates.get("analog_hz", 1500.0)))
    write_folder(str(folder), process_trial(str(c3d), bowler.data), bowler.name)


def align(e: np.ndarray, sizes: Sequence[int], ref_sizes: Sequence[int]) -> np.ndarray:
    """A replicate's residual vector e (blocks of ``sizes``) laid out on the reference's blocks
    (``ref_sizes``): each block cut or zero-padded at its end. Per-sample blocks of two
    recordings that start at their own front foot contact differ by a sample at most there."""
    if len(sizes) != len(ref_sizes) or sum(sizes) != len(e):
        raise ValueError("block sizes do not describe the residual vector")
    out, k = [], 0
    for n, m in zip(sizes, ref_sizes):
        b = np.asarray(e[k:k + n], float)
        k += n
        out.append(b[:m] if n >= m else np.concatenate([b, np.zeros(m - n)]))
    return np.concatenate(out) if out else np.zeros(0)


def identifiability(residual, x, bounds, names, score=None, skip=(), r0=None, step: float = STEP,
                    noise: dict | None = None) -> dict:
    """:func:`jacobian` then :func:`analyse`."""
    bounds = np.asarray(bounds, dtype=float)
    r0, J, failed = jacobian(residual, np.asarray(x, float), bounds, skip=skip, step=step, r0=r0)
    return analyse(r0, J, np.asarray(x, float), bounds, list(names), score, skip=skip, failed=failed,
                   noise=noise)
