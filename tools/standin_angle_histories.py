"""Stand-in angle histories of the nine torque-driven joints for the ANGLE-driven mode.

The thesis drives its angle-driven model with the recorded joint angles of each trial (chapter 7);
none is printed. The torque-driven matched trial (chapter 8) reproduced the recorded joint angles
to 1.8 deg RMS (Table 8.4), so its kinematics are the closest available stand-in for the record:
this tool runs the built-in bowler torque-driven (its Appendix 11 activations and initial
conditions, and its calibrated stand-ins) and prints, as bowler-file [drivers.*] tables, each
torque-driven joint's anatomical angle sampled every 0.5 ms over the impact (0-15 ms) and every
5 ms from there to ball release, then held. The four joints that are angle-driven in both modes are left as they are.

    python tools/standin_angle_histories.py > /tmp/drivers.toml
    python tools/standin_angle_histories.py --write src/fastbowl/bowlers/felton2014.toml

Driven by these histories the angle-driven model follows the torque-driven run only roughly
(README, "matched trial"): its initial joint velocities are the splines' end derivatives, and the
run is sensitive to the contact velocities at the impact.
"""

from __future__ import annotations

import numpy as np

TORQUE_DRIVEN = ("front_mtp", "front_ankle", "front_knee", "front_hip", "back_hip",
                 "front_shoulder", "bowling_wrist", "bowling_elbow", "bowling_shoulder")
DT = 0.005  # s: 5 ms knots (quintic splines; the fastest joint, the wrist, changes ~1 deg/ms)
DT_IMPACT, T_IMPACT = 0.0005, 0.015  # 0.5 ms knots over the impact: the ankle and knee change fastest
# there, and the splines' derivatives at t = 0 are the angle-driven model's initial joint velocities


def histories(bowler="felton2014"):
    from fastbowl.simulate import simulate

    r = simulate(bowler, "torque", output_dt=DT_IMPACT / 5)
    t_rel = r.summary["release_time_s"]
    if t_rel is None:
        raise SystemExit("the torque-driven run does not release: no histories to take")
    early = [i * DT_IMPACT for i in range(int(round(T_IMPACT / DT_IMPACT)))]
    n_knots = int(np.floor(t_rel / DT + 1e-9)) + 1
    knots = early + [i * DT for i in range(n_knots) if i * DT >= T_IMPACT - 1e-12]
    if t_rel - knots[-1] > 1e-6:
        knots.append(t_rel)
    out = {}
    for j in TORQUE_DRIVEN:
        a = np.unwrap(r.joint_angles[j])
        vals = np.interp(knots, r.time, a)
        # hold after release: two more knots at the release value keep the spline flat there
        t = knots + [knots[-1] + 0.05, 0.3]
        v = list(vals) + [vals[-1], vals[-1]]
        out[j] = (t, v)
    return out, t_rel


def tables(h: dict, t_rel: float) -> dict[str, str]:
    out = {}
    for j, (t, v) in h.items():
        out[j] = "\n".join([
            f"[drivers.{j}]",
            f"time = [{', '.join(f'{x:.4f}' for x in t)}]",
            f"angle = [{', '.join(f'{x:.6f}' for x in v)}]",
            'used_in = "angle"',
            'source = "stand-in: tools/standin_angle_histories.py (the torque-driven matched run of this '
            'bowler, sampled every 0.5 ms over the impact (0-15 ms) and every 5 ms to its release, then held)"',
            "stand_in = true",
            'reasoning = "no recorded history is printed in the thesis; the torque-driven matched trial '
            'reproduced the recorded angles to 1.8 deg RMS (Table 8.4), so its kinematics stand in for the '
            f'record (release at {t_rel:.4f} s)"',
        ])
    return out


def main() -> None:
    import argparse
    from pathlib import Path

    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--write", default=None, metavar="BOWLER_TOML",
                    help="replace the nine [drivers.*] tables of this bowler file in place "
                    "(default: print them)")
    args = ap.parse_args()
    h, t_rel = histories(args.write or "felton2014")
    tabs = tables(h, t_rel)
    if not args.write:
        print("\n\n".join(tabs.values()))
        return
    path = Path(args.write)
    text = path.read_text()
    for j, tab in tabs.items():
        head = f"[drivers.{j}]\n"
        a = text.index(head)
        b = text.index("\n\n", a)
        text = text[:a] + tab + text[b:]
    path.write_text(text)


if __name__ == "__main__":
    main()
