"""The tolerance of every pinned (regression) figure of a simulation: one policy, used by every
test that pins a figure the simulator computes (docs/simulator.md "How far two installs may
differ").

Why not the last bits: the integrator's step control is adaptive, so a difference in the last
bit of any intermediate value (another libm, other CPU features that change LLVM's vectorisation
or fused multiply-adds) can flip one accept/reject decision, after which the run takes another
step sequence. Measured by ``tools/portability.py`` on the built-in bowler's matched run (each
of the 72 initial-state components moved by one ulp up and down, each activation parameter by
one ulp up, rtol by one ulp; 236 runs): 77 runs took another number of right-hand sides
(2714-2776 against 2746), and the figures moved by at most (relative) ball speed 1.5e-5, COM
velocity at release 3.1e-6, net impulse 8.1e-7, release time 3.1e-7, peak force 1.5e-12. A
user's machine with the same versions gave 35.364510705744095 m/s (rel 9.4e-8) and 2767
right-hand sides: inside that spread.

So a pinned figure holds to :data:`REL` (relative), 6.7 x the largest one-ulp move measured,
and a right-hand-side count to :data:`COUNT_REL`; both are still 10-100 x below what a change of
the model, the force laws, the tables or the integrator moves (the front MTP spring vs the
locked joint moves the ball by 2e-5... 3e-4; a step-control change moves the count by > 10 %).

``FASTBOWL_PINS=exact`` tightens every pin to the bit (rel 1e-12, counts exact) for the developer
who re-pins on one machine and wants to see any change at all.
"""

from __future__ import annotations

import os

import pytest

#: relative tolerance of a pinned simulation figure (see the module docstring for the figures)
REL = 1e-4
#: relative tolerance of a pinned count of right-hand-side evaluations or steps
COUNT_REL = 0.03

EXACT = os.environ.get("FASTBOWL_PINS", "").lower() == "exact"


def pinned(value, rel: float | None = None):
    """``pytest.approx(value)`` at the pinned-figure tolerance (``rel``: a tighter one where a
    test measured it for its own figure; never looser than :data:`REL` without a measurement)."""
    return pytest.approx(value, rel=1e-12 if EXACT else (REL if rel is None else rel), abs=0.0)


def pinned_percent(value):
    """A score in percent (a sum of relative errors x 100): a relative change r of a figure moves
    it by up to 100 r percentage points, so it holds to 100 x :data:`REL` points (absolute)."""
    return pytest.approx(value, abs=1e-12 if EXACT else 100.0 * REL, rel=0.0)


def pinned_count(value: int):
    """A right-hand-side (or step) count, within :data:`COUNT_REL` of ``value``."""
    return value if EXACT else pytest.approx(value, rel=COUNT_REL, abs=0.0)
