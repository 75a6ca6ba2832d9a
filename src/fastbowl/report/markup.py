"""The report's HTML fragments: value formatting, tables, figures, penalty and parameter tables.

Shared by the page (fastbowl.report.html) and its per-kind sections (fastbowl.report.sections);
it imports neither."""

from __future__ import annotations

import base64
import html
import io
import json

NOT_RECORDED = '<span class="nr">not recorded</span>'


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
