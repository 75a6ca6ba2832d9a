"""The checks every input file goes through: TOML, JSON and CSV read (encoding, syntax,
finiteness, columns, rows), tables, keys, numbers, lists and option names. Each raises :class:`~fastbowl.errors.InputError` naming the file, the key (dotted path
from the top of the file) and the reason; the first problem found is reported.

``where`` is always the dotted path of the table the key is in ("" at the top level).
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path
from typing import Any

from fastbowl.errors import InputError

#: keys any table may hold for the reader (provenance); never listed as expected names
DOC_KEYS = frozenset({"source", "stand_in", "reasoning", "notes"})


def _at(where: str | None, key: str) -> str:
    return f"{where}.{key}" if where else key


def load_toml(path: str | Path) -> dict:
    """The parsed TOML file at ``path``."""
    p = Path(path)
    try:
        with open(p, "rb") as fh:
            return tomllib.load(fh)
    except FileNotFoundError:
        raise InputError(str(p), None, "file not found") from None
    except IsADirectoryError:
        raise InputError(str(p), None, "is a folder, not a TOML file") from None
    except OSError as exc:
        raise InputError(str(p), None, f"cannot read: {exc.strerror}") from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError(str(p), None, f"not valid TOML: {exc}") from None
    except UnicodeDecodeError:
        read_text(p)   # raises, naming the line of the first undecodable byte
        raise


def table(parent: Any, key: str, src: str | None, where: str = "") -> dict:
    """``parent[key]``, which must be a table."""
    if not isinstance(parent, dict) or key not in parent:
        raise InputError(src, _at(where, key), "missing table")
    t = parent[key]
    if not isinstance(t, dict):
        raise InputError(src, _at(where, key), "must be a table")
    return t


def unknown_keys(tab: dict, allowed, src: str | None, where: str, kind: str = "key") -> None:
    """Every key of ``tab`` is in ``allowed`` (or a documentation key, DOC_KEYS)."""
    for k in tab:
        if k not in allowed and k not in DOC_KEYS:
            names = ", ".join(sorted(a for a in allowed if a not in DOC_KEYS))
            raise InputError(src, _at(where, k), f"unknown {kind} (expected one of: {names})")


def named_tables(tab: dict, names, src: str | None, where: str, required: bool = True,
                 kind: str = "name") -> None:
    """``tab``'s keys are among ``names`` (tables); with ``required`` every name is present."""
    unknown_keys(tab, names, src, where, kind)
    if required:
        for n in names:
            if n not in tab:
                raise InputError(src, _at(where, n), "missing table")


def number(tab: dict, key: str, src: str | None, where: str, *, positive: bool = False,
           nonneg: bool = False, required: bool = True) -> float | None:
    """``tab[key]`` as a finite float (None if absent and not ``required``)."""
    if key not in tab:
        if required:
            raise InputError(src, _at(where, key), "missing")
        return None
    v = tab[key]
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise InputError(src, _at(where, key), f"must be a number, got {v!r}")
    v = float(v)
    if not math.isfinite(v):
        raise InputError(src, _at(where, key), f"must be finite, got {v}")
    if positive and v <= 0:
        raise InputError(src, _at(where, key), f"must be positive, got {v}")
    if nonneg and v < 0:
        raise InputError(src, _at(where, key), f"must not be negative, got {v}")
    return v


def vector(tab: dict, key: str, n: int | None, src: str | None, where: str) -> list[float]:
    """``tab[key]`` as a list of ``n`` finite floats (``n`` None: any non-empty length)."""
    v = tab.get(key)
    if not isinstance(v, list) or (len(v) != n if n is not None else not v):
        what = f"a list of {n} numbers" if n is not None else "a non-empty list of numbers"
        raise InputError(src, _at(where, key), f"must be {what}")
    for i, x in enumerate(v):
        if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(float(x)):
            raise InputError(src, f"{_at(where, key)}[{i}]", f"must be a finite number, got {x!r}")
    return [float(x) for x in v]


def choice(tab: dict, key: str, options: tuple[str, ...], src: str | None, where: str,
           default: str | None = None) -> str:
    """``tab[key]``, one of ``options`` (``default`` if absent; absent without one: missing)."""
    if key not in tab:
        if default is None:
            raise InputError(src, _at(where, key), "missing")
        return default
    v = tab[key]
    if v not in options:
        raise InputError(src, _at(where, key),
                         "must be " + " or ".join(f'"{o}"' for o in options) + f", got {v!r}")
    return v


# ---- text files: encoding, JSON, CSV tables -----------------------------------------------------

