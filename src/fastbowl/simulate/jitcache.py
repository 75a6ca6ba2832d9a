"""Keep numba's on-disk cache honest.

numba invalidates a cached function when ITS source file changes, but not when a function it
calls or inlines from another module changes, nor when a module-level table it froze in (the
orders of fastbowl.model.layout) changes. The compiled core spans several modules, so we find
them ourselves: every module of the package that uses numba's ``cache=True``, and every package
module those import (transitively; e.g. model/layout.py, whose tables are frozen into the
kernels). We hash all of them and clear the compiled modules' cache files when the hash changes,
so a stale kernel never runs.
"""

from __future__ import annotations

import ast
import hashlib
from pathlib import Path

_PKG = Path(__file__).resolve().parent.parent  # src/fastbowl


def _module_path(name: str) -> Path | None:
    """The source file of package module ``fastbowl.a.b`` (None if not a module of the package)."""
    parts = name.split(".")
    if parts[0] != "fastbowl":
        return None
    base = _PKG.joinpath(*parts[1:])
    for p in (base.with_suffix(".py"), base / "__init__.py"):
        if p.is_file():
            return p
    return None


def _tree(path: Path, data: bytes | None = None) -> ast.AST | None:
    try:
        return ast.parse(path.read_bytes() if data is None else data, filename=str(path))
    except (SyntaxError, ValueError):
        return None


def _caches(path: Path) -> bool:
    """Whether the module calls something with ``cache=True`` (numba's njit/jit decorators)."""
    data = path.read_bytes()
    if b"cache" not in data:  # most modules: no parse needed
        return False
    tree = _tree(path, data)
    return tree is not None and any(
        isinstance(node, ast.Call) and any(
            k.arg == "cache" and isinstance(k.value, ast.Constant) and k.value.value is True
            for k in node.keywords)
        for node in ast.walk(tree))


def _imports(path: Path) -> set[Path]:
    """Package modules imported by the file at ``path`` (anywhere in it, lazy imports included)."""
    tree = _tree(path)
    if tree is None:
        return set()
    out: set[Path] = set()
    for node in ast.walk(tree):
        names: list[str] = []
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names = [node.module] + [f"{node.module}.{a.name}" for a in node.names]
        for n in names:
            p = _module_path(n)
            if p is not None:
                out.add(p)
    return out


def compiled_modules() -> list[Path]:
    """The package's modules that cache compiled functions (``cache=True`` in their source)."""
    return sorted(p for p in _PKG.rglob("*.py") if _caches(p))


def _sources(compiled: list[Path]) -> list[Path]:
    """The compiled modules and every package module they import, transitively."""
    seen = set(compiled)
    todo = list(compiled)
    while todo:
        for p in _imports(todo.pop()):
            if p not in seen:
                seen.add(p)
                todo.append(p)
    return sorted(seen)


def _fingerprint(files: list[Path]) -> str:
    """Cheap change detector: every package module's path, size and modification time."""
    h = hashlib.sha256()
    for p in files:
        st = p.stat()
        h.update(f"{p.relative_to(_PKG)} {st.st_size} {st.st_mtime_ns}\n".encode())
    return h.hexdigest()


def ensure_fresh() -> None:
    """Clear the compiled modules' numba caches if any source they depend on changed. The stamp
    holds the content hash of those sources and a fingerprint (sizes, times) of all modules:
    while no module changed, the check is a few stat calls."""
    stamp = _PKG / "simulate" / "__pycache__" / "fastbowl-kernel.stamp"
    try:
        files = sorted(_PKG.rglob("*.py"))
        quick = _fingerprint(files)
        old = stamp.read_text().split() if stamp.exists() else []
        if len(old) == 2 and old[1] == quick:
            return
        compiled = [p for p in files if _caches(p)]
        srcs = _sources(compiled)
        h = hashlib.sha256()
        for p in srcs:
            h.update(str(p.relative_to(_PKG)).encode())
            h.update(p.read_bytes())
        digest = h.hexdigest()
        if not old or old[0] != digest:
            for p in compiled:
                cache = p.parent / "__pycache__"
                for f in list(cache.glob(f"{p.stem}.*.nbi")) + list(cache.glob(f"{p.stem}.*.nbc")):
                    f.unlink(missing_ok=True)
        stamp.parent.mkdir(parents=True, exist_ok=True)
        stamp.write_text(f"{digest} {quick}\n")
    except OSError:  # read-only install: numba falls back to its own rules
        pass
