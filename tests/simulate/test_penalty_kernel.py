"""The compiled penalty law (simulate.penalties.penalty_values) against the same quantities
written with numpy on random series, NaNs included (a diverged run's series hold NaNs)."""

import math

import numpy as np

from fastbowl.model import layout as L
from fastbowl.simulate import penalties as P


def _numpy_penalties(t, t_end, grf, ank, q, ang):
    upto = t <= t_end + 1e-12
    grf_y = grf[:, 0, 1] + grf[:, 1, 1] + grf[:, 2, 1]
    loaded = grf_y > 0.0
    if loaded[upto].any():
        i0 = int(np.argmax(loaded))
        d = ank[upto][i0:] - ank[i0]
        lo = loaded[upto][i0:]
        out = [max(0.0, float(np.abs(d[:, 1]).max()) - P.FOOT_VERTICAL_LIMIT_M),
               max(0.0, float(np.abs(d[:, 0]).max()) - P.FOOT_HORIZONTAL_LIMIT_M),
               float(np.sum(lo[:-1] & ~lo[1:])), float(not lo[-1])]
    else:
        out = [0.0, 0.0, 0.0, 1.0]
    for name, key in P._WOBBLE_COORDS.items():
        r = np.hypot(q[upto, L.CI[f"{key}_along"]], q[upto, L.CI[f"{key}_perp"]])
        out.append(max(0.0, float(r.max(initial=0.0)) - P.WOBBLING_LIMITS_M[name]))
    for j, (joint, (lo_, hi_)) in enumerate(P.ANGLE_BOUNDS_DEG.items()):
        x = ang[:, P._ANG[j]]
        if joint in P.WRAPPED:
            x = x % (2 * math.pi)
        a = np.degrees(x[upto])
        ex = 0.0
        if hi_ is not None:
            ex = max(ex, float(a.max(initial=-math.inf)) - hi_)
        if lo_ is not None:
            ex = max(ex, lo_ - float(a.min(initial=math.inf)))
        out.append(max(0.0, ex))
    return np.array(out)


def test_compiled_penalties_equal_the_numpy_formulas():
    rng = np.random.default_rng(20)
    for trial in range(200):
        n = int(rng.integers(1, 40))
        t = np.arange(n) * 1e-3
        grf = rng.normal(size=(n, 6, 2)) * 50
        ank = rng.normal(size=(n, 1, 2)) * 0.08
        q = rng.normal(size=(n, 33)) * 0.06
        ang = rng.normal(size=(n, 13)) * 3 + 3
        if trial % 3 == 0:
            for arr in (grf, ank, q, ang):
                arr[tuple(int(rng.integers(0, s)) for s in arr.shape)] = np.nan
        t_end = float(t[rng.integers(0, n)])
        got = P.penalty_array(t, t_end, grf, ank, 0, q, ang)
        ref = _numpy_penalties(t, t_end, grf, ank[:, 0], q, ang)
        assert np.array_equal(got, ref, equal_nan=True), (trial, got, ref)
        assert not np.isnan(got).any()   # every quantity is an excess: NaN counts as inside
