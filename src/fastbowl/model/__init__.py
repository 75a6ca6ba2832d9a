"""The body as a table: coordinates, absolute angles, points, masses and forces (thesis chapter 4).

``layout`` (the names and orders) imports nothing from the package, so bowler.py can import it;
``Model`` and ``build_model`` are loaded on first use (build.py imports bowler.py).
"""

__all__ = ["Model", "build_model"]


def __getattr__(name):
    if name in __all__:
        from fastbowl.model import build

        return getattr(build, name)
    raise AttributeError(f"module 'fastbowl.model' has no attribute {name!r}")
