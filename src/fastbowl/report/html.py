"""One self-contained HTML report of one or more fastbowl output folders.

Everything is inside the file: figures are PNGs in ``data:`` URLs, the stick-figure animation is
a <canvas> drawn by an inline script from inline JSON, the style sheet is inline, and no font,
script, style or image is fetched. The page is built in memory from folders read and checked by
``fastbowl.report.folders`` and written all-or-nothing.
"""

from __future__ import annotations

import base64
import datetime as _dt
import html
import io
import json
import os
from pathlib import Path

from fastbowl import __version__
from fastbowl.io import atomic_write_text
from fastbowl.report import thesis
from fastbowl.report.folders import KIND_FILES, OutputFolder, read_folder, sha256

NOT_RECORDED = '<span class="nr">not recorded</span>'

CSS = """
body { font-family: sans-serif; margin: 1.5em auto; max-width: 1180px; color: #222; line-height: 1.35; }
h1 { font-size: 1.6em; margin-bottom: 0.2em; } h2 { border-bottom: 2px solid #ccc; margin-top: 2em; }
h3 { margin-top: 1.4em; }
table { border-collapse: collapse; margin: 0.6em 0; font-size: 0.92em; }
th, td { border: 1px solid #ccc; padding: 3px 8px; text-align: left; vertical-align: top; }
th { background: #f2f2f2; } td.num { text-align: right; font-variant-numeric: tabular-nums; }
.thesis { color: #777; font-size: 0.85em; } .thesis::before { content: "thesis "; }
.src { color: #777; font-size: 0.85em; }
.nr { color: #999; font-style: italic; } .bad { color: #b00; font-weight: bold; } .ok { color: #070; }
figure { margin: 1em 0; } figure img { max-width: 100%; border: 1px solid #eee; }
figcaption { font-size: 0.85em; color: #555; }
.fb-anim { border: 1px solid #ddd; max-width: 100%; } .fb-anim-ctl { font-size: 0.85em; }
.fb-anim-ctl input { width: 320px; vertical-align: middle; }
details summary { cursor: pointer; color: #235; }
code { font-size: 0.9em; background: #f6f6f6; padding: 0 3px; }
"""


# ---- small formatting helpers ------------------------------------------------------------------

def esc(s) -> str:
    return html.escape(str(s))


def fmt(v, nd: int = 2) -> str:
    """A value as HTML: None -> 'not recorded', numbers to ``nd`` decimals, vectors in brackets."""
    if v is None:
        return NOT_RECORDED
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return f"{v:.{nd}f}".replace("-", "\u2212")
    if isinstance(v, (list, tuple)):
        if all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v):
            return "(" + ", ".join(fmt(x, nd) for x in v) + ")"
        return esc(json.dumps(v))
    if isinstance(v, dict):
        return esc(json.dumps(v))
    return esc(v)


def printed(v, nd: int | None = None) -> str:
    """A thesis value to the decimals its table prints (``nd``), or as stored."""
    if nd is not None:
        return fmt(v, nd)
    if isinstance(v, float):
        return f"{v:g}".replace("-", "\u2212")
    if isinstance(v, (list, tuple)):
        return "(" + ", ".join(printed(x) for x in v) + ")"
    return fmt(v)


def beside(v, th, nd: int = 2, th_nd: int | None = None) -> str:
    """fastbowl's value with the thesis's beside it (grey), where the thesis prints one."""
    th_nd = nd if th_nd is None else th_nd
    return fmt(v, nd) + (f' <span class="thesis">{printed(th, th_nd)}</span>' if th is not None else "")


def table(headers, rows, numeric_from: int = 1) -> str:
    head = "".join(f"<th>{h}</th>" for h in headers) if any(headers) else ""
    head = f"<tr>{head}</tr>" if head else ""
    body = "".join(
        "<tr>" + "".join(f'<td class="num">{c}</td>' if i >= numeric_from else f"<td>{c}</td>"
                         for i, c in enumerate(r)) + "</tr>" for r in rows)
    return f"<table>{head}{body}</table>"


def png_figure(png: bytes, name: str, caption: str) -> str:
    b64 = base64.b64encode(png).decode("ascii")
    return (f'<figure><img class="fb-figure" data-name="{esc(name)}" alt="{esc(caption)}" '
            f'src="data:image/png;base64,{b64}"><figcaption>{esc(caption)}</figcaption></figure>')


