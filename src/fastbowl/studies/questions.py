"""The questions the thesis left for the future (section 10.3), as studies on the prepared
simulator.

Each question is a table of varied inputs (name, unit, nominal value, range or distribution) and
an analysis of the runs; every run is a torque-driven simulation of the bowler released by the
chapter-9 rule (fastbowl.studies.release: the bowling upper arm past the vertical and the ball's
predicted landing distance equal to the bowler's own run's), so "performance" is the ball
release speed of a delivery of the same length, as in the thesis's optimisations.

- ``initial-conditions``: the FFC state within the thesis's measurement uncertainties (COM
  velocity ±0.1 m/s, joint and trunk angles ±1°, angular velocities ±1 rad/s; the bounds of its
  matching, 8.2.1): central-difference sensitivities and a uniform sample.
- ``activation-noise``: Gaussian noise on every activation onset and ramp time and on the levels.
- ``segments``: each segment's mass, length and moment of inertia ±5 %, the model rebuilt.
- ``com-direction``: the COM velocity direction at FFC at constant speed; front-knee kinematics.
- ``strength``: each joint's strength scaled, technique re-optimised.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass

import numpy as np

from fastbowl.bowler import Bowler, load_bowler
from fastbowl.errors import InputError
from fastbowl.simulate.simulator import ACT_COLUMNS, IC_NAMES, N_IC, Simulator

QUESTIONS = ("initial-conditions", "activation-noise", "strength", "segments", "com-direction")

#: measurement uncertainties of the FFC state (thesis 8.2.1, the matching's bounds)
COM_VELOCITY_RANGE = 0.1            # m/s per component
ANGLE_RANGE = math.radians(1.0)     # rad
ANGULAR_VELOCITY_RANGE = 1.0        # rad/s

#: relative agreement of the two finite-difference steps below which a sensitivity is flagged
STEP_AGREEMENT = 0.25

#: the outputs every run reports (keys of RunOutputs' dict)
OUTPUTS = ("ball_speed_mps", "landing_distance_m", "release_time_s", "released",
           "penalties_incurred", "front_knee_ffc_deg", "front_knee_min_deg",
           "front_knee_release_deg", "peak_grf_x_N", "peak_grf_y_N")


def run_outputs(result) -> dict:
    """The study outputs of one run (NaN where not defined, e.g. no release)."""
    s = result.summary
    rel = bool(s["released"]) and s["status"] == "ok"
    out = {k: math.nan for k in OUTPUTS}
    out["released"] = 1.0 if rel else 0.0
    out["penalties_incurred"] = 1.0 if s.get("penalties_incurred") else 0.0
    if rel:
        out["ball_speed_mps"] = float(s["ball_release_speed_mps"])
        out["landing_distance_m"] = float(s["landing_distance_m"])
        out["release_time_s"] = float(s["release_time_s"])
        out["peak_grf_x_N"], out["peak_grf_y_N"] = (float(v) for v in s["peak_grf_N"])
    knee = result.joint_angles.get("front_knee")
    if knee is not None and knee.size:
        t = result.time
        t_end = s["release_time_s"] if rel else s["end_time_s"]
        upto = t <= t_end + 1e-12
        out["front_knee_ffc_deg"] = math.degrees(float(knee[0]))
        out["front_knee_min_deg"] = math.degrees(float(knee[upto].min()))
        out["front_knee_release_deg"] = math.degrees(float(np.interp(t_end, t, knee)))
    return out


def _score(out: dict) -> float:
    """What a sampling run reports as its score: the negated ball speed (inf: no release)."""
    v = out["ball_speed_mps"]
    return -v if math.isfinite(v) else math.inf


class StudyRun:
    """A picklable objective ``x -> (score, outputs)`` on one bowler (a Simulator built once per
    process). ``kind``: "initial" (x: IC offsets, IC_NAMES layout), "activations" (x: the
    (13, 7) profiles flattened), or "segments" (x: [segment index, property index, factor];
    one Simulator per variant, kept)."""

    def __init__(self, bowler: Bowler, kind: str):
        self.bowler = bowler
        self.kind = kind
        self._sim = None
        self._variants: dict = {}

    def __getstate__(self):
        return {"bowler": (self.bowler.data, self.bowler.path, self.bowler.name),
                "kind": self.kind}

    def __setstate__(self, st):
        data, path, name = st["bowler"]
        self.__init__(Bowler(data=data, path=path, name=name), st["kind"])

    @property
    def sim(self) -> Simulator:
        if self._sim is None:
            self._sim = Simulator(self.bowler, "torque")
        return self._sim

    def __call__(self, x):
        x = np.asarray(x, dtype=float)
        if self.kind == "initial":
            r = self.sim.run(initial=x)
        elif self.kind == "activations":
            r = self.sim.run(activations=x.reshape(self.sim.config.act.shape))
        elif self.kind == "segments":
            key = (int(x[0]), int(x[1]), float(x[2]))
            if key not in self._variants:
                self._variants[key] = Simulator(
                    scaled_bowler(self.bowler, SEGMENTS[key[0]], PROPERTIES[key[1]], key[2]),
                    "torque")
            r = self._variants[key].run()
        else:
            raise InputError(None, "kind", f"unknown study run kind {self.kind!r}")
        out = run_outputs(r)
        return _score(out), out


# ---- initial conditions ----------------------------------------------------------------------
def initial_condition_inputs(sim: Simulator) -> list[dict]:
    """The FFC-state inputs of a torque-driven simulator: name, unit, index in IC_NAMES, the
    half-range (SI) and its display unit."""
    rows = [dict(name="com_vx", unit="m/s", index=0, range=COM_VELOCITY_RANGE),
            dict(name="com_vy", unit="m/s", index=1, range=COM_VELOCITY_RANGE),
            dict(name="trunk_angle", unit="deg", index=2, range=ANGLE_RANGE),
            dict(name="trunk_angular_velocity", unit="rad/s", index=3,
                 range=ANGULAR_VELOCITY_RANGE)]
    for j in sim.free_joints:
        rows.append(dict(name=f"{j}_angle", unit="deg", index=IC_NAMES.index(f"{j}_angle"),
                         range=ANGLE_RANGE))
        rows.append(dict(name=f"{j}_velocity", unit="rad/s",
                         index=IC_NAMES.index(f"{j}_velocity"), range=ANGULAR_VELOCITY_RANGE))
    return rows


def _display(value: float, unit: str) -> float:
    return math.degrees(value) if unit == "deg" else value


def initial_condition_points(inputs, steps=(1.0, 0.5), samples=256, seed=1):
    """The runs of the initial-conditions study: the nominal state, the central-difference pairs
    at each relative step (a fraction of each input's half-range), and a uniform sample of the
    whole box. Returns (X [n, N_IC], layout dict)."""
    rows = [np.zeros(N_IC)]
    fd = []
    for h in steps:
        for inp in inputs:
            for sgn in (1.0, -1.0):
                x = np.zeros(N_IC)
                x[inp["index"]] = sgn * h * inp["range"]
                rows.append(x)
            fd.append((h, inp["name"]))
    rng = np.random.default_rng(seed)
    u = rng.uniform(-1.0, 1.0, size=(samples, len(inputs)))
    for k in range(samples):
        x = np.zeros(N_IC)
        for j, inp in enumerate(inputs):
            x[inp["index"]] = u[k, j] * inp["range"]
        rows.append(x)
    return np.array(rows), {"steps": list(steps), "n_fd": 2 * len(steps) * len(inputs),
                            "samples": samples, "unit_sample": u}


def sensitivities(inputs, outs, steps, output="ball_speed_mps"):
    """Central differences of ``output`` per input and step: d output / d input (per display
    unit) from the runs laid out by initial_condition_points."""
    res = {}
    k = 1
    for h in steps:
        for inp in inputs:
            fp, fm = outs[k][output], outs[k + 1][output]
            k += 2
            step = _display(h * inp["range"], inp["unit"])
            res.setdefault(inp["name"], {})[h] = (fp - fm) / (2 * step)
    return res


def _stats(values) -> dict:
    v = np.asarray([x for x in values if math.isfinite(x)], dtype=float)
    if v.size == 0:
        return {"n": 0}
    return {"n": int(v.size), "mean": float(v.mean()), "sd": float(v.std(ddof=1)) if v.size > 1 else 0.0,
            "min": float(v.min()), "p5": float(np.percentile(v, 5)),
            "p50": float(np.percentile(v, 50)), "p95": float(np.percentile(v, 95)),
            "max": float(v.max())}


def analyse_initial_conditions(inputs, outs, layout) -> dict:
    steps = layout["steps"]
    sens = sensitivities(inputs, outs, steps)
    h0 = steps[0]
    table = []
    for inp in inputs:
        s = sens[inp["name"]]
        rng_disp = _display(inp["range"], inp["unit"])
        a, b = s[steps[0]], s[steps[-1]]
        agree = abs(a - b) <= STEP_AGREEMENT * max(abs(a), abs(b)) + 1e-9
        table.append({
            "input": inp["name"], "unit": inp["unit"], "half_range": rng_disp,
            "sensitivity_mps_per_unit": s[h0],
            "sensitivity_at_steps": {str(h): s[h] for h in steps},
            "effect_over_half_range_mps": s[h0] * rng_disp,
            "steps_agree": bool(agree),
        })
    table.sort(key=lambda r: -abs(r["effect_over_half_range_mps"]))
    for rank, r in enumerate(table, 1):
        r["rank"] = rank
    sample = outs[1 + layout["n_fd"]:]
    u = layout["unit_sample"]
    speed = np.array([o["ball_speed_mps"] for o in sample])
    ok = np.isfinite(speed)
    corr = {}
    if ok.sum() > 2:
        for j, inp in enumerate(inputs):
            c = np.corrcoef(u[ok, j], speed[ok])[0, 1]
            corr[inp["name"]] = float(c) if math.isfinite(c) else 0.0
    return {
        "nominal": outs[0],
        "local_sensitivities": table,
        "method": (f"central differences of ball release speed at steps of {steps} of each "
                   "input's half-range (the first is ranked); effect = sensitivity x half-range; "
                   f"steps_agree: the two steps' differences within {STEP_AGREEMENT:.0%} (the "
                   "response is not smooth where a contact point bounces)"),
        "sample": {
            "distribution": "uniform in the box of the half-ranges, all inputs at once",
            "n": int(len(sample)),
            "ball_speed_mps": _stats(speed),
            "landing_distance_m": _stats([o["landing_distance_m"] for o in sample]),
            "released_fraction": float(np.mean([o["released"] for o in sample])),
            "penalised_fraction": float(np.mean([o["penalties_incurred"] for o in sample])),
            "correlation_with_ball_speed": corr,
        },
    }


# ---- activation noise --------------------------------------------------------------------------
TIMING_COLUMNS = ("ts1", "tr1", "t2", "tr2")


def draw_noise(rng, n: int, n_profiles: int) -> dict:
    """Standard-normal draws for n noisy copies of the profiles: "timing" [n, profiles, 4]
    (ts1, tr1, t2, tr2) and "level" [n, profiles, 3] (a0, a1, a2). Drawn once and applied to any
    profiles (common random numbers: every candidate of a robust optimisation meets the same
    noise)."""
    return {"timing": rng.standard_normal((n, n_profiles, 4)),
            "level": rng.standard_normal((n, n_profiles, 3))}


def apply_noise(act: np.ndarray, noise: dict, timing_sd: float, level_sd: float) -> np.ndarray:
    """The (13, 7) profiles with the noise draws scaled by the SDs: every onset (ts1 and the
    second ramp's start t2 = ts1 + tr1 + ts2) and ramp time (tr1, tr2) + timing_sd z (s), every
    level (a0, a1, a2) + level_sd z, clipped to [0, 1]; ramp times kept >= 1 ms and the second
    ramp after the first. Returns [n, 13, 7]."""
    c = {k: ACT_COLUMNS.index(k) for k in ACT_COLUMNS}
    zt, zl = noise["timing"], noise["level"]
    out = np.repeat(act[None], zt.shape[0], axis=0).copy()
    ts1 = act[:, c["ts1"]] + timing_sd * zt[:, :, 0]
    tr1 = np.maximum(act[:, c["tr1"]] + timing_sd * zt[:, :, 1], 1e-3)
    t2 = act[:, c["ts1"]] + act[:, c["tr1"]] + act[:, c["ts2"]] + timing_sd * zt[:, :, 2]
    tr2 = np.maximum(act[:, c["tr2"]] + timing_sd * zt[:, :, 3], 1e-3)
    out[:, :, c["ts1"]] = ts1
    out[:, :, c["tr1"]] = tr1
    out[:, :, c["ts2"]] = np.maximum(t2 - ts1 - tr1, 0.0)
    out[:, :, c["tr2"]] = tr2
    for j, k in enumerate(("a0", "a1", "a2")):
        out[:, :, c[k]] = np.clip(act[:, c[k]] + level_sd * zl[:, :, j], 0.0, 1.0)
    return out


def noisy_activations(act: np.ndarray, rng, timing_sd: float, level_sd: float,
                      n: int) -> np.ndarray:
    """n noisy copies of the (13, 7) profiles (draw_noise + apply_noise). Returns [n, 13, 7]."""
    return apply_noise(act, draw_noise(rng, n, act.shape[0]), timing_sd, level_sd)


# ---- segments ------------------------------------------------------------------------------------
SEGMENTS = ("front_toes", "front_foot", "front_shank", "front_thigh", "trunk_head",
            "front_upper_arm", "front_forearm_hand", "bowling_upper_arm", "bowling_forearm",
            "bowling_hand", "back_thigh", "back_shank", "back_foot", "back_toes")
PROPERTIES = ("mass", "length", "inertia")
#: the wobbling element of each segment that has one (its soft tissue)
_WOBBLING_OF = {"front_shank": "front_shank", "front_thigh": "front_thigh", "trunk_head": "trunk",
                "back_thigh": "back_thigh", "back_shank": "back_shank"}
_LENGTH_KEYS = ("length", "com", "mtp_heel", "com_along_heel", "com_normal")
#: the trunk's lengths are functions of the trunk angle: its length variant scales them
_TRUNK_LENGTH_FUNCTIONS = ("trunk_head_length", "hip_shoulder_length")


def scaled_bowler(bowler: Bowler, segment: str, prop: str, factor: float) -> Bowler:
    """The bowler with one segment's mass, length or inertia scaled by ``factor``, the model kept
    consistent: the segment's rigid and wobbling parts scale together (the wobbling split is a
    fraction of the segment); a heavier segment of the same shape has its moment of inertia
    scaled with its mass, a longer one its inertia with the length squared and its centres of mass
    and contact geometry (the foot's MTP-heel side, its COM offsets) with the length."""
    if segment not in SEGMENTS or prop not in PROPERTIES:
        raise InputError(bowler.path, "segments", f"unknown segment/property {segment}/{prop}")
    d = copy.deepcopy(bowler.data)
    seg = d["segments"][segment]
    wob = d["wobbling"].get(_WOBBLING_OF.get(segment, ""), None)
    parts = [seg] + ([wob] if wob is not None else [])
    for p in parts:
        if prop == "mass":
            p["mass"] = p["mass"] * factor
            p["inertia"] = p["inertia"] * factor
        elif prop == "inertia":
            p["inertia"] = p["inertia"] * factor
        else:
            for k in _LENGTH_KEYS:
                if k in p:
                    p[k] = p[k] * factor
            p["inertia"] = p["inertia"] * factor * factor
    if prop == "length" and segment == "trunk_head":
        for name in _TRUNK_LENGTH_FUNCTIONS:
            tf = d["trunk_functions"][name]
            tf["a0"] = tf["a0"] * factor
            tf["a"] = [v * factor for v in tf["a"]]
            tf["b"] = [v * factor for v in tf["b"]]
    from fastbowl.bowler import validate

    path = f"{bowler.path} ({segment} {prop} x{factor:g})"
    validate(d, path)
    return Bowler(data=d, path=path, name=bowler.name)


def segment_points(step: float = 0.05) -> np.ndarray:
    rows = []
    for i in range(len(SEGMENTS)):
        for j in range(len(PROPERTIES)):
            for f in (1.0 + step, 1.0 - step):
                rows.append((i, j, f))
    return np.array(rows, dtype=float)


# ---- COM direction ------------------------------------------------------------------------------
def com_direction_offsets(v0, angles_deg) -> np.ndarray:
    """IC offsets that turn the FFC COM velocity v0 (x, y) to each direction (deg from the
    horizontal, negative = downwards) at constant speed."""
    v0 = np.asarray(v0, dtype=float)
    speed = float(np.hypot(*v0))
    X = np.zeros((len(angles_deg), N_IC))
    for k, a in enumerate(angles_deg):
        t = math.radians(a)
        X[k, 0] = speed * math.cos(t) - v0[0]
        X[k, 1] = speed * math.sin(t) - v0[1]
    return X


@dataclass
class Context:
    """A question's bowler (with the chapter-9 release rule) and its nominal run."""

    bowler: Bowler
    landing_distance_m: float
    sim: Simulator


def context(bowler, landing_distance=None) -> Context:
    from fastbowl.studies.release import with_landing_rule

    b = bowler if isinstance(bowler, Bowler) else load_bowler(bowler)
    b, landing = with_landing_rule(b, landing_distance)
    return Context(b, landing, Simulator(b, "torque"))
