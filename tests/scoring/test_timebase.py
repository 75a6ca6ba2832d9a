"""The one time base: recorded samples FFC -> min(recorded release, last simulated sample at or
before the simulated release), the simulation linearly interpolated onto them."""

from __future__ import annotations

import math

import numpy as np
import pytest

from scoring_fakes import fake_result
from fastbowl.scoring import Recording, score
from fastbowl.scoring.components import angle_difference
from fastbowl.scoring.timebase import resample, resample_angle, window, window_end


def test_resample_is_linear_interpolation_onto_the_recorded_times():
    ts = [0.0, 0.001, 0.002]
    assert resample(ts, [0.0, 10.0, 30.0], [0.0005, 0.0015, 0.002]) == pytest.approx([5.0, 20.0, 30.0])
    two = resample(ts, [[0.0, 1.0], [10.0, 1.0], [30.0, 3.0]], [0.0015])
    assert two.shape == (1, 2) and two[0].tolist() == pytest.approx([20.0, 2.0])


def test_resample_refuses_to_extrapolate_unless_told_to_hold():
    with pytest.raises(ValueError):
        resample([0.0, 0.001], [0.0, 1.0], [0.002])
    assert resample([0.0, 0.001], [0.0, 1.0], [0.002], hold=True).tolist() == [1.0]


def test_an_angle_is_interpolated_across_its_2pi_wrap_not_through_pi():
    a = resample_angle([0.0, 1.0], [2 * math.pi - 0.01, 0.01], [0.5])
    assert abs(float(angle_difference(a[0], 0.0))) < 1e-12


def test_window_ends_at_the_earlier_release_on_sampled_times():
    ts = np.arange(0.0, 0.1005, 0.001)                # simulated output to 0.100 s
    assert window_end(ts, 0.1003, 0.12) == pytest.approx(0.100)   # simulation released first
    late = np.arange(0.0, 0.1505, 0.001)
    assert window_end(late, 0.1503, 0.12) == pytest.approx(0.12)  # recording released first
    assert window_end(ts, None, 0.2) == pytest.approx(0.100)      # no release: its last sample
    m, hold = window(np.array([-0.01, 0.0, 0.01, 0.02]), 0.015)
    assert m.tolist() == [False, True, True, False] and not hold
    m, hold = window(np.array([-0.01, 0.004, 0.01]), 0.002)       # ended before the first sample
    assert m.tolist() == [False, True, False] and hold


def _recording(t_rel=0.1):
    from fastbowl.bowler import TORQUE_JOINTS

    tg = np.arange(0.0, t_rel + 1e-9, 0.01)          # 11 "analog" samples, 0 ... 0.1 s
    ta = np.arange(0.0, t_rel + 1e-9, 0.02)          # 6 "marker frames"
    return Recording(source="rec", bowler=None, grf_time=tg,
                     grf=np.column_stack([np.zeros(tg.size), np.full(tg.size, 1000.0)]),
                     angle_time=ta, trunk=np.full(ta.size, math.pi / 2),
                     joint_angles={j: np.full(ta.size, math.pi) for j in TORQUE_JOINTS},
                     com_velocity_release=np.array([3.0, 0.5]),
                     ball_velocity_release=np.array([30.0, -5.0]), contact_time=t_rel,
                     peak_vertical_force=2000.0, performance={})


@pytest.mark.parametrize("t_sim", [0.08, 0.12])
def test_a_simulation_is_compared_only_up_to_the_earlier_release(t_sim):
    rec = _recording()
    ts = np.arange(0.0, t_sim + 1e-9, 0.001)
    # 100 N too much, but only after both releases: not inside the window
    fy = np.where(ts > min(t_sim, 0.1) + 0.0005, 1100.0, 1000.0)
    d = score(fake_result(ts, fy, t_sim), rec, "matching", penalty_table=())
    assert d["S1_force_percent"] == pytest.approx(0.0, abs=1e-12)
    assert d["window_end_s"] == pytest.approx(min(t_sim, 0.1))
    assert d["samples"]["grf"] == (9 if t_sim < 0.1 else 11)     # 0 ... 0.08 s or 0 ... 0.1 s
    assert d["S5_time_percent"] == pytest.approx(20.0)


def test_the_force_difference_inside_the_window_counts_at_every_recorded_sample():
    rec = _recording()
    ts = np.arange(0.0, 0.1 + 1e-9, 0.001)
    fy = np.where(ts > 0.0505, 1100.0, 1000.0)        # +100 N at the recorded 0.06 ... 0.1 s
    d = score(fake_result(ts, fy, 0.1), rec, "determination", penalty_table=())
    # horizontal 0; vertical 5 % at 5 of 11 samples -> RMS sqrt(5 * 25 / 11); S1 = half of it
    assert d["S1_force_percent"] == pytest.approx(0.5 * math.sqrt(125 / 11))
    assert d["S5_time_percent"] is None and d["S6_joint_angles_deg"] is None


def test_a_run_that_ended_before_the_first_recorded_sample_is_still_scored():
    rec = _recording()
    rec = Recording(**{**rec.__dict__, "grf_time": rec.grf_time + 0.004,
                       "angle_time": rec.angle_time + 0.004})
    ts = np.array([0.0, 0.001, 0.002])
    d = score(fake_result(ts, [1000.0, 1000.0, 1200.0], None), rec, "matching", penalty_table=())
    assert d["samples"] == {"grf": 1, "angles": 1}
    assert d["S1_force_percent"] == pytest.approx(0.5 * 10.0)    # 200 N held: 10 %, vertical only
    assert d["released"] is False
