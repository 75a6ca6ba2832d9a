"""The checks every input file goes through: TOML read, tables, keys, numbers, lists and option
names. Each raises :class:`~fastbowl.errors.InputError` naming the file, the key (dotted path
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


def number_list(text: str, key: str) -> list[float]:
    """A comma-separated list of numbers (a command-line option's value); ``key`` names the
    option in the error."""
    try:
        return [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise InputError(None, key, f"must be a comma-separated list of numbers, got {text!r}") from None
