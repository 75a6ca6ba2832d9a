"""The body as a table: coordinates, absolute angles, points, masses and forces (thesis chapter 4)."""

from fastbowl.model.build import Model, build_model

__all__ = ["Model", "build_model"]