def draw(fn, *args, **kw) -> bytes:
    """Run one of fastbowl.report.figures' functions into memory; returns the PNG bytes."""
    buf = io.BytesIO()
    fn(*args, buf, **kw)
    return buf.getvalue()


def penalties_html(pen, incurred, table_expected: bool = True) -> str:
    """A penalty table (name -> amount, or group -> name -> amount) with the incurred flag;
    tolerant of null. ``table_expected`` False: the folder records only the flag."""
    flag = (f"<p>penalties incurred: {NOT_RECORDED}</p>" if incurred is None else
            f'<p>penalties incurred: <span class="{"bad" if incurred else "ok"}">{fmt(bool(incurred))}</span></p>')
    if pen is None:
        return flag + (f"<p>penalties: {NOT_RECORDED}</p>" if table_expected else "")
    if isinstance(pen, dict) and any(isinstance(v, dict) or v is None for v in pen.values()):
        flat = {}
        for group, sub in pen.items():
            if isinstance(sub, dict):
                flat.update({f"{group}: {k}": v for k, v in sub.items()} if sub else {f"{group}": "none"})
            else:
                flat[str(group)] = sub
        pen = flat
    if isinstance(pen, dict):
        if not pen:
            return flag + "<p>penalties: none</p>"
        rows = []
        for k, v in pen.items():
            nonzero = isinstance(v, (int, float)) and not isinstance(v, bool) and v != 0
            rows.append([esc(k), f'<span class="bad">{fmt(v, 4)}</span>' if nonzero else fmt(v, 4)])
        return flag + table(["penalty (quantity beyond its bound)", "amount"], rows)
    if isinstance(pen, (int, float)) and not isinstance(pen, bool):
        return flag + f"<p>total penalty: {fmt(float(pen), 4)}</p>"
    return flag + f"<p>penalties: {fmt(pen)}</p>"


def parameters_html(params, bounds, title="parameters") -> str:
    """Name, value and bounds, flagging values within 1 % of the range from a bound."""
    if not params:
        return f"<p>{esc(title)}: {NOT_RECORDED}</p>"
    bounds = bounds or {}
    rows, at_bound = [], 0
    for name, v in params.items():
        b = bounds.get(name)
        note = ""
        if (isinstance(b, (list, tuple)) and len(b) == 2 and None not in b
                and isinstance(v, (int, float)) and b[1] > b[0]):
            frac = (v - b[0]) / (b[1] - b[0])
            if frac <= 0.01 or frac >= 0.99:
                note, at_bound = "at a bound", at_bound + 1
            if frac < 0 or frac > 1:
                note = '<span class="bad">outside its bounds</span>'
        rows.append([esc(name), fmt(v, 5), fmt(b[0], 5) if b else NOT_RECORDED,
                     fmt(b[1], 5) if b else NOT_RECORDED, note])
    return (f"<details><summary>{esc(title)}: {len(rows)} values, {at_bound} at a bound (SI units)"
            f"</summary>{table(['name', 'value', 'lower bound', 'upper bound', ''], rows)}</details>")


# ---- provenance ---------------------------------------------------------------------------------

def _first(d: dict, *keys):
    for k in keys:
        if d.get(k) is not None:
            return d[k]
    return None


def _dict_of(v) -> dict:
    return v if isinstance(v, dict) else {}


