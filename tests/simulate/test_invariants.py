"""Physical verification of the simulator: invariants that hold whatever the parameters.

Each test states the physics it checks; tolerances are set by the integration tolerance used
(rtol 1e-10) with margin, not fitted to the code's output.
"""

import numpy as np
import pytest

from fastbowl.simulate import simulate

from sim_variants import constant_trunk_functions, hold_drivers, no_damping, variant


def test_energy_conserved_without_damping_contact_or_driving(felton):
    """Damping off, contact off, prescribed joints held fixed, no torques: kinetic + gravity +
    wobbling springs (k s^4/4) + ball spring is constant over 0.25 s."""
    b = variant(felton, lambda d: (hold_drivers(d), no_damping(d)))
    r = simulate(b, "torque", muscles=False, contact=False, release=False, t_max=0.25, rtol=1e-10, atol=1e-11)
    E = r.energy["total"]
    ke = r.energy["kinetic"]
    assert r.time[-1] == pytest.approx(0.25)
    assert ke.max() - ke.min() > 100.0, "the test must exchange energy (the body falls and moves)"
    assert r.energy["wobbling_springs"].max() > 1e-6, "wobbling springs must be loaded"
    drift = (E.max() - E.min()) / np.abs(E).max()
    assert drift <= 1e-6


def test_flight_com_parabola_and_angular_momentum(felton):
    """Contact off, torque joints passive: gravity is the only external force, so the COM follows
    the parabola of its initial velocity; with the massless-segment functions held constant every
    internal force and torque (springs, driven joints) is internal and the angular momentum about
    the COM is conserved. (The thesis's functions of the ABSOLUTE trunk angle are not rotation
    invariant, so with them the angular momentum is not conserved — checked too.) The hand-ball
    damper acts along the hand's axes on the relative velocity in the hand frame, so it is not a
    central force and exerts a small couple (measured: 2e-4 N m s over 0.25 s with the matched
    initial conditions); it is switched off here, the springs (central) stay on."""

    def edit(d):
        constant_trunk_functions(d)
        d["ball"]["damping"] = 0.0

    b = variant(felton, edit)
    r = simulate(b, "torque", muscles=False, contact=False, release=False, t_max=0.25, rtol=1e-10, atol=1e-11,
                 output_dt=5e-4)
    t = r.time
    c = r.points["com"]
    v0 = r.velocities["com"][0]
    g = felton["gravity"]["g"]
    assert np.abs(c[:, 0] - (c[0, 0] + v0[0] * t)).max() <= 1e-6
    assert np.abs(c[:, 1] - (c[0, 1] + v0[1] * t + 0.5 * g * t**2)).max() <= 1e-6
    H = r.angular_momentum
    assert np.abs(H - H[0]).max() <= 1e-6 * np.abs(H).max()
    # and the joints did move relative to each other (not a rigid-body trivial case)
    assert np.ptp(r.joint_angles["front_knee"]) > 0.05
    r2 = simulate(felton, "torque", muscles=False, contact=False, release=False, t_max=0.25, rtol=1e-10, atol=1e-11)
    H2 = r2.angular_momentum
    assert np.abs(H2 - H2[0]).max() > 1e-3 * np.abs(H2).max()


def test_contact_impulse_equals_momentum_change(felton):
    """With the foot on the ground: integral of the external force (ground + gravity) over the
    contact phase equals the change of linear momentum of the whole body."""
    r = simulate(felton, "torque", muscles=False, release=False, t_max=0.15, rtol=1e-10, atol=1e-11)
    s = r.summary
    M = s["total_mass_kg"]
    dv = np.array(s["com_velocity_end_mps"]) - np.array(s["com_velocity_ffc_mps"])
    net = np.array(s["net_impulse_Ns"])
    assert np.linalg.norm(s["impulse_Ns"]) > 50.0, "the foot must carry load"
    assert np.abs(net - M * dv).max() <= 1e-6 * np.abs(M * dv).max()


def test_angle_driven_mode_runs_and_reports_driving_torques(felton):
    r = simulate(felton, "angle", rtol=1e-7, atol=1e-8)
    s = r.summary
    assert s["status"] == "ok" and s["released"]
    assert set(r.driven) >= {"front_knee", "bowling_shoulder"}
    # the anatomical bowling-shoulder angle at release equals the release angle
    i = np.searchsorted(r.time, s["release_time_s"]) - 1
    assert r.joint_angles["bowling_shoulder"][i] <= felton["release"]["shoulder_angle"] + 1e-9
    # driven joints need torques; the knee of a braced front leg carries hundreds of Nm
    assert np.abs(r.joint_torques["front_knee"]).max() > 50.0
    assert np.all(np.isfinite(r.joint_torques["front_knee"]))
