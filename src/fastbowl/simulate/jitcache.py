"""Keep numba's on-disk cache honest.

numba invalidates a cached function when ITS source file changes, but not when a function it
calls or inlines from another module changes; the compiled core spans several modules. We hash
all of them and clear their cache files when the hash changes, so a stale kernel never runs.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

_PKG = Path(__file__).resolve().parent.parent  # src/fastbowl
_MODULES = ("model/layout.py", "simulate/kernel.py", "simulate/integrator.py",
            "muscles")


def _sources() -> list[Path]:
    out: list[Path] = []
    for m in _MODULES:
        p = _PKG / m
        if p.is_dir():
            out += sorted(p.glob("*.py"))
        elif p.exists():
            out.append(p)
    return out


def ensure_fresh() -> None:
    srcs = _sources()
    h = hashlib.sha256()
    for p in srcs:
        h.update(p.name.encode())
        h.update(p.read_bytes())
    digest = h.hexdigest()
    stamp = _PKG / "simulate" / "__pycache__" / "fastbowl-kernel.stamp"
    try:
        if stamp.exists() and stamp.read_text() == digest:
            return
        for p in srcs:
            cache = p.parent / "__pycache__"
            for f in list(cache.glob(f"{p.stem}.*.nbi")) + list(cache.glob(f"{p.stem}.*.nbc")):
                f.unlink(missing_ok=True)
        stamp.parent.mkdir(parents=True, exist_ok=True)
        stamp.write_text(digest)
    except OSError:  # read-only install: numba falls back to its own rules
        pass
