"""One self-contained HTML report of one or more fastbowl output folders.

Everything is inside the file: figures are PNGs in ``data:`` URLs, the stick-figure animation is
a <canvas> drawn by an inline script from inline JSON, the style sheet is inline, and no font,
script, style or image is fetched. The page is built in memory from folders read and checked by
``fastbowl.report.folders`` and written all-or-nothing.
"""

from __future__ import annotations

import datetime as _dt
import os
from pathlib import Path

from fastbowl import __version__
from fastbowl.io import atomic_write_text
from fastbowl.report import thesis
from fastbowl.report.folders import KIND_FILES, OutputFolder, read_folder, sha256
# the HTML fragments (fastbowl.report.markup), re-exported for callers of this module
from fastbowl.report.markup import (NOT_RECORDED, beside, draw, esc, fmt,  # noqa: F401
                                    parameters_html, penalties_html, png_figure, printed, table)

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
    from fastbowl.report import sections  # the per-kind sections (figures: matplotlib) on use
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
