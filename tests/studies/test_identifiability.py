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


def test_noise_check_excess_and_noise_intervals_hold_the_truth():
    """The noise check on a linear model r(u) = e + A u whose truth is u = 0: each replicate's
    own optimum lies below the truth by Delta_k = (A^T e_k)^T C (A^T e_k); the profile at the
    largest Delta holds the truth of every replicate (Cauchy-Schwarz) and of the reference's;
    a parameter the curvature pins but the noise moves is not identified."""
    from fastbowl.studies.identifiability import analyse, noise_check

    rng = np.random.default_rng(3)
    m, n = 40, 3
    A = rng.normal(size=(m, n)) * np.array([30.0, 3.0, 0.3])
    bounds = np.array([[0.0, 1.0]] * n)
    es = [rng.normal(0.0, 0.5, m) for _ in range(5)]
    # the reference data: the optimum of replicate 0 (its truth at u = 0)
    C0 = np.linalg.inv(A.T @ A)
    u_opt = -C0 @ A.T @ es[0]
    x0 = 0.5 + u_opt
    r0 = es[0] + A @ u_opt
    base = float(np.linalg.norm(r0))
    lam = (base + 0.1) ** 2 - base ** 2
    C = np.linalg.inv(A.T @ A + lam * np.eye(n))
    chk = noise_check(A, C, es[1:], base)
    g = A.T @ es[1]
    assert chk["excesses"][0] == pytest.approx(float(g @ C @ g), rel=1e-12)
    assert chk["excess"] == max(chk["excesses"])
    out = analyse(r0, A, x0, bounds, ["a", "b", "c"], noise={"residuals": es[1:]})
    for k, e in enumerate(es[1:]):
        # the replicate's own optimum (with the prior) within the noise intervals of its truth
        du = -C @ A.T @ e
        for i, name in enumerate("abc"):
            assert abs(du[i]) <= math.sqrt(C[i, i] * chk["excess"]) + 1e-12
    assert chk["excess"] > lam  # this noise moves the score by more than 0.1 pp
    for i, name in enumerate("abc"):
        q = out["parameters"][name]
        # the profile at the noise excess is wider than at 0.1 pp, so nothing is identified
        assert q["noise_interval_fraction_of_range"] >= q["interval_fraction_of_range"]
        assert not q["identified"]
        assert q["determined_within_noise"] == (q["noise_interval_fraction_of_range"] < 0.5)
    assert out["noise"]["replicates"] == 4 and out["noise"]["excess_pp"] > 0.1
    assert not out["noise"]["within_threshold"] and out["identified"] == []
    # the well-seen parameter is determined within the noise, the poorly seen one is not
    dwn = out["noise"]["determined_within_noise"]
    assert "a" in dwn and "c" not in dwn
    # noise that moves the score by less than 0.1 pp: a is identified again
    small = analyse(r0, A, x0, bounds, ["a", "b", "c"], noise={"residuals": [0.01 * e for e in es[1:]]})
    assert small["noise"]["within_threshold"]
    assert small["identified"] == analyse(r0, A, x0, bounds, ["a", "b", "c"])["identified"]
    assert "a" in small["identified"] and "c" not in small["identified"]


def test_align_cuts_and_pads_each_block_at_its_end():
    from fastbowl.studies.identifiability import align

    e = np.array([1.0, 2.0, 3.0, 10.0, 20.0, 30.0, 7.0])
    np.testing.assert_array_equal(align(e, [3, 3, 1], [2, 4, 1]), [1, 2, 10, 20, 30, 0, 7])
    with pytest.raises(ValueError):
        align(e, [3, 3], [3, 3])
