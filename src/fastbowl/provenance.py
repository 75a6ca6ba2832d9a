"""Where an output came from: the ``provenance`` table of every output JSON.

``summary.json`` (fastbowl simulate), ``performance.json`` (process), ``determine.json``,
``match.json`` and ``study.json`` (optimise and study) carry ``provenance`` = :func:`provenance`:

- ``fastbowl_version``; ``versions``: numpy, scipy, numba, llvmlite (the libraries whose last bits
  move the figures, docs/simulator.md "How far two installs may differ");
- ``command``: the command line (``fastbowl`` and its arguments as given);
- ``inputs``: role -> list of ``{"path", "sha256"}`` for every input file read (a bowler given by
  name is the packaged file; a performance folder is every file in it, sorted by name);
- ``seed`` (None where the command draws nothing at random);
- ``date_utc`` (ISO 8601, seconds) and ``platform`` (machine, system, Python, CPU model).

Two runs of the same command on the same inputs differ only in ``date_utc`` (and ``command``
where the output folder's name differs): :data:`VOLATILE` lists the keys a comparison of two
outputs ignores (:func:`without_volatile`).
"""

from __future__ import annotations

import datetime as _dt
import hashlib
import os
import platform as _platform
import shlex
import sys
from importlib import metadata
from pathlib import Path
from typing import Iterable, Mapping

#: the libraries whose versions every output records (and ``fastbowl --version`` prints)
LIBRARIES = ("numpy", "scipy", "numba", "llvmlite")

#: provenance keys that change from one run of the same command to the next
VOLATILE = ("date_utc", "command")


def versions() -> dict[str, str | None]:
    """Installed versions of fastbowl and of :data:`LIBRARIES` (None where one is missing)."""
    from fastbowl import __version__

    out: dict[str, str | None] = {"fastbowl": __version__}
    for lib in LIBRARIES:
        try:
            out[lib] = metadata.version(lib)
        except metadata.PackageNotFoundError:
            out[lib] = None
    return out


def version_text() -> str:
    """``fastbowl --version``: one line, fastbowl then each library."""
    v = versions()
    return " ".join(f"{k} {v[k] or 'missing'}" for k in v)


def sha256(path: str | os.PathLike) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _cpu_model() -> str | None:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return _platform.processor() or None


def platform_info() -> dict[str, str | None]:
    return {"system": _platform.system(), "release": _platform.release(),
            "machine": _platform.machine(), "python": _platform.python_version(),
            "libc": " ".join(_platform.libc_ver()).strip() or None, "cpu": _cpu_model()}


def _files(item) -> list[Path]:
    """An input as files: a file itself, a folder as every file in it (recursively, sorted), a
    built-in bowler name as its packaged TOML file."""
    p = Path(item)
    if p.is_dir():
        return sorted(f for f in p.rglob("*") if f.is_file())
    if p.is_file():
        return [p]
    from fastbowl.bowler import builtin_path

    b = builtin_path(str(item))
    return [b] if b.is_file() else []


def inputs(roles: Mapping[str, object]) -> dict[str, list[dict[str, str]]]:
    """role -> ``[{"path", "sha256"}]``; a role's value is a path, a name, or a list of them
    (None and empty roles are left out)."""
    out: dict[str, list[dict[str, str]]] = {}
    for role, items in roles.items():
        if items is None:
            continue
        if isinstance(items, (str, os.PathLike)):
            items = [items]
        files = [f for it in items for f in _files(it)]
        if files:
            out[role] = [{"path": str(f), "sha256": sha256(f)} for f in files]
    return out


def command_line(argv: Iterable[str] | None = None) -> str:
    argv = list(sys.argv[1:] if argv is None else argv)
    return shlex.join(["fastbowl"] + argv)


def provenance(roles: Mapping[str, object], seed=None, argv: Iterable[str] | None = None) -> dict:
    """The ``provenance`` table of an output: see the module docstring. ``roles``: the input
    files by role (e.g. ``{"bowler": args.bowler, "performance": args.trials}``)."""
    v = versions()
    return {
        "fastbowl_version": v.pop("fastbowl"),
        "command": command_line(argv),
        "inputs": inputs(roles),
        "seed": seed,
        "date_utc": _dt.datetime.now(_dt.timezone.utc).replace(microsecond=0).isoformat(),
        "platform": platform_info(),
        "versions": v,
    }


def without_volatile(doc):
    """``doc`` (an output JSON, parsed) with provenance's :data:`VOLATILE` keys removed, for
    comparing two runs."""
    if isinstance(doc, dict):
        out = {k: without_volatile(v) for k, v in doc.items()}
        if isinstance(out.get("provenance"), dict):
            out["provenance"] = {k: v for k, v in out["provenance"].items() if k not in VOLATILE}
        return out
    if isinstance(doc, list):
        return [without_volatile(v) for v in doc]
    return doc
