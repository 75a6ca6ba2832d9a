"""The penalty tables of 7.3.2, 8.3.2 and 9.2.1 and the function that applies them."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fastbowl.scoring.penalties import (angular_velocity_peaks, apply_penalties,
                                        determination_table, matching_table, optimisation_table)
from fastbowl.simulate.penalties import ANGLE_BOUNDS_DEG, WOBBLING_LIMITS_M


def _zeros(table):
    return {r.quantity: 0.0 for r in table}


def test_the_tables_hold_the_rows_of_their_sections():
    det = {r.quantity for r in determination_table()}
    assert {"foot_vertical_excess_m", "foot_horizontal_excess_m", "foot_take_offs",
            "foot_off_ground_at_end", "not_released"} <= det
    assert {f"wobbling_{s}_excess_m" for s in WOBBLING_LIMITS_M} <= det
    joints = {f"{j}_beyond_range_deg" for j in ANGLE_BOUNDS_DEG}
    assert not det & joints
    match = {r.quantity for r in matching_table()}
    # 8.3.2 adds Table 8.2's joint ranges; fastbowl's two FFC rows keep a run's start a contact
    assert match == det | joints | {"ffc_vertical_force_excess_N", "ffc_heel_force_N"}
    opt = optimisation_table(1000.0, 800.0)
    assert {r.quantity for r in opt} == joints | {"bowling_shoulder_peak_angular_velocity_deg_s",
                                                  "bowling_wrist_peak_angular_velocity_deg_s"}
    # the sizes the thesis prints are marked printed; the chosen ones not
    assert all(r.printed for r in opt)
    assert all(r.printed == (r.quantity in joints) for r in matching_table())


def test_foot_contact_rows_from_the_first_sample():
    """The FFC rows: 1 % per N of front vertical force over 25 N and of heel force at t = 0."""
    from types import SimpleNamespace

    from fastbowl.scoring import foot_contact_quantities

    grf = {"front_total": np.array([[0.0, 40.0], [0.0, 500.0]]),
           "front_heel": np.array([[0.0, 12.0], [0.0, 100.0]])}
    q = foot_contact_quantities(SimpleNamespace(grf=grf))
    assert q == {"ffc_vertical_force_excess_N": 15.0, "ffc_heel_force_N": 12.0}
    table = matching_table()
    total, per = apply_penalties(_zeros(table) | q, table)
    assert total == pytest.approx(27.0)


def test_matching_penalties_add_percent_per_unit_beyond_the_bound():
    table = matching_table()
    q = _zeros(table) | {"foot_vertical_excess_m": 0.002, "front_knee_beyond_range_deg": 3.0,
                         "foot_take_offs": 1.0}
    total, per = apply_penalties(q, table)
    # 1 % per mm (chosen) + 1 % per degree (8.3.2) + 10 % per take-off (chosen)
    assert per["foot_vertical_excess_m"] == pytest.approx(2.0)
    assert per["front_knee_beyond_range_deg"] == pytest.approx(3.0)
    assert total == pytest.approx(2.0 + 3.0 + 10.0)
    assert set(per) == {r.quantity for r in table}


def test_the_chosen_sizes_are_parameters():
    table = matching_table(foot_per_m=500.0, joint_per_deg=2.0)
    q = _zeros(table) | {"foot_vertical_excess_m": 0.002, "front_knee_beyond_range_deg": 3.0}
    assert apply_penalties(q, table)[0] == pytest.approx(1.0 + 6.0)


def test_optimisation_penalties_are_minus_one_per_degree_and_per_deg_s_over_the_matched_peak():
    table = optimisation_table(1000.0, 800.0)
    q = _zeros(table) | {"bowling_shoulder_peak_angular_velocity_deg_s": 1010.0,
                         "bowling_wrist_peak_angular_velocity_deg_s": 790.0,
                         "front_ankle_beyond_range_deg": 2.0}
    total, per = apply_penalties(q, table)
    assert per["bowling_shoulder_peak_angular_velocity_deg_s"] == pytest.approx(-10.0)
    assert per["bowling_wrist_peak_angular_velocity_deg_s"] == 0.0
    assert total == pytest.approx(-12.0)


def test_a_quantity_the_table_needs_must_be_given():
    table = determination_table()
    q = _zeros(table)
    del q["not_released"]
    with pytest.raises(KeyError, match="not_released"):
        apply_penalties(q, table)


def test_angular_velocity_peaks_come_from_the_angles_over_the_phase_only():
    t = np.linspace(0.0, 1.0, 101)
    shoulder = np.mod(10.0 * t, 2 * math.pi)            # 10 rad/s, wrapped as the output is
    wrist = np.where(t <= 0.5, 2.0 * t, 1.0 + 50.0 * (t - 0.5))  # 2 rad/s until 0.5 s, then fast
    p = angular_velocity_peaks(t, {"bowling_shoulder": shoulder, "bowling_wrist": wrist}, 0.5)
    assert p["bowling_shoulder_peak_angular_velocity_deg_s"] == pytest.approx(math.degrees(10.0))
    assert p["bowling_wrist_peak_angular_velocity_deg_s"] == pytest.approx(math.degrees(2.0))
