"""Recording from a real performance folder (the pipeline's output for a synthetic trial of the
kinematic stand-in), and the score of the stand-in against its own recording (physical
verification: the chain that made the recording scores near zero once the time bases agree)."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest

from scoring_fakes import PRE
from fastbowl.bowler import TORQUE_JOINTS
from fastbowl.errors import InputError
from fastbowl.performance.folder import read_table
from fastbowl.scoring import read_recording, score


def test_recording_keeps_the_contact_phase_on_the_recordings_own_samples(perf_folder):
    rec = read_recording(perf_folder)
    perf = json.loads((perf_folder / "performance.json").read_text())
    T = perf["contact_time_s"]
    assert rec.contact_time == T
    assert rec.peak_vertical_force == perf["peak_grf_N"][1]
    assert rec.com_velocity_release.tolist() == perf["com_velocity_release_mps"]
    assert rec.ball_velocity_release.tolist() == perf["ball_release_velocity_mps"]
    g = read_table(perf_folder / "grf.csv")
    inside = (g["time"] >= 0) & (g["time"] <= T + 1e-9)
    assert rec.grf_time.tolist() == g["time"][inside].tolist()      # every analog sample, none resampled
    assert rec.grf[:, 1].tolist() == g["fy"][inside].tolist()
    a = read_table(perf_folder / "angles.csv")
    ai = (a["time"] >= 0) & (a["time"] <= T + 1e-9)
    assert rec.angle_time.tolist() == a["time"][ai].tolist()
    assert set(rec.joint_angles) == set(TORQUE_JOINTS)
    assert rec.joint_angles["front_knee"].tolist() == a["front_knee"][ai].tolist()
    assert rec.bowler == "felton2014"


def test_the_stand_in_scores_near_zero_against_its_own_recording(perf_folder, kin):
    rec = read_recording(perf_folder)
    # the recording's clock starts at the detected contact, up to one frame after the true one
    delta = rec.performance["instants"]["ffc_file_time_s"] - PRE
    sim = type(kin)(**vars(kin))
    sim.time = kin.time - delta
    sim.release_time = kin.release_time - delta
    sim.velocities = dict(kin.velocities)
    sim.velocities["com"] = np.tile(rec.com_velocity_release + [0.1, 0.0], (kin.time.size, 1))
    d = score(sim, rec, "matching", penalty_table=())
    assert d["S1_force_percent"] < 0.5       # 5 N noise, filtered (measured 0.19 %)
    assert d["S3_trunk_deg"] < 0.2           # measured 0.02 deg
    assert d["S6_joint_angles_deg"] < 0.5    # measured 0.15 deg
    assert max(d["joint_rms_deg"].values()) < 0.5
    assert d["S4_ball_percent"] < 0.5        # 10-frame fit of the ball (measured 0.09 %)
    # the stand-in's COM velocity was set 0.1 m/s off in x: S2 = 100 * 0.1 / |v_rec|
    assert d["S2_com_percent"] == pytest.approx(10.0 / np.hypot(*rec.com_velocity_release))
    # the 2 cm release criterion (5.5.1) lags the true release: S5 is that lag in percent
    assert d["S5_time_percent"] == pytest.approx(100 * abs(sim.release_time - rec.contact_time) / rec.contact_time)
    assert d["score_percent"] == pytest.approx(d["fit_percent"])


def _broken(tmp_path, perf_folder, edit):
    d = tmp_path / "perf"
    shutil.copytree(perf_folder, d)
    edit(d)
    return d


def test_a_folder_without_performance_json_is_refused(tmp_path):
    with pytest.raises(InputError, match="performance.json"):
        read_recording(tmp_path)


@pytest.mark.parametrize("key", ["contact_time_s", "peak_grf_N", "com_velocity_release_mps",
                                 "ball_release_velocity_mps"])
def test_a_missing_or_malformed_key_names_the_file_and_key(tmp_path, perf_folder, key):
    def drop(d):
        p = json.loads((d / "performance.json").read_text())
        p[key] = "fast"
        (d / "performance.json").write_text(json.dumps(p))

    with pytest.raises(InputError) as e:
        read_recording(_broken(tmp_path, perf_folder, drop))
    assert e.value.field == key and e.value.source.endswith("performance.json")


def test_a_missing_column_names_the_table(tmp_path, perf_folder):
    def drop(d):
        t = read_table(d / "angles.csv")
        cols = [c for c in t if c != "front_knee"]
        np.savetxt(d / "angles.csv", np.column_stack([t[c] for c in cols]), delimiter=",",
                   header=",".join(cols), comments="")

    with pytest.raises(InputError) as e:
        read_recording(_broken(tmp_path, perf_folder, drop))
    assert e.value.field == "front_knee" and e.value.source.endswith("angles.csv")
