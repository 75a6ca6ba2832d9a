"""The built-in bowlers: one TOML bowler file each (``felton2014.toml``)."""

from __future__ import annotations

from importlib import resources
from pathlib import Path


def builtin_path(name: str) -> Path:
    """The packaged bowler file of the built-in bowler ``name`` (it may not exist)."""
    return Path(str(resources.files(__name__).joinpath(f"{name}.toml")))