def read_text(path: str | Path) -> str:
    """The text of the file at ``path``, which must be UTF-8 (InputError naming the line of the
    first undecodable byte; a NUL byte marks a binary file)."""
    p = Path(path)
    try:
        raw = p.read_bytes()
    except FileNotFoundError:
        raise InputError(str(p), None, "file not found") from None
    except IsADirectoryError:
        raise InputError(str(p), None, "is a folder, not a file") from None
    except OSError as exc:
        raise InputError(str(p), None, f"cannot read: {exc.strerror}") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw.count(b"\n", 0, exc.start) + 1
        raise InputError(str(p), f"line {line}",
                         f"not UTF-8 text (byte 0x{raw[exc.start]:02x} at offset {exc.start})") from None
    if "\x00" in text:
        line = text.count("\n", 0, text.index("\x00")) + 1
        raise InputError(str(p), f"line {line}", "a NUL byte: a binary file, not text")
    return text


def _reject_constant(name: str):
    raise ValueError(f"non-finite number {name} (JSON has none)")


def load_json(path: str | Path, *, kind: str = "JSON") -> Any:
    """The parsed JSON file at ``path``: UTF-8, valid syntax, no NaN/Infinity (nor a number too
    large for a float), a JSON object at the top. InputError names the line and column."""
    import json

    text = read_text(path)

    def finite_float(s: str) -> float:
        v = float(s)
        if not math.isfinite(v):
            raise ValueError(f"number {s} out of range")
        return v

    try:
        data = json.loads(text, parse_constant=_reject_constant, parse_float=finite_float)
    except json.JSONDecodeError as exc:
        raise InputError(str(path), f"line {exc.lineno} column {exc.colno}",
                         f"not valid {kind}: {exc.msg}"
                         + (" (the file ends early: truncated?)" if exc.pos >= len(text.rstrip()) else "")) from None
    except ValueError as exc:
        raise InputError(str(path), None, f"not valid {kind}: {exc}") from None
    if not isinstance(data, dict):
        raise InputError(str(path), None, f"not a {kind} object (got {type(data).__name__})")
    return data


def read_csv(path: str | Path, *, required=(), increasing: str | None = "time",
             min_rows: int = 1) -> dict:
    """A numeric CSV table with a header row: column name -> (n,) float array, in file order.

    Checked: UTF-8 text, a header of distinct non-empty names holding every ``required`` column,
    every row as long as the header, every cell a finite number, at least ``min_rows`` rows, and
    ``increasing`` (a column name, if given and present) strictly increasing. InputError names
    the file, the column and the line.
    """
    import numpy as np

    src = str(path)
    lines = read_text(path).splitlines()
    while lines and not lines[-1].strip():
        lines.pop()
    if not lines:
        raise InputError(src, None, "empty file (no header row)")
    header = [h.strip() for h in lines[0].split(",")]
    for i, h in enumerate(header):
        if not h:
            raise InputError(src, f"line 1 column {i + 1}", "empty column name in the header")
        if h in header[:i]:
            raise InputError(src, h, "column given twice in the header")
    for c in required:
        if c not in header:
            raise InputError(src, c, f"missing column (the header has: {', '.join(header)})")
    rows = []
    for lineno, line in enumerate(lines[1:], start=2):
        cells = line.split(",")
        if len(cells) != len(header):
            raise InputError(src, f"line {lineno}", f"{len(cells)} values for {len(header)} "
                             "columns (a truncated or damaged row?)")
        row = []
        for h, c in zip(header, cells):
            try:
                v = float(c)
            except ValueError:
                raise InputError(src, f"{h}, line {lineno}", f"not a number: {c.strip()!r}") from None
            if not math.isfinite(v):
                raise InputError(src, f"{h}, line {lineno}", f"must be finite, got {c.strip()}")
            row.append(v)
        rows.append(row)
    if len(rows) < min_rows:
        raise InputError(src, None, f"{len(rows)} data rows; needs at least {min_rows}")
    data = np.array(rows, dtype=float).reshape(len(rows), len(header))
    if increasing is not None and increasing in header:
        col = data[:, header.index(increasing)]
        bad = np.flatnonzero(np.diff(col) <= 0)
        if bad.size:
            raise InputError(src, f"{increasing}, line {int(bad[0]) + 3}",
                             f"must be strictly increasing ({col[bad[0]]!r} then {col[bad[0] + 1]!r})")
    return {h: data[:, i] for i, h in enumerate(header)}


def number_list(text: str, key: str) -> list[float]:
    """A comma-separated list of numbers (a command-line option's value); ``key`` names the
    option in the error."""
    try:
        return [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise InputError(None, key, f"must be a comma-separated list of numbers, got {text!r}") from None
