"""A study's parameter table: names, units, bounds, and where each value goes in a run.

A study (determination, matching, an optimisation) is a parameter table plus a score function
on a prepared ``Simulator``. Each ``Parameter`` names one entry of one of the Simulator.run
arrays (fastbowl.simulate.simulator: ``activations`` (13, 7), ``initial`` (N_IC,) offsets,
``trunk_shift`` (NF, 2), ``contact`` (6, 5), ``wobbling`` (10, 2), ``strength`` (13,),
``passive`` (N_PASSIVE,), and the scalars ``ball_distance`` and ``release``); ``kwargs`` turns a
vector of values into the run's keyword arguments, starting from the simulator's own (the
bowler's) arrays so the entries a table leaves out keep the bowler's values.

Values are in SI units (rad, s, m, N/m ...); ``unit`` is what a person reads in a table.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fastbowl.errors import InputError

#: run arguments whose entries are offsets from the bowler's values (0 = the bowler's), the
#: others are absolute values
OFFSET_ARGUMENTS = ("initial", "trunk_shift")
ARRAY_ARGUMENTS = ("activations", "initial", "trunk_shift", "contact", "wobbling", "strength",
                   "passive")
SCALAR_ARGUMENTS = ("ball_distance", "release")


@dataclass(frozen=True)
class Parameter:
    """One varied value: ``argument`` is a Simulator.run argument, ``index`` its entry (a tuple
    for 2-D arrays, () for a scalar); ``trial`` the trial it belongs to in a multi-trial study
    (None: common to all); ``low``/``high`` its bounds in SI units; ``start`` its first guess
    (None: the bowler's value); ``source`` where the bounds come from (thesis section)."""

    name: str
    unit: str
    low: float
    high: float
    argument: str
    index: tuple = ()
    trial: int | None = None
    start: float | None = None
    source: str = ""
    shared: tuple = ()   # further entries of the same argument that take the same value

    @property
    def indices(self) -> tuple:
        return (self.index,) + tuple(self.shared)

    def __post_init__(self):
        if self.argument not in ARRAY_ARGUMENTS + SCALAR_ARGUMENTS:
            raise InputError(None, f"parameters.{self.name}.argument",
                             f"unknown run argument {self.argument!r}")
        if not (np.isfinite(self.low) and np.isfinite(self.high) and self.low < self.high):
            raise InputError(None, f"parameters.{self.name}",
                             f"bounds must be finite with low < high, got [{self.low}, {self.high}]")


class ParameterTable:
    """An ordered list of parameters; ``x`` vectors follow its order."""

    def __init__(self, parameters):
        self.parameters = tuple(parameters)
        names = [p.name for p in self.parameters]
        dup = {n for n in names if names.count(n) > 1}
        if dup:
            raise InputError(None, "parameters", f"duplicate names: {', '.join(sorted(dup))}")

    def __len__(self):
        return len(self.parameters)

    def __iter__(self):
        return iter(self.parameters)

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(p.name for p in self.parameters)

    @property
    def bounds(self) -> np.ndarray:
        """(n, 2) [low, high] in SI units (what ``fastbowl.optimise.minimize`` takes)."""
        return np.array([(p.low, p.high) for p in self.parameters], dtype=float)

    def for_trial(self, trial: int | None) -> list[int]:
        """Indices of the parameters that act on ``trial``: the common ones and its own."""
        return [i for i, p in enumerate(self.parameters) if p.trial is None or p.trial == trial]

    def base_values(self, sim) -> np.ndarray:
        """The bowler's value of each parameter on a prepared simulator (offsets: 0)."""
        base = base_arguments(sim)
        out = np.zeros(len(self))
        for i, p in enumerate(self.parameters):
            if p.argument in OFFSET_ARGUMENTS:
                out[i] = 0.0
            elif p.argument in SCALAR_ARGUMENTS:
                out[i] = base[p.argument]
            else:
                out[i] = base[p.argument][p.index]
        return out

    def start(self, sim) -> np.ndarray:
        """First guess: each parameter's ``start``, else the bowler's value, clipped to its
        bounds."""
        x = self.base_values(sim)
        for i, p in enumerate(self.parameters):
            if p.start is not None:
                x[i] = p.start
        b = self.bounds
        return np.clip(x, b[:, 0], b[:, 1])

    def kwargs(self, x, sim, trial: int | None = None) -> dict:
        """Simulator.run keyword arguments for the values ``x`` (this table's order) on ``sim``
        (for ``trial``: the common parameters and that trial's)."""
        x = np.asarray(x, dtype=float)
        if x.shape != (len(self),):
            raise InputError(None, "x", f"must have {len(self)} values, got shape {x.shape}")
        base = base_arguments(sim)
        out: dict = {}
        for i in self.for_trial(trial):
            p = self.parameters[i]
            if p.argument in SCALAR_ARGUMENTS:
                out[p.argument] = float(x[i])
                continue
            if p.argument not in out:
                out[p.argument] = base[p.argument].copy()
            for idx in p.indices:
                out[p.argument][idx] = x[i]
        return out

    def as_dict(self, x) -> dict[str, float]:
        return {p.name: float(v) for p, v in zip(self.parameters, np.asarray(x, dtype=float))}

    def bounds_dict(self) -> dict[str, list[float]]:
        return {p.name: [p.low, p.high] for p in self.parameters}


def base_arguments(sim) -> dict:
    """The bowler's values of every Simulator.run argument on a prepared simulator (offset
    arguments: zeros)."""
    from fastbowl.simulate.simulator import N_FUNCS, N_IC

    b = sim._base
    return {
        "activations": b["act"].copy(),
        "initial": np.zeros(N_IC),
        "trunk_shift": np.zeros((N_FUNCS, 2)),
        "contact": b["contact"].copy(),
        "wobbling": np.stack([b["spring_k"], b["spring_c"]], axis=1),
        "strength": np.ones(b["act"].shape[0]),
        "passive": b["pas"].copy(),
        "ball_distance": sim._lj + b["ball_q0"],
        "release": float(b["release_par"][0]),
    }
