"""Drag-free flight to the ground: hand-computed cases."""

from __future__ import annotations

import math

import pytest

from fastbowl.scoring.ballistics import landing_distance, velocity_for_landing


def test_landing_distance_of_a_horizontal_release():
    # from 4.905 m with g = -9.81 the fall takes 1 s: 10 m/s travels 10 m
    assert landing_distance([0.3, 4.905], [10.0, 0.0], -9.81) == pytest.approx(10.0)
    # straight down at 4.905 m/s from 4.905 m: t^2 + t - 1 = 0
    t = (-1 + math.sqrt(5)) / 2
    assert landing_distance([0.0, 4.905], [2.0, -4.905], -9.81) == pytest.approx(2.0 * t)


def test_velocity_for_landing_inverts_landing_distance_on_the_flat_branch():
    vx, vy = velocity_for_landing(10.0, 10.0, 4.905, -9.81)
    assert (vx, vy) == pytest.approx((10.0, 0.0), abs=1e-9)
    vx, vy = velocity_for_landing(35.3, 13.0, 2.3, -9.81)
    assert math.hypot(vx, vy) == pytest.approx(35.3)
    assert landing_distance([0.0, 2.3], [vx, vy], -9.81) == pytest.approx(13.0)
    assert vy < 0  # a good length from 2.3 m at 35 m/s is released downwards, not lobbed
    with pytest.raises(ValueError):
        velocity_for_landing(5.0, 100.0, 2.0, -9.81)
