"""Parameter determination (thesis chapter 7): the angle-driven model matched to several recorded
deliveries at once, and evaluated on another.

The study is data: :func:`parameter_table` builds the ParameterTable of section 7.2 from the
trials' ``fastbowl process`` folders, :class:`Determination` is its objective (eq 7.1: the mean
over the trials of eq 7.2 plus the 7.3.2 penalties, through :mod:`fastbowl.scoring`), and
:func:`evaluation_table` / :class:`Evaluation` are section 7.5 (the common parameters fixed, the
evaluation trial's own initial conditions and release parameter free). Reference:
docs/determine.md.

Parameters (SI units; ``trial=i`` = the i-th trial's own):

- 18 viscoelastic parameters common to all trials (7.2.2.4, 7.2.2.6): the front toe, MTP and
  heel vertical stiffness [0, 1e5] N/m and damping [0, 1e5] N s/m^2, horizontal stiffness
  [0, 20] 1/m and damping [0, 1] s/m; the trunk, thigh and shank wobbling stiffness [0, 5000]
  N/m^3 and damping [0, 3000] N s/m, each shared by the proximal and distal spring and (thigh,
  shank) by both legs.
- the three front-foot natural lengths (7.2.2.4), common: for each point the window between
  its lowest recorded height from FFC to release (after impact: the spring of a point that
  carries load is compressed below its natural length there) and its height
  :data:`PRE_IMPACT_S` before FFC (before impact: the force plate reads no load before FFC, so
  no spring is compressed there), from ``markers.csv``; the trials' windows intersected.
- the ball's distance from the wrist (7.2.2.1), common: from the smallest sagittal ball-wrist
  distance recorded (FFC -> release, every trial) to the hand length (the bowler file's
  ``segments.bowling_hand.length``).
- per trial: the COM velocity at FFC (+-0.1 m/s each component) and the trunk angular velocity
  (+-1 rad/s) as offsets from the recorded initial conditions (7.2.1.1), and the release
  shoulder angle (AHSE) inside the trial's release window (7.2.2.2): the recorded
  bowling-shoulder angle (``angles.csv``) from ``instants.release_window_start_time_s`` to
  ``instants.release_detected_time_s`` (the 2 cm rule's frame), starting at the angle at
  ``instants.release_time_s`` (the release between frames).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from fastbowl.errors import InputError
from fastbowl.model import layout as L
from fastbowl.performance.folder import read_folder
from fastbowl.scoring import determination_table, read_recording, score, trials_score
from fastbowl.simulate.simulator import CONTACT_COLUMNS, IC_NAMES
from fastbowl.studies.parameters import Parameter, ParameterTable

#: before impact: the height of each foot point this long before FFC is the natural length's
#: upper bound (three frames at the thesis's 300 Hz)
PRE_IMPACT_S = 0.01
#: 7.2.1.1: initial-condition freedom
COM_VELOCITY_TOLERANCE = 0.1       # m/s, each component
TRUNK_RATE_TOLERANCE = 1.0         # rad/s
#: 7.2.2.4 (front foot) and 7.2.2.6 (wobbling) printed bounds, SI
FOOT_BOUNDS = {"vertical_stiffness": (0.0, 1.0e5, "N/m"), "vertical_damping": (0.0, 1.0e5, "N s/m^2"),
               "horizontal_stiffness": (0.0, 20.0, "1/m"), "horizontal_damping": (0.0, 1.0, "s/m")}
WOBBLING_BOUNDS = {"stiffness": (0.0, 5000.0, "N/m^3"), "damping": (0.0, 3000.0, "N s/m")}
FRONT_POINTS = ("toe", "mtp", "heel")
#: the wobbling parameters: name -> the spring rows (model.layout.SPRINGS) that take the value
#: (proximal and distal spring of the element; thigh and shank: both legs, 7.2.2.6)
WOBBLING_GROUPS = {g: tuple(r for r, (_, _, seg) in enumerate(L.SPRINGS) if seg.split("_")[-1] == g)
                   for g in ("trunk", "thigh", "shank")}
#: a report's components per trial (Table 7.2 layout)
COMPONENT_KEYS = ("S1_force_percent", "S2_com_percent", "S3_trunk_deg", "S4_ball_percent")


class Trial:
    """One recorded delivery: the folder, its performance.json, the Recording it is scored
    against, and the values the bounds come from."""

    def __init__(self, folder: str | Path):
        self.folder = str(folder)
        p = Path(folder)
        if not p.is_dir():
            raise InputError(self.folder, None, "no such performance folder")
        try:
            d = read_folder(p)
        except InputError:
            raise
        except (ValueError, KeyError, OSError) as exc:  # e.g. a performance.json that is not JSON
            raise InputError(self.folder, None, f"malformed performance folder: {type(exc).__name__}: {exc}") from None
        self.performance = d["performance"]
        src = str(p / "performance.json")
        perf = self.performance
        inst = perf.get("instants")
        if not isinstance(inst, dict):
            raise InputError(src, "instants", "missing table")
        self.recording = read_recording(p)
        self.bowler = (perf.get("source") or {}).get("bowler")
        try:
            self.mass = float(perf["mass_kg"])
        except (KeyError, TypeError, ValueError):
            raise InputError(src, "mass_kg", "missing or not a number") from None
        times = {}
        for key in ("release_window_start_time_s", "release_time_s"):
            v = inst.get(key)
            if not isinstance(v, (int, float)) or isinstance(v, bool) or not math.isfinite(v):
                raise InputError(src, f"instants.{key}", f"missing or not a number: {v!r}")
            times[key] = float(v)
        self.window_start, self.release_time = times["release_window_start_time_s"], times["release_time_s"]
        end = inst.get("release_detected_time_s", self.release_time)
        end = float(end) if isinstance(end, (int, float)) and not isinstance(end, bool) else self.release_time
        # the window ends where the 2 cm rule saw the ball gone (5.5.1); the release instant
        # fastbowl process estimates between frames lies inside it and starts the search
        self.window_end = max(end, self.release_time)
        if not self.window_start < self.window_end:
            raise InputError(src, "instants.release_window_start_time_s",
                             f"the release window {self.window_start:.4f} -> {self.window_end:.4f} s is empty")
        ang = d["angles"]
        if "bowling_shoulder" not in ang:
            raise InputError(str(p / "angles.csv"), "bowling_shoulder", "missing column")
        t = np.asarray(ang["time"], float)
        bs = np.asarray(ang["bowling_shoulder"], float)
        self.release_window = (float(np.interp(self.window_start, t, bs)),
                               float(np.interp(self.window_end, t, bs)))
        self.release_angle = float(np.interp(self.release_time, t, bs))
        self.markers = d["markers"]
        self._marker_src = str(p / "markers.csv")

    def _column(self, name):
        if name not in self.markers:
            raise InputError(self._marker_src, name, "missing column")
        return np.asarray(self.markers[name], float)

    def natural_length_window(self, point: str) -> tuple[float, float]:
        """(lowest height FFC -> release, height PRE_IMPACT_S before FFC) of front_<point> (m)."""
        t = self._column("time")
        y = self._column(f"front_{point}_y")
        if t[0] > -PRE_IMPACT_S:
            raise InputError(self._marker_src, "time", f"no marker frame {PRE_IMPACT_S} s before "
                             "front foot contact (the natural lengths' upper bound, section 7.2.2.4)")
        contact = (t >= 0.0) & (t <= self.release_time)
        if not contact.any():
            raise InputError(self._marker_src, "time", "no marker frame from FFC to release")
        return float(y[contact].min()), float(np.interp(-PRE_IMPACT_S, t, y))

    def smallest_ball_distance(self) -> float:
        """Smallest sagittal ball - bowling-wrist distance from FFC to release (m)."""
        t = self._column("time")
        d = np.hypot(self._column("ball_x") - self._column("bowling_wrist_x"),
                     self._column("ball_y") - self._column("bowling_wrist_y"))
        held = (t >= 0.0) & (t <= self.release_time)
        return float(d[held].min())


def read_trials(folders) -> list[Trial]:
    """The trials of the folders, checked to be one bowler's (performance.json ``source.bowler``
    and ``mass_kg`` agree)."""
    trials = [Trial(f) for f in folders]
    if not trials:
        raise InputError(None, "--trials", "no trials given")
    names = [str(Path(t.folder).resolve()) for t in trials]
    if len(set(names)) != len(names):
        raise InputError(None, "--trials", "a folder is given twice")
    ref = trials[0]
    for t in trials[1:]:
        if t.bowler != ref.bowler:
            raise InputError(str(Path(t.folder) / "performance.json"), "source.bowler",
                             f"{t.bowler!r}: the trials are from different bowlers ({ref.folder} is {ref.bowler!r})")
        if abs(t.mass - ref.mass) > 1e-6 * ref.mass:
            raise InputError(str(Path(t.folder) / "performance.json"), "mass_kg",
                             f"{t.mass} kg: the trials are from different bowlers ({ref.folder}: {ref.mass} kg)")
    return trials


def _contact_row(point: str) -> int:
    return [i for i, (_, foot, pt) in enumerate(L.CONTACTS) if foot == "front" and pt == point][0]


def common_parameters(trials, hand_length: float) -> list[Parameter]:
    """The 22 parameters common to the trials (18 viscoelastic, 3 natural lengths, ball)."""
    out = []
    for pt in FRONT_POINTS:
        r = _contact_row(pt)
        for col, (lo, hi, unit) in FOOT_BOUNDS.items():
            out.append(Parameter(f"front_{pt}_{col}", unit, lo, hi, "contact",
                                 (r, CONTACT_COLUMNS.index(col)), source="7.2.2.4"))
    for seg, rows in WOBBLING_GROUPS.items():
        for c, (key, (lo, hi, unit)) in enumerate(WOBBLING_BOUNDS.items()):
            out.append(Parameter(f"wobbling_{seg}_{key}", unit, lo, hi, "wobbling", (rows[0], c),
                                 source="7.2.2.6", shared=tuple((r, c) for r in rows[1:])))
    for pt in FRONT_POINTS:
        wins = [(t, t.natural_length_window(pt)) for t in trials]
        lo = max(w[0] for _, w in wins)
        hi = min(w[1] for _, w in wins)
        if not lo < hi:
            t_lo = max(wins, key=lambda tw: tw[1][0])[0]
            t_hi = min(wins, key=lambda tw: tw[1][1])[0]
            raise InputError(t_lo._marker_src, f"front_{pt}_y",
                             f"the natural-length window is empty: lowest height after impact "
                             f"{lo:.4f} m (here) is not below the height before impact {hi:.4f} m "
                             f"({t_hi._marker_src})")
        out.append(Parameter(f"front_{pt}_natural_length", "m", lo, hi, "contact",
                             (_contact_row(pt), 0), source="7.2.2.4 (markers.csv heights)"))
    d_min = min(t.smallest_ball_distance() for t in trials)
    if not d_min < hand_length:
        raise InputError(min(trials, key=lambda t: t.smallest_ball_distance())._marker_src, "ball",
                         f"smallest ball-wrist distance {d_min:.4f} m is not below the hand length "
                         f"{hand_length:.4f} m: the ball-distance window is empty")
    out.append(Parameter("ball_distance_from_wrist", "m", d_min, hand_length, "ball_distance",
                         source="7.2.2.1"))
    return out


def trial_parameters(trial: Trial, i: int, number: int | None = None) -> list[Parameter]:
    """The 4 parameters of trial index i (named trial<number>, default i + 1): COM velocity x, y
    and trunk angular velocity offsets at FFC, and the release shoulder angle."""
    n = i + 1 if number is None else number
    v = COM_VELOCITY_TOLERANCE
    w = TRUNK_RATE_TOLERANCE
    lo, hi = trial.release_window
    if not lo < hi:
        raise InputError(str(Path(trial.folder) / "angles.csv"), "bowling_shoulder",
                         f"the release window of shoulder angles is empty ({lo:.4f} -> {hi:.4f} rad)")
    return [
        Parameter(f"trial{n}_com_vx_offset", "m/s", -v, v, "initial", (IC_NAMES.index("com_vx"),),
                  trial=i, source="7.2.1.1"),
        Parameter(f"trial{n}_com_vy_offset", "m/s", -v, v, "initial", (IC_NAMES.index("com_vy"),),
                  trial=i, source="7.2.1.1"),
        Parameter(f"trial{n}_trunk_angular_velocity_offset", "rad/s", -w, w, "initial",
                  (IC_NAMES.index("trunk_angular_velocity"),), trial=i, source="7.2.1.1"),
        Parameter(f"trial{n}_release_shoulder_angle", "rad", lo, hi, "release", trial=i,
                  start=min(max(trial.release_angle, lo), hi),
                  source="7.2.2.2 (recorded bowling-shoulder angle over the release window; "
                  "start: at the recorded release)"),
    ]


def parameter_table(trials, hand_length: float) -> ParameterTable:
    """The ParameterTable of section 7.2: 22 common + 4 per trial."""
    ps = common_parameters(trials, hand_length)
    for i, t in enumerate(trials):
        ps += trial_parameters(t, i)
    return ParameterTable(ps)


def _load(bowler):
    from fastbowl.bowler import load_bowler

    b = bowler if hasattr(bowler, "data") else load_bowler(bowler)
    rule = b.get("release", {}).get("rule", "shoulder_angle")
    if rule != "shoulder_angle":
        # the release parameter of 7.2.2.2 is a shoulder angle inside the recorded window
        raise InputError(str(b.path), "release.rule", f"determination releases at a shoulder angle "
                         f"(section 7.2.2.2); this bowler's rule is {rule!r}")
    return b


def _simulator(bowler, folder, options):
    from fastbowl.simulate.simulator import Simulator

    return Simulator(bowler, "angle", performance=folder, **dict(options or {}))


def _run_and_score(sim, kw, recording, penalty_table, observe):
    """(score dict, result): fastbowl.scoring.score of one run. S2 compares the model's own COM
    velocity (every body, the wobbling masses' motion and the ball included) with the
    recording's, which ``fastbowl process`` measures as the same quantity (docs/performance.md)."""
    res = sim.run(**kw, observe=observe)
    return score(res, recording, "determination", penalty_table=penalty_table), res


def _report(s: dict, trial: int, folder: str) -> dict:
    return {"trial": trial, "folder": folder, **{k: s[k] for k in COMPONENT_KEYS},
            "score_percent": s["score_percent"], "fit_percent": s["fit_percent"],
            "penalties": {k: v for k, v in s["penalties"].items() if v != 0.0},
            "penalties_incurred": s["penalties_incurred"], "released": s["released"],
            "release_time_s": s["release_time_s"]}


class Determination:
    """The objective of section 7.3: P = mean over the trials of (eq 7.2 + 7.3.2 penalties).

    ``bowler``: name, path or Bowler; ``folders``: the trials' performance folders. One
    angle-mode Simulator per trial, driven by its folder. Calling it with x (the table's order)
    returns (P, {"P1": ..., "P2": ...}); a failed simulation scores nan.
    """

    def __init__(self, bowler, folders, *, trials=None, simulator_options=None):
        b = _load(bowler)
        self.bowler = b
        self.trials = trials if trials is not None else read_trials(folders)
        self.hand_length = float(b["segments"]["bowling_hand"]["length"])
        self.table = parameter_table(self.trials, self.hand_length)
        self.simulator_options = dict(simulator_options or {})
        self.sims = [_simulator(b, t.folder, simulator_options) for t in self.trials]
        self.penalty_table = determination_table()

    def start(self) -> np.ndarray:
        return self.table.start(self.sims[0])

    def score_trial(self, x, i: int, table: ParameterTable | None = None, trial_index: int | None = None,
                    observe: str = "summary"):
        """(score dict of fastbowl.scoring.score, result) of trial i for the values x."""
        tab = self.table if table is None else table
        kw = tab.kwargs(x, self.sims[i], i if trial_index is None else trial_index)
        return _run_and_score(self.sims[i], kw, self.trials[i].recording, self.penalty_table, observe)

    def __call__(self, x):
        comps = {}
        for i in range(len(self.trials)):
            try:
                s, _ = self.score_trial(x, i)
            except (InputError, FloatingPointError, ValueError, ZeroDivisionError):
                return math.nan, {}
            v = float(s["score_percent"])
            if not math.isfinite(v):
                return math.nan, {}
            comps[f"P{i + 1}"] = v
        return trials_score(list(comps.values())), comps

    def report(self, x) -> list[dict]:
        """Per trial: the Table 7.2 components, score and penalties for the values x."""
        return [_report(self.score_trial(x, i)[0], i + 1, t.folder) for i, t in enumerate(self.trials)]

    def identifiability(self, x, score_percent: float | None = None,
                        replicates: int | None = None, seed: int = 0) -> dict:
        """The ``identifiability`` block of determine.json at x (fastbowl.studies.identifiability):
        the trials' residual vectors, each over sqrt(number of trials), on the windows of the
        runs at x; ``replicates`` (default NOISE_REPLICATES; 0: none) re-noised replicates of
        the trials for the noise check (:meth:`noise_replicates`)."""
        from fastbowl.scoring import residuals
        from fastbowl.scoring.timebase import window_end
        from fastbowl.studies.identifiability import NOISE_REPLICATES, identifiability

        n = len(self.trials)
        t_ends = []
        for i, t in enumerate(self.trials):
            r = self.sims[i].run(**self.table.kwargs(x, self.sims[i], i), observe="summary")
            t_ends.append(window_end(r.time, r.release_time, t.recording.contact_time))

        def resid(xx):
            out = []
            for i, t in enumerate(self.trials):
                try:
                    r = self.sims[i].run(**self.table.kwargs(xx, self.sims[i], i), observe="summary")
                except (InputError, FloatingPointError, ValueError, ZeroDivisionError):
                    return None
                if r.summary.get("status") != "ok":
                    return None
                out.append(residuals(r, t.recording, "determination", t_end=t_ends[i]))
            return np.concatenate(out) / math.sqrt(n)

        k = NOISE_REPLICATES if replicates is None else int(replicates)
        noise = self.noise_replicates(x, t_ends, k, seed) if k > 0 else None
        return identifiability(resid, x, self.table.bounds, self.table.names, score=score_percent,
                               noise=noise)

    def noise_replicates(self, x, t_ends, replicates: int, seed: int = 0) -> dict:
        """The noise check's replicates (fastbowl.studies.identifiability.noise_check): per
        replicate, every trial's run at x written as a synthetic trial (``fastbowl synth``'s
        writer at the trial's rates) with the noise measured on the trial (markers: the
        pseudo-data SD of every marker coordinate, ``splines.noise_sd``; forces: the plate's
        noise floor SD, ``instants.force_noise_floor``), processed again with this bowler, and
        the run at x (its initial-condition offsets 0: the replicate recorded the run's own
        initial conditions; its release angle) scored against it (residual vector aligned on
        the trials' windows). A replicate that fails to process or run is left out."""
        import tempfile

        from fastbowl.scoring import residuals
        from fastbowl.scoring.timebase import window, window_end
        from fastbowl.simulate.simulator import Simulator
        from fastbowl.studies.identifiability import align, measured_noise, replicate_folder

        n = len(self.trials)
        dense, levels, ref_sizes = [], [], []
        for i, t in enumerate(self.trials):
            sim = Simulator(self.bowler, "angle", performance=t.folder,
                            **{**self.simulator_options, "output_dt": 1.0 / 1500.0, "after_release_s": 0.05})
            dense.append(sim.run(**self.table.kwargs(x, sim, i), observe="full"))
            levels.append(measured_noise(t.performance, t.markers))
            rec = t.recording
            ng = int(window(rec.grf_time, t_ends[i])[0].sum())
            na = int(window(rec.angle_time, t_ends[i])[0].sum())
            ref_sizes.append([ng, ng, 2, na, 2])
        out, failed = [], 0
        with tempfile.TemporaryDirectory(prefix="fastbowl-noise-") as tmp:
            for k in range(replicates):
                folders = []
                try:
                    for i, t in enumerate(self.trials):
                        f = Path(tmp) / f"r{k}_t{i}"
                        replicate_folder(dense[i], self.bowler, t.performance, levels[i], f, [seed, k, i])
                        folders.append(f)
                    rep = Determination(self.bowler, folders, simulator_options=self.simulator_options)
                    xr = np.asarray(x, float).copy()
                    for j, p in enumerate(rep.table):
                        if p.argument == "initial":
                            xr[j] = 0.0
                    es = []
                    for i, t in enumerate(rep.trials):
                        r = rep.sims[i].run(**rep.table.kwargs(xr, rep.sims[i], i), observe="summary")
                        if r.summary.get("status") != "ok":
                            raise ValueError("replicate run failed")
                        te = window_end(r.time, r.release_time, t.recording.contact_time)
                        e = residuals(r, t.recording, "determination", t_end=te)
                        ng = int(window(t.recording.grf_time, te)[0].sum())
                        na = int(window(t.recording.angle_time, te)[0].sum())
                        es.append(align(e, [ng, ng, 2, na, 2], ref_sizes[i]))
                    out.append(np.concatenate(es) / math.sqrt(n))
                except (InputError, FloatingPointError, ValueError, ZeroDivisionError):
                    failed += 1
        return {"residuals": out, "failed_replicates": failed, "seed": int(seed),
                "measured_noise": [{"trial": i + 1, "markers_mm": 1e3 * lv["markers_m"],
                                    "force_N": lv["force_N"]} for i, lv in enumerate(levels)]}


class Evaluation:
    """Section 7.5: an evaluation trial simulated with the determined common parameters, its own
    initial conditions (COM velocity, trunk angular velocity) and release angle free.

    ``table``, ``x``: a Determination's table and the determined values (only the common ones
    are used). Calling it with the 4 free values returns (score, {"P4": score})."""

    def __init__(self, bowler, folder, table: ParameterTable, x, *, number: int = 4,
                 simulator_options=None):
        b = _load(bowler)
        self.trial = Trial(folder)
        self.free = ParameterTable(trial_parameters(self.trial, 0, number))
        self.sim = _simulator(b, self.trial.folder, simulator_options)
        self.penalty_table = determination_table()
        kw = table.kwargs(x, self.sim, None)
        self.fixed = {k: v for k, v in kw.items() if k in ("contact", "wobbling", "ball_distance")}

    def start(self) -> np.ndarray:
        return self.free.start(self.sim)

    def score_x(self, x, observe: str = "summary"):
        kw = dict(self.fixed)
        kw.update(self.free.kwargs(x, self.sim, 0))
        return _run_and_score(self.sim, kw, self.trial.recording, self.penalty_table, observe)

    def __call__(self, x):
        try:
            s, _ = self.score_x(x)
        except (InputError, FloatingPointError, ValueError, ZeroDivisionError):
            return math.nan, {}
        v = float(s["score_percent"])
        return (v, {"P4": v}) if math.isfinite(v) else (math.nan, {})

    def report(self, x, trial: int) -> dict:
        return _report(self.score_x(x)[0], trial, self.trial.folder)
