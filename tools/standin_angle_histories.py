"""Stand-in angle histories of the nine torque-driven joints for the ANGLE-driven mode.

The thesis drives its angle-driven model with the recorded joint angles of each trial (chapter 7);
none is printed. The torque-driven matched trial (chapter 8) reproduced the recorded joint angles
to 1.8 deg RMS (Table 8.4), so its kinematics are the closest available stand-in for the record:
this tool runs the built-in bowler torque-driven (its Appendix 11 activations and initial
conditions, and its matched values, docs/match.md) and prints, as bowler-file [drivers.*] tables, each
torque-driven joint's anatomical angle sampled every 0.5 ms over the impact (0-15 ms) and every
2.5 ms from there to ball release, then held. The four joints that are angle-driven in both modes are left as they are.

    python tools/standin_angle_histories.py > /tmp/drivers.toml
    python tools/standin_angle_histories.py --write src/fastbowl/bowlers/felton2014.toml

Each spline starts with the run's initial joint velocity and acceleration (start_velocity,
start_acceleration): the delivery is sensitive to the contact velocities at the impact, and the
not-a-knot end derivatives were up to 0.8 % off (front knee), which moved the angle-driven ball
speed by 1.8 m/s.
"""

from __future__ import annotations

import numpy as np

TORQUE_DRIVEN = ("front_mtp", "front_ankle", "front_knee", "front_hip", "back_hip",
                 "front_shoulder", "bowling_wrist", "bowling_elbow", "bowling_shoulder")
DT = 0.0025  # s: 2.5 ms knots (quintic splines; at 5 ms the re-matched run's front hip torque near 59 ms was missed by 12 % of its peak in inverse dynamics, 2.2 % at 2.5 ms)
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
    # the run's initial joint velocities and accelerations: a cubic through its first 50 us
    # (1 us samples); the splines start with them, so the angle-driven model starts as this run
    start = simulate(bowler, "torque", output_dt=1e-6, t_max=5e-5, release=False)
    out = {}
    series = {j: (r.joint_angles[j], start.joint_angles[j]) for j in TORQUE_DRIVEN}
    series["reference_trunk"] = (r.joint_angles["trunk"], start.joint_angles["trunk"])
    for j, (full, first) in series.items():
        a = np.unwrap(full)
        vals = np.interp(knots, r.time, a)
        _, c2, c1, _ = np.polyfit(start.time, np.unwrap(first), 3)
        # hold after release: two more knots at the release value keep the spline flat there
        t = knots + [knots[-1] + 0.05, 0.3]
        v = list(vals) + [vals[-1], vals[-1]]
        out[j] = (t, v, float(c1), float(2.0 * c2))
    return out, t_rel


def tables(h: dict, t_rel: float) -> dict[str, str]:
    out = {}
    for j, (t, v, v0, a0) in h.items():
        ref = j == "reference_trunk"
        lines = [f"[{j}]" if ref else f"[drivers.{j}]",
                 f"time = [{', '.join(f'{x:.4f}' for x in t)}]",
                 f"angle = [{', '.join(f'{x:.7f}' for x in v)}]",
                 f"start_velocity = {v0:.7g}",
                 f"start_acceleration = {a0:.7g}"]
        if not ref:
            lines.append('used_in = "angle"')
        lines += [
            'source = "stand-in: tools/standin_angle_histories.py (the torque-driven matched run of this '
            'bowler, sampled every 0.5 ms over the impact (0-15 ms) and every 2.5 ms to its release, then '
            'held)"',
            "stand_in = true",
            ('reasoning = "the trunk angle of the same run: the hip and shoulder drivers act on their '
             'joint coordinates along it, as the torque generators do (docs/bowler-format.md)"') if ref
            else ('reasoning = "no recorded history is printed in the thesis; the torque-driven matched '
                  'trial reproduced the recorded angles to 1.8 deg RMS (Table 8.4), so its kinematics '
                  f'stand in for the record (release at {t_rel:.4f} s)"'),
        ]
        out[j] = "\n".join(lines)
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
        head = f"[{j}]\n" if j == "reference_trunk" else f"[drivers.{j}]\n"
        if head not in text:  # first time: after the last driver
            last = text.rindex("[drivers.")
            end = text.index("\n\n", last)
            text = text[:end] + "\n\n" + tab + text[end:]
            continue
        a = text.index(head)
        b = text.index("\n\n", a)
        text = text[:a] + tab + text[b:]
    path.write_text(text)


if __name__ == "__main__":
    main()
