"""fastbowl.studies.identifiability on residual functions whose curvature is known (no
simulation): the profile interval of a linear residual model, the unseen direction getting the
whole range, and a correlated pair."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fastbowl.studies.identifiability import identifiability


def test_profile_intervals_of_a_linear_model():
    """r(u) = r0 + A u exactly: the Jacobian is A, and a parameter's interval is where the
    profiled model score stays within 0.1 of |r0|: half-width sqrt(c C_ii) of the range."""
    bounds = np.array([[0.0, 1.0], [0.0, 2.0], [-1.0, 1.0]])
    rng = bounds[:, 1] - bounds[:, 0]
    x0 = np.array([0.5, 1.0, 0.0])
    A = np.array([[40.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]])  # only u0 is seen
    r0 = np.array([0.0, 0.3, 0.4])   # |r0| = 0.5: the optimum's residual, orthogonal to A
    resid = lambda x: r0 + A @ ((x - bounds[:, 0]) / rng - (x0 - bounds[:, 0]) / rng)
    out = identifiability(resid, x0, bounds, ["a", "b", "c"])
    c = (0.5 + 0.1) ** 2 - 0.5 ** 2
    half = math.sqrt(c / (40.0 ** 2 + c))       # C_00 = 1 / (A^T A + lam), lam = c
    lo, hi = out["parameters"]["a"]["interval"]
    assert (hi - lo) / 2 == pytest.approx(half, rel=1e-6)
    # the profile score at the interval's end is |r0| + 0.1 (the prior term included)
    u = half
    assert math.sqrt(0.25 + (40 * u) ** 2 + c * u * u) == pytest.approx(0.6, rel=1e-6)
    assert out["parameters"]["a"]["identified"]
    # b and c are not seen: the whole range
    for n in ("b", "c"):
        assert out["parameters"][n]["interval"] == pytest.approx(list(bounds[["abc".index(n)]][0]))
        assert not out["parameters"][n]["identified"]
    assert out["runs"] == 4 and out["rank"] == 1 and out["identified"] == ["a"]


def test_a_pair_that_trades_off_is_correlated_and_not_identified():
    """r depends on u0 + u1 only: neither is identified on its own (the profile lets the other
    make up for it), the pair is correlated with r close to -1."""
    bounds = np.array([[0.0, 1.0], [0.0, 1.0]])
    x0 = np.array([0.4, 0.6])
    resid = lambda x: np.array([30.0 * (x[0] + x[1] - 1.0), 0.2])
    out = identifiability(resid, x0, bounds, ["p", "q"])
    assert out["correlated_pairs"] and out["correlated_pairs"][0]["r"] < -0.9
    assert not out["parameters"]["p"]["identified"] and not out["parameters"]["q"]["identified"]
    # each moves its whole range with the other compensating (the marginal, the other held,
    # would be 0.01 of the range wide)
    for n in ("p", "q"):
        assert out["parameters"][n]["interval_fraction_of_range"] > 0.9
