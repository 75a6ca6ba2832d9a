"""The package's import structure: no import circle anywhere in src/fastbowl, and no module
importing one of a higher layer (docs/simulator.md, "Import layers").

Every ``import`` and ``from ... import`` statement of every module counts, the lazy ones inside
functions included (read with ast, nothing imported). An import of a package's submodule
(``from fastbowl.simulate import integrator``) is an edge to that submodule; an import of a
name from a package (``from fastbowl.simulate import simulate``) is an edge to the package's
``__init__``.
"""

from __future__ import annotations

import ast
import fnmatch
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src" / "fastbowl"

#: The layers, lowest first. A module may import modules of its own layer or of a lower one.
#: The first pattern that matches a module's dotted name gives its layer.
LAYERS = (
    ("base", ("fastbowl", "fastbowl.errors", "fastbowl.model.layout", "fastbowl.bowlers")),
    ("formats", ("fastbowl.schema", "fastbowl.io", "fastbowl.provenance")),
    ("laws and engines", ("fastbowl.muscles", "fastbowl.muscles.*", "fastbowl.forces",
                          "fastbowl.forces.*", "fastbowl.optimise", "fastbowl.optimise.*",
                          "fastbowl.performance", "fastbowl.performance.*")),
    ("bowler", ("fastbowl.bowler", "fastbowl.bowlers", "fastbowl.model", "fastbowl.model.*")),
    ("subject", ("fastbowl.subject", "fastbowl.subject.*")),
    ("simulation core", ("fastbowl.simulate.ballistics", "fastbowl.simulate.jitcache", "fastbowl.simulate.kinematics",
                         "fastbowl.simulate.linalg", "fastbowl.simulate.reference",
                         "fastbowl.simulate.free", "fastbowl.simulate.kernel",
                         "fastbowl.simulate.dynamics", "fastbowl.simulate.penalties",
                         "fastbowl.simulate.performance_input", "fastbowl.simulate.output")),
    ("integrator", ("fastbowl.simulate.integrator", "fastbowl.simulate.tableaus")),
    ("observation", ("fastbowl.simulate.observe",)),
    ("simulator", ("fastbowl.simulate.simulator", "fastbowl.simulate.precompile")),
    ("simulate entry points", ("fastbowl.simulate.api", "fastbowl.simulate")),
    ("scoring", ("fastbowl.scoring", "fastbowl.scoring.*")),
    ("report", ("fastbowl.report", "fastbowl.report.*")),
    ("studies", ("fastbowl.studies", "fastbowl.studies.*")),
    ("export", ("fastbowl.export", "fastbowl.export.*")),
    ("command line", ("fastbowl.cli", "fastbowl.cli.*")),
)

#: Packages whose modules import no private (underscore) name from another module.
NO_PRIVATE_IMPORTS = ("fastbowl.simulate",)


def _modules() -> dict[str, Path]:
    mods = {}
    for f in SRC.rglob("*.py"):
        parts = list(f.relative_to(SRC.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        mods[".".join(parts)] = f
    return mods


def _imports(mods: dict[str, Path]):
    """{module: [(imported module, name or None, line)]} over every import statement."""

    def owner(name):
        while name and name not in mods:
            name = name.rpartition(".")[0]
        return name or None

    out = {}
    for m, f in mods.items():
        pkg = m if f.name == "__init__.py" else m.rpartition(".")[0]
        edges = []
        for node in ast.walk(ast.parse(f.read_text(), str(f))):
            if isinstance(node, ast.Import):
                for a in node.names:
                    if a.name.split(".")[0] == "fastbowl":
                        edges.append((owner(a.name), None, node.lineno))
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    up = pkg.split(".")[:len(pkg.split(".")) - node.level + 1]
                    base = ".".join(up + ([base] if base else []))
                if base.split(".")[0] != "fastbowl":
                    continue
                for a in node.names:
                    sub = f"{base}.{a.name}"
                    if sub in mods:
                        edges.append((sub, None, node.lineno))
                    else:
                        edges.append((owner(base), a.name, node.lineno))
        out[m] = [(d, n, ln) for d, n, ln in edges if d is not None and d != m]
    return out


def _layer(module: str) -> int:
    for i, (_, patterns) in enumerate(LAYERS):
        if any(fnmatch.fnmatchcase(module, p) for p in patterns):
            return i
    raise AssertionError(f"{module} is in no layer: add it to LAYERS (and the docs)")


def test_no_import_circle_in_src():
    mods = _modules()
    graph = {m: sorted({d for d, _, _ in e}) for m, e in _imports(mods).items()}
    # Tarjan's strongly connected components: any component of two or more is a circle
    index, low, stack, on, circles = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                circles.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    assert not circles, f"import circles: {circles}"


def test_no_module_imports_a_higher_layer():
    mods = _modules()
    bad = []
    for m, edges in sorted(_imports(mods).items()):
        lm = _layer(m)
        for d, _, line in edges:
            ld = _layer(d)
            if ld > lm:
                bad.append(f"{m} (layer {LAYERS[lm][0]!r}) line {line} imports {d} "
                           f"(layer {LAYERS[ld][0]!r})")
    assert not bad, "\n".join(bad)


def test_no_private_name_imported_across_simulate_modules():
    mods = _modules()
    bad = []
    for m, edges in sorted(_imports(mods).items()):
        if not any(m == p or m.startswith(p + ".") for p in NO_PRIVATE_IMPORTS):
            continue
        for d, name, line in edges:
            if name is not None and name.startswith("_") and not name.startswith("__"):
                bad.append(f"{m} line {line}: {name} from {d}")
    assert not bad, "\n".join(bad)


def test_the_walk_sees_lazy_imports_and_knows_every_module():
    """The checks above would pass vacuously if the walk missed the imports inside functions:
    a known lazy import must be found, and every module must have a layer."""
    mods = _modules()
    edges = _imports(mods)
    assert ("fastbowl.report.sections" in {d for d, _, _ in edges["fastbowl.report.html"]})
    assert len(mods) > 100
    for m in mods:
        _layer(m)


def test_the_simulator_at_its_documented_name():
    from fastbowl.simulate import Simulator, simulate
    from fastbowl.simulate.simulator import Simulator as S

    assert Simulator is S
    assert callable(simulate)
