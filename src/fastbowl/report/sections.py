"""The report's section for each kind of output folder, and the comparison of several.

Each renders from the documented keys of its folder's JSON (docs/report.md lists them) and is
tolerant of keys that are null or absent: it shows "not recorded" / "not computed" instead.
Keys it does not know are listed at the end of the section, so nothing a folder records is hidden.
"""

from __future__ import annotations

import math

from fastbowl.report import figures, thesis
from fastbowl.report.anim import animation_data, animation_html
from fastbowl.report.folders import KNOWN_PNGS, OutputFolder
from fastbowl.report.markup import (NOT_RECORDED, beside, draw, esc, fmt, parameters_html,
                                    penalties_html, png_figure, printed, table)

NOT_COMPUTED = '<span class="nr">not computed</span>'


def _num(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _dict(v) -> dict:
    """A nested object, or {} for null or a value of the wrong type (shown as not recorded)."""
    return v if isinstance(v, dict) else {}


def _other_keys(data: dict, known) -> str:
    # provenance has its own table (html.provenance_html)
    rest = {k: v for k, v in data.items() if k not in known and k != "provenance"}
    if not rest:
        return ""
    rows = [[esc(k), fmt(v, 4)] for k, v in rest.items()]
    return (f"<details><summary>other keys recorded ({len(rows)})</summary>"
            f"{table(['key', 'value'], rows, numeric_from=9)}</details>")


# ---- simulate ----------------------------------------------------------------------------------

SUMMARY_ROWS = (  # key, quantity, unit, decimals
    ("status", "status", "", 0),
    ("status_reason", "reason", "", 0),
    ("release_time_s", "release time after FFC (contact phase)", "s", 4),
    ("ball_release_speed_mps", "ball release speed", "m/s", 2),
    ("ball_release_velocity_mps", "ball release velocity (horizontal, vertical)", "m/s", 2),
    ("com_velocity_ffc_mps", "COM velocity at FFC", "m/s", 2),
    ("com_velocity_release_mps", "COM velocity at release", "m/s", 2),
    ("impulse_Ns", "front foot impulse FFC to release", "N s", 1),
    ("net_impulse_Ns", "net impulse (ground and gravity)", "N s", 1),
    ("peak_grf_N", "peak front foot GRF (horizontal, vertical)", "N", 0),
    ("foot_bounces", "front foot bounces", "", 0),
    ("total_mass_kg", "body mass", "kg", 2),
    ("integrator", "integrator", "", 0),
    ("steps", "integrator steps (rejected)", "", 0),
)


def summary_table(s: dict) -> str:
    trial_1 = thesis.TRIAL_1 if s.get("bowler") == "felton2014" else {}
    rows = []
    for key, name, unit, nd in SUMMARY_ROWS:
        v = s.get(key)
        if key == "steps" and v is not None:
            cell = f"{fmt(v)} ({fmt(s.get('rejected_steps'))})"
        else:
            cell = fmt(v, nd)
        th = trial_1.get(key)
        rows.append([esc(name), cell, esc(unit),
                     f'{printed(th[0], th[2])} <span class="src">{esc(th[1])}</span>' if th else ""])
    v = s.get("ball_release_velocity_mps")
    if isinstance(v, list) and len(v) == 2 and all(_num(x) for x in v):
        rows.insert(5, ["ball release angle below horizontal",
                        fmt(math.degrees(math.atan2(-v[1], v[0])), 1), "deg", ""])
    head = ["quantity", "fastbowl", "unit",
            "thesis, trial 1 (felton2014)" if trial_1 else "thesis"]
    return table(head, rows, numeric_from=1)


def run_figures(f: OutputFolder) -> str:
    r = f.series
    out = [png_figure(draw(figures.filmstrip, r), "filmstrip",
                      "stick figures from FFC to release (cf. Figures 7.5, 8.5); height in m"),
           png_figure(draw(figures.joint_angles, r), "joint angles",
                      "joint angles in deg against time in ms (cf. Figure 8.7)"),
           png_figure(draw(figures.joint_torques, r), "joint torques",
                      "joint torques in Nm against time in ms (cf. Figure 8.9)"),
           png_figure(draw(figures.ground_reaction, r), "ground reaction",
                      "front foot ground reaction forces in N against time in ms (cf. Figure 8.11)")]
    if "activations.png" in f.pngs:   # a run folder records activations only as this figure
        out.append(png_figure(f.pngs["activations.png"].read_bytes(), "activations",
                              "activation levels against time in ms (cf. Figure 8.8), "
                              "as drawn by fastbowl simulate --plot"))
    return "<h3>Figures</h3>" + "".join(out)


def run_animation(f: OutputFolder, anim_id: str) -> str:
    return ("<h3>Animation</h3><p>Stick figure from FFC to release, real time slowed 20x "
            "(bowling arm red, ball orange); drag the slider to step through it.</p>"
            + animation_html(anim_id, animation_data([f.series], [f.label])))


def simulate_section(f: OutputFolder, anim_id: str) -> str:
    s = f.summary
    return ("<h3>Summary</h3>" + summary_table(s)
            + "<h3>Penalties</h3>" + penalties_html(s.get("penalties"), s.get("penalties_incurred"))
            + run_figures(f) + run_animation(f, anim_id)
            + _other_keys(s, {k for k, *_ in SUMMARY_ROWS} | {
                "penalties", "penalties_incurred", "rejected_steps", "fastbowl_version", "bowler",
                "mode", "rhs_evaluations", "wall_time_s"}))


def _extra_figures(f: OutputFolder, anim_id: str, captions: dict) -> str:
    """The folder's own PNGs (its command's --plot) and, if it holds a run, that run's figures."""
    out = ""
    if f.series is not None:
        out += "<h3>The simulation in this folder</h3>" + summary_table(f.summary) \
            + run_figures(f) + run_animation(f, anim_id)
    pngs = {n: p for n, p in f.pngs.items() if f.series is None or n not in KNOWN_PNGS}
    if pngs:
        out += "<h3>Figures drawn by the command</h3>" + "".join(
            png_figure(p.read_bytes(), n, captions.get(n, KNOWN_PNGS.get(n, n)))
            for n, p in pngs.items())
    return out


# ---- determine (chapter 7) -----------------------------------------------------------------------

def _score_row(obj, th_row):
    obj = obj or {}
    return [beside(obj.get(k), th_row[i] if th_row else None, 1)   # Tables 7.2/7.4 print 1 decimal
            for i, k in enumerate(thesis.DETERMINE_COMPONENTS)]


DET_HEAD = ["trial", "S1 force (%)", "S2 COM velocity (%)", "S3 trunk angle (deg)",
            "S4 ball velocity (%)", "score (%)"]


def determine_section(f: OutputFolder, anim_id: str) -> str:
    d = f.data
    trials = [_dict(t) for t in d.get("trials")] if isinstance(d.get("trials"), list) else []
    th = thesis.TABLE_7_2["rows"]
    rows = []
    for i, t in enumerate(trials):
        t = t or {}
        name = t.get("trial") or f"trial {i + 1}"
        rows.append([esc(name)] + _score_row(t, th.get(f"trial {i + 1}")))
    means = {}
    for k in thesis.DETERMINE_COMPONENTS[:-1]:
        vals = [(t or {}).get(k) for t in trials]
        means[k] = sum(vals) / len(vals) if vals and all(_num(v) for v in vals) else None
    means["score_percent"] = d.get("score_percent")
    rows.append(["<b>combined</b> (components: mean of trials)"] + _score_row(means, th["combined"]))
    out = (f"<h3>Scores (Table 7.2 layout)</h3><p>Thesis values in grey ({thesis.TABLE_7_2['source']}; "
           "the combined score P is the mean of the trials' scores).</p>" + table(DET_HEAD, rows))
    ev = d.get("evaluation")
    out += "<h3>Evaluation trial (Table 7.4 layout)</h3>"
    if not isinstance(ev, dict):
        out += f"<p>evaluation: {NOT_RECORDED} (no --evaluate trial)</p>"
    else:
        out += table(DET_HEAD, [[esc(ev.get("trial") or "evaluation")]
                                + _score_row(ev, thesis.TABLE_7_4["row"])])
    out += "<h3>Penalties</h3>" + penalties_html(None if not trials else
                                                 {(t or {}).get("trial") or f"trial {i + 1}": (t or {}).get("penalties")
                                                  for i, t in enumerate(trials)}, d.get("penalties_incurred"))
    out += "<h3>Determined parameters</h3>" + parameters_html(_dict(d.get("parameters")), _dict(d.get("bounds")))
    out += _extra_figures(f, anim_id, {})
    return out + _other_keys(d, {"score_percent", "trials", "evaluation", "parameters", "bounds",
                                 "penalties_incurred", "evaluations", "seed", "method",
                                 "fastbowl_version", "bowler", "command_line", "wall_time_s",
                                 "bowler_sha256", "date"})


# ---- match (chapter 8) ---------------------------------------------------------------------------

MATCH_ROWS = (("S1_force_percent", "S1 ground reaction force (%)"),
              ("S2_com_percent", "S2 COM velocity at release (%)"),
              ("S3_trunk_deg", "S3 trunk angle (deg)"),
              ("S4_ball_percent", "S4 ball velocity at release (%)"),
              ("S5_time_percent", "S5 contact duration (%)"),
              ("S6_joint_angles_deg", "S6 joint angles (deg)"))


def match_section(f: OutputFolder, anim_id: str) -> str:
    d = f.data
    comp = _dict(d.get("components"))
    th = thesis.TABLE_8_3
    rows = [[esc(name), fmt(comp.get(k), 2) if comp.get(k) is not None else NOT_COMPUTED,
             printed(th["components"][k], 2)] for k, name in MATCH_ROWS]
    rows.append(["<b>score (%)</b>", fmt(d.get("score_percent"), 2), printed(th["score_percent"], 2)])
    out = ("<h3>Score (Table 8.3 layout)</h3>"
           + table(["component", "fastbowl", f"thesis ({th['source']})"], rows))
    jr = _dict(d.get("joint_rms_deg"))
    t4 = thesis.TABLE_8_4
    rows = [[esc(j.replace("_", " ")), fmt(jr.get(j), 2) if jr.get(j) is not None else NOT_COMPUTED,
             printed(v, 2)] for j, v in t4["joint_rms_deg"].items()]
    vals = [jr.get(j) for j in t4["joint_rms_deg"]]
    rms = math.sqrt(sum(v * v for v in vals) / len(vals)) if all(_num(v) for v in vals) else None
    rows.append(["<b>RMS</b>", fmt(rms, 2) if rms is not None else NOT_COMPUTED, printed(t4["rms_deg"], 2)])
    out += ("<h3>Joint-angle RMS differences (Table 8.4 layout)</h3>"
            + table(["joint", "fastbowl (deg)", f"thesis ({t4['source']}, deg)"], rows))
    rel = [["ball release speed", fmt(d.get("ball_release_speed_mps"), 2), "m/s",
            printed(thesis.TRIAL_1["ball_release_speed_mps"][0], 1)],
           ["ball release velocity", fmt(d.get("ball_release_velocity_mps"), 2), "m/s", ""],
           ["landing distance from release", fmt(d.get("landing_distance_m"), 2), "m",
            '<span class="nr">not printed</span>']]
    out += "<h3>Release</h3>" + table(["quantity", "fastbowl", "unit", "thesis"], rel)
    out += "<h3>Penalties</h3>" + penalties_html(d.get("penalties"), d.get("penalties_incurred"))
    out += "<h3>Matched parameters</h3>" + parameters_html(_dict(d.get("parameters")), _dict(d.get("bounds")))
    out += _extra_figures(f, anim_id, {})
    return out + _other_keys(d, {"score_percent", "components", "joint_rms_deg", "penalties",
                                 "penalties_incurred", "ball_release_speed_mps",
                                 "ball_release_velocity_mps", "landing_distance_m", "parameters",
                                 "bounds", "evaluations", "seed", "method", "fastbowl_version",
                                 "bowler", "command_line", "wall_time_s", "bowler_sha256", "date"})


# ---- optimise (chapter 9) -----------------------------------------------------------------------

def _thesis_study(d: dict) -> dict:
    """The thesis's figures for this study: study.json's own ``thesis`` key, else thesis.CHAPTER_9."""
    own = thesis.CHAPTER_9.get(str(d.get("study")), {})
    rec = d.get("thesis") if isinstance(d.get("thesis"), dict) else {}
    return {**own, **{k: v for k, v in rec.items() if v is not None}}


def _converged_cell(d: dict) -> str:
    conv = _dict(d.get("convergence"))
    if not conv:
        return NOT_RECORDED
    return "yes" if conv.get("converged") is True else "<b>NOT converged</b>"


def study_rows(folders) -> list:
    rows = []
    for f in folders:
        d = f.data
        th = _thesis_study(d)
        if d.get("study") == "runup":
            rows.append([esc(d.get("study")),
                         beside(d.get("baseline_ball_speed_mps"), None, 1),
                         beside(d.get("optimised_ball_speed_mps"), None, 1)
                         + f" at {beside(d.get('optimum_com_vx_mps'), th.get('optimum_com_vx_mps'), 2, 1)} m/s",
                         beside(d.get("improvement_percent"), th.get("improvement_percent"), 1),
                         _converged_cell(d), esc(th.get("source", ""))])
        else:
            rows.append([esc(d.get("study")),
                         beside(d.get("baseline_ball_speed_mps"), th.get("baseline_ball_speed_mps"), 2, 1),
                         beside(d.get("optimised_ball_speed_mps"), th.get("optimised_ball_speed_mps"), 2, 1),
                         beside(d.get("improvement_percent"), th.get("improvement_percent"), 1),
                         _converged_cell(d), esc(th.get("source", ""))])
    return rows


STUDY_HEAD = ["study", "baseline ball speed (m/s)", "optimised ball speed (m/s)", "improvement (%)",
              "search converged", "thesis source"]


def technique_html(tech) -> str:
    """Measured technique features of baseline and optimum; tolerant of the two obvious shapes."""
    if not tech:
        return f"<p>technique features: {NOT_RECORDED}</p>"
    if isinstance(tech, dict) and any(k in tech for k in ("baseline", "optimum", "optimised")):
        base = tech.get("baseline") or {}
        opt = tech.get("optimum") or tech.get("optimised") or {}
        names = list(dict.fromkeys(list(base) + list(opt)))
        rows = [[esc(n), fmt(base.get(n), 2), fmt(opt.get(n), 2)] for n in names]
    elif isinstance(tech, dict):
        rows = []
        for n, v in tech.items():
            if isinstance(v, dict):
                rows.append([esc(n), fmt(v.get("baseline"), 2), fmt(v.get("optimum", v.get("optimised")), 2)])
            elif isinstance(v, (list, tuple)) and len(v) == 2:
                rows.append([esc(n), fmt(v[0], 2), fmt(v[1], 2)])
            else:
                rows.append([esc(n), fmt(v, 2), ""])
    else:
        return f"<p>technique features: {fmt(tech)}</p>"
    return table(["feature (units in its name)", "baseline", "optimum"], rows)


def convergence_html(conv) -> str:
    """Whether the study's answer converged (study.json ``convergence``), its restarts and the
    best ball speed against the evaluations spent."""
    conv = _dict(conv)
    if not conv:
        return f"<p>convergence: {NOT_RECORDED} (a study of an earlier version)</p>"
    ok = conv.get("converged") is True
    out = ("<p><b>" + ("converged" if ok else "NOT converged: the answer may still depend on the "
                                              "budget and the seed")
           + "</b>. Criterion: " + esc(conv.get("criterion", "")) + ".</p>")
    rows = [[str(i + 1), fmt(r.get("seed"), 0), fmt(r.get("evaluations"), 0), fmt(r.get("optimum_mps"), 3)]
            for i, r in enumerate(conv.get("restarts") or []) if isinstance(r, dict)]
    if rows:
        out += table(["restart", "seed", "evaluations", "optimum (m/s)"], rows)
    out += (f"<p>best two restarts apart: {fmt(conv.get('spread_mps'), 3)} m/s; the last doubling of "
            f"the budget gained {fmt(conv.get('last_doubling_gain_mps'), 3)} m/s.</p>")
    curve = [c for c in (conv.get("budget_curve") or []) if isinstance(c, (list, tuple)) and len(c) == 2
             and _num(c[0]) and _num(c[1])]
    if curve:
        step = max(1, len(curve) // 10)
        pick = curve[step - 1::step]
        if pick[-1] != curve[-1]:
            pick.append(curve[-1])
        out += table(["evaluations (the restarts' one after another)", "best ball speed (m/s)"],
                     [[fmt(n, 0), fmt(b, 3)] for n, b in pick], numeric_from=0)
    return out


def study_section(f: OutputFolder, anim_id: str) -> str:
    d = f.data
    out = ("<h3>Result (the thesis's chapter 9, thesis values in grey)</h3>"
           + table(STUDY_HEAD, study_rows([f])))
    out += "<h3>Convergence of the search</h3>" + convergence_html(d.get("convergence"))
    out += "<h3>Technique, baseline and optimum</h3>" + technique_html(d.get("technique"))
    speeds = d.get("speeds")
    if d.get("study") == "runup" or speeds:
        th = _thesis_study(d)
        rec = [(s.get("com_vx_mps"), s.get("ball_speed_mps")) for s in (speeds or []) if isinstance(s, dict)]
        pts = [(x, y) for x, y in rec if _num(x) and _num(y)]
        out += "<h3>Ball speed against run-up speed (Figure 9.14)</h3>"
        if rec:
            out += table(["horizontal COM velocity at FFC (m/s)", "ball release speed (m/s)"],
                         [[fmt(x, 2), fmt(y, 2)] for x, y in rec], numeric_from=0)
        if pts:
            opt = d.get("optimum_com_vx_mps")
            out += png_figure(draw(figures.runup_curve, [p[0] for p in pts], [p[1] for p in pts],
                                   optimum=opt if _num(opt) else None,
                                   thesis_optimum=th.get("optimum_com_vx_mps")),
                              "runup curve", "ball release speed (m/s) against horizontal COM velocity "
                              "at FFC (m/s), cf. Figure 9.14")
        if not rec:
            out += f"<p>speeds: {NOT_RECORDED}</p>"
    cv = d.get("constraint_violations")
    out += "<h3>Penalties and constraints (9.2.1)</h3>" + penalties_html(None, d.get("penalties_incurred"),
                                                                       table_expected=False)
    out += ("<p>constraint violations: " + (NOT_RECORDED if cv is None else
            ("none" if not cv else fmt(cv, 3))) + "</p>")
    out += _extra_figures(f, anim_id, {})
    return out + _other_keys(d, {"study", "baseline_ball_speed_mps", "optimised_ball_speed_mps",
                                 "improvement_percent", "penalties_incurred", "constraint_violations",
                                 "evaluations", "seed", "method", "wall_time_s", "thesis", "technique",
                                 "speeds", "optimum_com_vx_mps", "fastbowl_version", "bowler",
                                 "command_line", "bowler_sha256", "date", "convergence"})


QUESTION_FIGURES = {
    "initial_conditions.png": "local sensitivities and the sampled ball speed (section 10.3)",
    "activation_noise.png": "ball speed under activation noise; robust vs nominal optimum",
    "strength.png": "ball speed gain per joint's strength, technique re-optimised",
    "segments.png": "ball speed per 1 % change of segment parameters",
    "com_direction.png": "front knee and ball speed against the COM velocity direction at FFC",
}


def question_section(f: OutputFolder, anim_id: str) -> str:
    """A ``fastbowl study`` folder (the thesis's section-10.3 questions, docs/beyond-the-thesis.md)."""
    d = f.data
    rows = [["question", esc(d.get("question"))], ["answer", esc(d.get("headline") or NOT_RECORDED)],
            ["release rule", esc(d.get("release_rule"))],
            ["landing distance (m)", fmt(d.get("landing_distance_m"), 2)],
            ["runs", fmt(d.get("runs"))], ["samples", fmt(d.get("samples"))],
            ["wall time (s)", fmt(d.get("wall_time_s"), 0)]]
    out = ("<h3>The question (thesis section 10.3; not answered by the thesis)</h3>"
           + table(["", ""], rows))
    inputs = d.get("inputs") or []
    if isinstance(inputs, list) and inputs:
        out += "<h3>Inputs varied</h3>" + table(
            ["input", "unit", "range or distribution"],
            [[esc(i.get("name")), esc(i.get("unit")),
              esc(" ".join(str(v) for v in (i.get("distribution") or i.get("change"),
                                            f"(half-range {i['half_range']:g})"
                                            if isinstance(i.get("half_range"), (int, float)) else None,
                                            i.get("values")) if v is not None))]
             for i in inputs if isinstance(i, dict)])
    out += _extra_figures(f, anim_id, QUESTION_FIGURES)
    return out + _other_keys(d, {"question", "headline", "release_rule", "landing_distance_m",
                                 "runs", "samples", "wall_time_s", "inputs", "fastbowl_version",
                                 "bowler", "bowler_sha256", "command", "seed"})


SECTIONS = {"simulate": simulate_section, "determine": determine_section, "match": match_section,
            "study": study_section, "question": question_section}


# ---- several folders ----------------------------------------------------------------------------

def _headline(f: OutputFolder):
    """(ball release speed m/s, score %, penalties incurred) of any kind of folder."""
    d, s = f.data, f.summary or {}
    speed = _first_num(d.get("optimised_ball_speed_mps"), d.get("ball_release_speed_mps"),
                       s.get("ball_release_speed_mps"))
    score = d.get("score_percent") if f.kind in ("determine", "match") else None
    pen = d.get("penalties_incurred", s.get("penalties_incurred"))
    return speed, score, pen


def _first_num(*vals):
    return next((v for v in vals if _num(v)), None)


def comparison(folders) -> str:
    rows = []
    for f in folders:
        speed, score, pen = _headline(f)
        gain = f.data.get("improvement_percent") if f.kind == "study" else None
        rows.append([esc(f.label), esc(f.kind), "" if f.kind == "determine" else fmt(speed, 2),
                     fmt(score, 2) if f.kind in ("determine", "match") else "",
                     fmt(gain, 1) if f.kind == "study" else "", fmt(pen)])
    out = ("<section id=\"comparison\"><h2>Comparison</h2>"
           + table(["folder", "kind", "ball release speed (m/s)", "score (%)", "improvement (%)",
                    "penalties incurred"], rows, numeric_from=2))
    studies = [f for f in folders if f.kind == "study"]
    if len(studies) > 1:
        out += "<h3>Chapter 9 side by side (thesis values in grey)</h3>" + table(STUDY_HEAD, study_rows(studies))
    runs = [f for f in folders if f.series is not None]
    if len(runs) > 1:
        series, labels = [f.series for f in runs], [f.label for f in runs]
        out += ("<h3>Runs overlaid (first dashed, as the thesis's baseline in Figures 9.1-9.4)</h3>"
                + png_figure(draw(figures.compare_joint_angles, series, labels), "compare joint angles",
                             "joint angles in deg against time in ms, each run to its release")
                + png_figure(draw(figures.compare_ground_reaction, series, labels), "compare grf",
                             "front foot total ground reaction force in N against time in ms")
                + "<p>Stick figures overlaid (cf. Figure 9.5):</p>"
                + animation_html("anim-compare", animation_data(series, labels)))
    return out + "</section>"
