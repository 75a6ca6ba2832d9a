"""The chapter-9 release rule for a study: release at the matched delivery's landing distance.

The thesis's optimisations (9.1) release the ball once the bowling upper arm has passed the
vertical and the ball's predicted landing distance equals the recorded delivery's, so a faster
delivery is not bought by bowling it into the ground. The landing distance is a study parameter;
by default it is the bowler's own (matched) run's, released by its own rule.
"""

from __future__ import annotations

import copy
from pathlib import Path

from fastbowl.bowler import Bowler, load_bowler, validate
from fastbowl.errors import InputError


def own_landing_distance(bowler) -> float:
    """Landing distance (m) of the bowler's own torque-driven run."""
    from fastbowl.simulate.simulator import Simulator

    s = Simulator(bowler, "torque").run(observe="none").summary
    if not s["released"]:
        raise InputError(getattr(bowler, "path", str(bowler)), "release",
                         "the bowler's own torque-driven run does not release the ball")
    return float(s["landing_distance_m"])


def with_landing_rule(bowler, landing_distance: float | None = None, *,
                      ground_height: float | None = None, dest=None,
                      how: str = "") -> tuple[Bowler, float]:
    """The bowler with ``[release] rule = "landing_distance"`` at ``landing_distance`` (m; None:
    its own run's) and, if given, ``ground_height`` (m). Returns (bowler, landing distance).

    ``dest``: also write it as a TOML file there -- the bowler's own file with its comments
    kept, ``[release].source`` prefixed by ``how`` -- and return the bowler loaded from it (the
    studies of chapter 9 simulate and rewrite files)."""
    b = bowler if isinstance(bowler, Bowler) else load_bowler(bowler)
    if landing_distance is None:
        landing_distance = own_landing_distance(b)
    if not landing_distance > 0:
        raise InputError(b.path, "release.landing_distance", f"must be positive, got {landing_distance}")
    if dest is not None:
        import tomlkit

        from fastbowl.studies.write_bowler import bowler_file

        doc = tomlkit.parse(bowler_file(b).read_text())
        _set_rule(doc["release"], landing_distance, ground_height, how)
        Path(dest).write_text(tomlkit.dumps(doc))
        return load_bowler(str(dest)), float(landing_distance)
    d = copy.deepcopy(b.data)
    _set_rule(d["release"], landing_distance, ground_height, how)
    validate(d, str(b.path))
    return Bowler(data=d, path=b.path, name=b.name), float(landing_distance)


def _set_rule(rel, landing_distance, ground_height, how):
    rel["rule"] = "landing_distance"
    rel["landing_distance"] = float(landing_distance)
    if ground_height is not None:
        rel["ground_height"] = float(ground_height)
    if how:
        rel["source"] = f"{how}; before: {rel.get('source', '')}"
