"""Where an output came from: the ``provenance`` table of every output JSON.

``summary.json`` (fastbowl simulate), ``performance.json`` (process), ``determine.json``,
``match.json`` and ``study.json`` (optimise and study) carry ``provenance`` = :func:`provenance`:

- ``fastbowl_version``; ``versions``: numpy, scipy, numba, llvmlite (the libraries whose last bits
  move the figures, docs/simulator.md "How far two installs may differ");
- ``command``: the command line (``fastbowl`` and its arguments as given);
- ``inputs``: role -> list of ``{"path", "sha256"}`` for every input file read (a bowler given by
  name is the packaged file; a performance folder is every file in it, sorted by name);
- ``seed`` (None where the command draws nothing at random);
- ``date_utc`` (ISO 8601, seconds) and ``platform`` (system, release, machine, Python, libc,
  CPU model, ``libm_fingerprint``: :func:`libm_fingerprint`).

``fastbowl --version`` prints :func:`version_text`; a Dask cluster is refused unless every worker
has this process's :func:`numeric_identity` (:func:`check_homogeneous`).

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


#: the libm functions the compiled simulator calls (numba lowers math.* to these symbols)
LIBM_FUNCTIONS = ("exp", "log", "sin", "cos", "tan", "atan", "atan2", "pow", "sqrt", "tanh")


def libm_fingerprint(n: int = 4000) -> str | None:
    """A digest of what this process's libm returns for ``n`` awkward arguments of each of
    :data:`LIBM_FUNCTIONS`, called as the compiled simulator calls them (the C symbols, with the
    variant glibc picks for this CPU). Two processes with the same fingerprint and the same
    locked versions give the same figures to the bit; a different one means a different libm or
    libm variant (docs/simulator.md "How far two installs may differ"). None where libm cannot
    be loaded."""
    import ctypes
    import ctypes.util
    import struct

    try:
        lib = ctypes.CDLL(ctypes.util.find_library("m") or "libm.so.6")
    except OSError:
        return None
    h = hashlib.sha256()
    xs = [((i * 0.6180339887498949) % 1.0) * 20.0 - 10.0 + i * 1e-9 for i in range(n)]
    for name in LIBM_FUNCTIONS:
        f = getattr(lib, name)
        two = name in ("atan2", "pow")
        f.restype = ctypes.c_double
        f.argtypes = [ctypes.c_double] * (2 if two else 1)
        for i, x in enumerate(xs):
            if two:
                v = f(abs(x) + 0.5, xs[-1 - i] * 0.3) if name == "pow" else f(x, xs[-1 - i])
            else:
                v = f(abs(x) + 1e-3 if name in ("log", "sqrt") else x)
            h.update(struct.pack("<d", v))
    return h.hexdigest()[:16]


def numeric_identity() -> tuple:
    """What decides a process's figures beyond the inputs: the libm fingerprint and the
    versions of fastbowl and :data:`LIBRARIES`."""
    return (libm_fingerprint(),) + tuple(versions().items())


def check_homogeneous(client, where: str) -> None:
    """Refuse a Dask cluster whose workers would score a point differently from this process
    (another libm or libm variant, or other library versions): an adaptive step flipped by one
    ulp sends the search elsewhere, so the answer would depend on which worker scored which
    candidate. ``FASTBOWL_HETEROGENEOUS_CLUSTER=1`` accepts such a cluster anyway."""
    from fastbowl.errors import InputError

    if os.environ.get("FASTBOWL_HETEROGENEOUS_CLUSTER") == "1":
        return
    here = _named(numeric_identity())
    there = {w: _named(v) for w, v in client.run(numeric_identity).items()}
    odd = {w: v for w, v in there.items() if v != here}
    if odd:
        w, ident = next(iter(odd.items()))
        raise InputError(where, "workers", f"{len(odd)} of {len(there)} worker(s) compute differently "
                         f"from this process (e.g. {w}: {ident}; here: {here}): the cluster must be "
                         "homogeneous (same locked versions, same libm; docs/simulator.md \"How far "
                         "two installs may differ\"), or set FASTBOWL_HETEROGENEOUS_CLUSTER=1")


def _named(identity) -> dict:
    """numeric_identity() as {"libm_fingerprint": ..., "fastbowl": ..., "numpy": ...}."""
    return {"libm_fingerprint": identity[0], **{k: v for k, v in identity[1:]}}


def platform_info() -> dict[str, str | None]:
    return {"system": _platform.system(), "release": _platform.release(),
            "machine": _platform.machine(), "python": _platform.python_version(),
            "libc": " ".join(_platform.libc_ver()).strip() or None, "cpu": _cpu_model(),
            "libm_fingerprint": libm_fingerprint()}


def _files(item) -> list[Path]:
    """An input as files: a file itself, a folder as every file in it (recursively, sorted), a
    built-in bowler name as its packaged TOML file."""
    p = Path(item)
    if p.is_dir():
        return sorted(f for f in p.rglob("*") if f.is_file())
    if p.is_file():
        return [p]
    from fastbowl.bowlers import builtin_path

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