def provenance_html(f: OutputFolder) -> str:
    """The folder's provenance: its JSON's ``provenance`` table (fastbowl.provenance) where it
    has one, else the older top-level keys; what is absent shows as not recorded."""
    d = dict(f.summary or {})
    d.update({k: v for k, v in f.data.items() if v is not None})
    p = _dict_of(d.get("provenance"))
    d.update({k: v for k, v in p.items() if v is not None and not isinstance(v, dict)})
    cmd = _first(d, "command", "command_line", "argv") if p else _first(d, "command_line", "command", "argv")
    if isinstance(cmd, list):
        cmd = " ".join(str(c) for c in cmd)
    date = _first(d, "date_utc", "date", "created", "created_utc", "timestamp")
    written = _dt.datetime.fromtimestamp((f.path / _kind_file(f)).stat().st_mtime, _dt.timezone.utc)
    versions = _dict_of(p.get("versions"))
    plat = _dict_of(p.get("platform"))
    inputs = _dict_of(p.get("inputs"))
    rows = [
        ["fastbowl version", fmt(_first(d, "fastbowl_version"))],
        ["libraries", esc(", ".join(f"{k} {v}" for k, v in versions.items())) if versions
         else NOT_RECORDED],
        ["platform", esc(", ".join(str(v) for v in plat.values() if v)) if plat else NOT_RECORDED],
        ["bowler", fmt(_first(d, "bowler", "bowler_file"))],
    ]
    if not inputs:
        rows.append(["bowler file sha256", fmt(_first(d, "bowler_sha256"))])
    for role, files in inputs.items():
        for i, e in enumerate(files if isinstance(files, list) else []):
            e = _dict_of(e)
            rows.append([f"input: {esc(role)}" if i == 0 else "",
                         f"<code>{esc(e.get('path'))}</code> sha256 <code>{esc(e.get('sha256'))}</code>"])
    rows += [
        ["command line", f"<code>{esc(cmd)}</code>" if cmd else NOT_RECORDED],
        ["seed", fmt(_first(d, "seed"))],
        ["method", fmt(_first(d, "method"))],
        ["evaluations", fmt(_first(d, "evaluations"))],
    ]
    if f.summary is not None:
        rows.append(["right-hand-side evaluations (simulation)", fmt(f.summary.get("rhs_evaluations"))])
    wall = _first(d, "wall_time_s")
    rows += [["wall time (s)", fmt(wall, 2) if isinstance(wall, (int, float)) else fmt(wall)],
             ["date", fmt(date) if date else
              f"{NOT_RECORDED} ({esc(_kind_file(f))} written {written:%Y-%m-%d %H:%M} UTC)"]]
    if f.bowler_toml is not None:
        rows.append(["bowler.toml written by the command: sha256", f"<code>{sha256(f.bowler_toml)}</code>"])
    return "<h3>Provenance</h3>" + table(["", ""], rows, numeric_from=9)


def _kind_file(f: OutputFolder) -> str:
    return KIND_FILES["study" if f.kind == "question" else f.kind]


# ---- the page ------------------------------------------------------------------------------------

def build_report(folders: list[OutputFolder], argv: list[str] | None = None) -> str:
    """The report's HTML for already-read folders."""
    from fastbowl.report import sections
    from fastbowl.report.anim import SCRIPT

    now = _dt.datetime.now(_dt.timezone.utc)
    parts = [f"<h1>fastbowl report</h1><p>{len(folders)} output folder(s); "
             f"made by fastbowl {esc(__version__)} on {now:%Y-%m-%d %H:%M} UTC"
             + (f"; command <code>{esc(' '.join(argv))}</code>" if argv else "") + ".</p>"]
    parts.append(table(["folder", "kind", "thesis"],
                       [[f'<a href="#f{i}">{esc(f.path)}</a>', esc(f.kind), esc(thesis.CHAPTERS[f.kind])]
                        for i, f in enumerate(folders)], numeric_from=9))
    if len(folders) > 1:
        parts.append(sections.comparison(folders))
    for i, f in enumerate(folders):
        parts.append(f'<section id="f{i}"><h2>{esc(f.label)} &mdash; {esc(f.kind)}</h2>'
                     f'<p>folder <code>{esc(f.path)}</code>; thesis {esc(thesis.CHAPTERS[f.kind])}.</p>')
        parts.append(sections.SECTIONS[f.kind](f, f"anim{i}"))
        parts.append(provenance_html(f) + "</section>")
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">"
            f"<title>fastbowl report</title><style>{CSS}</style></head><body>"
            + "\n".join(parts) + f"<script>{SCRIPT}</script></body></html>\n")


def write_report(paths, out, argv: list[str] | None = None) -> Path:
    """Read and check every folder, build the page, and write it to ``out`` all-or-nothing."""
    from fastbowl.errors import InputError

    if Path(out).is_dir():
        raise InputError(str(out), None, "--out is a folder: give the HTML file to write")
    folders = [read_folder(p) for p in paths]
    text = build_report(folders, argv)
    atomic_write_text(out, text)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(out, 0o666 & ~umask)   # a page to share, not a private temporary file
    return Path(out)
