"""A stick-figure animation for the HTML report: the points of one or more runs as JSON, drawn on a
<canvas> by a small inline script (no library, no network), with play/pause and a time slider.

The figure's lines are ``fastbowl.report.figures.STICK`` (the same stick figure as the PNGs).
Real time is slowed 20x, as in the GIF that ``fastbowl simulate --plot`` writes.
"""

from __future__ import annotations

import json

import numpy as np

from fastbowl.report.figures import BOWLING, STICK, _end_index

#: time between animation frames (s of simulated time)
FRAME_DT = 0.002
COLOURS = ("#555555", "#1f77b4", "#d62728", "#2ca02c", "#9467bd")


def animation_data(results, labels) -> dict:
    """JSON-ready frames of each run up to release: positions in mm (integers), times in ms."""
    runs = []
    names = sorted({n for line in STICK for n in line} | {"ball"})
    for k, (r, lab) in enumerate(zip(results, labels)):
        n_end = _end_index(r)
        dt = max(float(r.time[1] - r.time[0]), 1e-9)
        idx = np.arange(0, n_end, max(1, int(round(FRAME_DT / dt))))
        pts = {n: np.rint(1000 * r.points[n][idx]).astype(int).tolist() for n in names if n in r.points}
        runs.append({"label": lab, "colour": COLOURS[k % len(COLOURS)] if len(results) > 1 else "#000000",
                     "t_ms": np.round(1000 * r.time[idx], 1).tolist(), "pts": pts})
    return {"lines": [list(line) for line in STICK], "bowling": [list(line) for line in BOWLING],
            "runs": runs}


def animation_html(anim_id: str, data: dict) -> str:
    """The canvas, its controls and its data; SCRIPT (once per page) animates every such canvas."""
    payload = json.dumps(data, separators=(",", ":")).replace("</", "<\\/")
    legend = ""
    if len(data["runs"]) > 1:
        legend = " ".join(f'<span style="color:{r["colour"]}">&#9632; {_esc(r["label"])}</span>'
                          for r in data["runs"])
    return (
        f'<div class="fb-anim-box"><canvas class="fb-anim fb-figure" data-name="animation {anim_id}" '
        f'data-src="{anim_id}" width="800" height="440"></canvas>'
        f'<div class="fb-anim-ctl"><button type="button">pause</button> '
        f'<input type="range" min="0" value="0" step="1"> <span class="fb-anim-t"></span> {legend}</div>'
        f'<script type="application/json" id="{anim_id}">{payload}</script></div>'
    )


def _esc(s: str) -> str:
    import html

    return html.escape(str(s))


SCRIPT = r"""
(function () {
  "use strict";
  function setup(cv) {
    var d = JSON.parse(document.getElementById(cv.getAttribute("data-src")).textContent);
    var box = cv.parentNode, btn = box.querySelector("button"), slider = box.querySelector("input");
    var label = box.querySelector(".fb-anim-t"), ctx = cv.getContext("2d");
    var bowling = {};
    d.bowling.forEach(function (l) { bowling[l.join(",")] = true; });
    var n = 0, xmin = Infinity, xmax = -Infinity, ymin = 0, ymax = -Infinity;
    d.runs.forEach(function (r) {
      n = Math.max(n, r.t_ms.length);
      Object.keys(r.pts).forEach(function (k) {
        r.pts[k].forEach(function (p) {
          xmin = Math.min(xmin, p[0]); xmax = Math.max(xmax, p[0]);
          ymin = Math.min(ymin, p[1]); ymax = Math.max(ymax, p[1]);
        });
      });
    });
    var pad = 24, s = Math.min((cv.width - 2 * pad) / (xmax - xmin), (cv.height - 2 * pad) / (ymax - ymin));
    function X(x) { return pad + (x - xmin) * s; }
    function Y(y) { return cv.height - pad - (y - ymin) * s; }
    slider.max = String(n - 1);
    var frame = 0, playing = true, last = 0;
    function draw(i) {
      ctx.fillStyle = "#ffffff"; ctx.fillRect(0, 0, cv.width, cv.height);
      ctx.strokeStyle = "#999999"; ctx.lineWidth = 1;
      ctx.beginPath(); ctx.moveTo(0, Y(0)); ctx.lineTo(cv.width, Y(0)); ctx.stroke();
      var t = null;
      d.runs.forEach(function (r) {
        var j = Math.min(i, r.t_ms.length - 1);
        if (t === null) { t = r.t_ms[j]; }
        d.lines.forEach(function (line) {
          ctx.strokeStyle = (d.runs.length === 1 && bowling[line.join(",")]) ? "#d62728" : r.colour;
          ctx.lineWidth = 3; ctx.lineCap = "round"; ctx.lineJoin = "round";
          ctx.beginPath();
          line.forEach(function (name, k) {
            var p = r.pts[name][j];
            if (k === 0) { ctx.moveTo(X(p[0]), Y(p[1])); } else { ctx.lineTo(X(p[0]), Y(p[1])); }
          });
          ctx.stroke();
        });
        var b = r.pts.ball[j];
        ctx.fillStyle = "#ff7f0e"; ctx.beginPath(); ctx.arc(X(b[0]), Y(b[1]), 5, 0, 2 * Math.PI); ctx.fill();
      });
      label.textContent = "t = " + t.toFixed(0) + " ms";
      slider.value = String(i);
    }
    function tick(now) {
      if (playing && now - last > 40) {   // 25 frames/s of 2 ms: real time slowed 20x
        last = now; frame = (frame + 1) % n; draw(frame);
      }
      window.requestAnimationFrame(tick);
    }
    btn.addEventListener("click", function () {
      playing = !playing; btn.textContent = playing ? "pause" : "play";
    });
    slider.addEventListener("input", function () {
      playing = false; btn.textContent = "play"; frame = parseInt(slider.value, 10); draw(frame);
    });
    draw(0);
    window.requestAnimationFrame(tick);
  }
  Array.prototype.forEach.call(document.querySelectorAll("canvas.fb-anim"), setup);
})();
"""
