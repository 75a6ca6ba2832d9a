"""Keep numba's on-disk cache honest.

numba invalidates a cached function when ITS source file changes, but not when a function it
calls or inlines from another module changes, nor when a module-level table it froze in (the
orders of fastbowl.model.layout) changes. The compiled core spans several modules, so we find
them ourselves: every module of the package that uses numba's ``cache=True``, and every package
module those import (transitively; e.g. model/layout.py, whose tables are frozen into the
kernels). We hash all of them and clear the compiled modules' cache files when the hash changes,
so a stale kernel never runs.

It also holds ``call(kernel, args)``, the way a compiled function calls a heavy compiled kernel
once compiled: through a symbol resolved when the caller is loaded, instead of numba's linking
of the kernel's LLVM module into the caller (which re-optimises and re-generates the kernel's
code in every caller, at every level above it).
"""

from __future__ import annotations

import ast
import ctypes
import hashlib
import importlib
from pathlib import Path

from llvmlite import binding as _ll
from numba import typeof as _typeof
from numba._dispatcher import compute_fingerprint as _dispatch_key
from numba.core import cgutils as _cgutils
from numba.core import types as _types
from numba.core.extending import intrinsic as _intrinsic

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


# ---- calling a compiled kernel through its own compiled code -----------------------------------

#: the return type of each kernel compiled code calls through ``call`` ("module.name"): what a
#: caller is typed with where the kernel is not compiled in the same process (``defer``);
#: checked against the compiled kernel's wherever it is
RETURNS = {
    "fastbowl.simulate.free.free_system": _types.none,
    "fastbowl.simulate.free.grip_stage": _types.none,
    "fastbowl.simulate.integrator.muscle_torques": _types.none,
    "fastbowl.simulate.integrator.rhs": _types.boolean,
    "fastbowl.simulate.integrator._step": _types.boolean,
    "fastbowl.simulate.integrator.release_g": _types.float64,
    "fastbowl.simulate.integrator._hermite": _types.none,
    "fastbowl.forces.contact.initial_contact": _types.none,
    "fastbowl.forces.contact.contact_update": _types.boolean,
}
_DEFERRED: set[str] = set()


def defer(names) -> None:
    """Compile none of these kernels ("module.name", in RETURNS) in this process: their callers
    are compiled (into numba's cache) against a placeholder address, resolved to the kernel's
    own code when a later process loads them. For a process that compiles and never runs
    (fastbowl.simulate.precompile's children)."""
    _DEFERRED.update(n for n in names if n in RETURNS)


class _Kernel:
    """One compiled kernel and signature as a process symbol: calling it compiles the kernel for
    ``argtypes`` (or loads it from numba's cache) and registers the address of its native
    function under ``symbol``. It is a reload hook of every caller (numba runs a cached
    function's hooks before loading its code, so the symbol resolves): picklable, hashable."""

    def __init__(self, module: str, qualname: str, argtypes: tuple):
        self.module = module
        self.qualname = qualname
        self.argtypes = tuple(argtypes)
        key = repr(tuple(str(a) for a in self.argtypes)).encode()
        self.symbol = f"fastbowl.{module}.{qualname}.{hashlib.sha1(key).hexdigest()[:16]}"

    def __eq__(self, other):
        return isinstance(other, _Kernel) and other.symbol == self.symbol

    def __hash__(self):
        return hash(self.symbol)

    def __call__(self):
        name = f"{self.module}.{self.qualname}"
        if name in _DEFERRED:
            # never called here: libc's abort, should it be
            _ll.add_symbol(self.symbol, ctypes.cast(ctypes.CDLL(None).abort, ctypes.c_void_p).value)
            return RETURNS[name]
        disp = getattr(importlib.import_module(self.module), self.qualname)
        disp.compile(self.argtypes)
        cres = disp.overloads[self.argtypes]
        _ll.add_symbol(self.symbol,
                       cres.library.get_pointer_to_function(cres.fndesc.llvm_func_name))
        ret = cres.signature.return_type
        if name in RETURNS and RETURNS[name] != ret:
            raise TypeError(f"jitcache.RETURNS[{name!r}] is {RETURNS[name]}, the kernel returns {ret}")
        return ret


@_intrinsic
def call(typingctx, kernel, args):
    """``call(kernel, (a, b, ...))`` in compiled code: ``kernel(a, b, ...)`` for a numba
    dispatcher ``kernel`` (a global of the caller), through the kernel's own compiled code.

    The kernel is compiled once, in its own module; the caller declares its native function and
    calls it by symbol (numba's calling convention and exception propagation, as for a linked
    call), so the caller's module holds none of the kernel's code. The caller's cache entry
    stays valid in a new process: the symbol is registered again by its reload hook (_Kernel)
    before the cached code is loaded. The cost is one call that LLVM cannot inline."""
    disp = kernel.dispatcher
    argtypes = tuple(_types.unliteral(a) for a in args.types)
    k = _Kernel(disp.py_func.__module__, disp.py_func.__qualname__, argtypes)
    restype = k()
    sig = restype(kernel, args)

    def codegen(context, builder, signature, llargs):
        vals = [context.cast(builder, builder.extract_value(llargs[1], i), t, u)
                for i, (t, u) in enumerate(zip(args.types, argtypes))]
        fnty = context.call_conv.get_function_type(restype, argtypes)
        fn = _cgutils.get_or_insert_function(builder.module, fnty, k.symbol)
        context.active_code_library._reload_init.add(k)
        status, out = context.call_conv.call_function(builder, fn, restype, argtypes, vals)
        with _cgutils.if_unlikely(builder, status.is_error):
            context.call_conv.return_status_propagate(builder, status)
        return out

    return sig, codegen


def entry(disp, args):
    """``disp``'s compiled entry point for the types of ``args`` (compiled, or loaded from the
    cache, if need be). Calling it skips numba's dispatch on the argument types, which types
    every array of a NamedTuple in Python: ~30 us a call for the core's tables (FreeTables,
    SimConfig, Work), against ~13 us for the entry point's unboxing alone. For a caller whose
    every call passes arguments of these types (the entry point does not check them)."""
    try:  # numba's own dispatch key (dtype, layout, ... of each argument), computed in C
        key = (disp, tuple(_dispatch_key(a) for a in args))
    except (TypeError, ValueError):
        key = None
    ep = _ENTRIES.get(key) if key is not None else None
    if ep is None:
        sig = tuple(_typeof(a) for a in args)  # ~0.5 ms for the core's tables
        disp.compile(sig)
        ep = disp.overloads[sig].entry_point
        if key is not None:
            _ENTRIES[key] = ep
    return ep


_ENTRIES: dict = {}  # (dispatcher, argument fingerprints) -> entry point, for this process
