"""Build ``yeadon.Human`` bodies from measurements and combine their solids into planar segments.

Two details of ``yeadon`` 2.0.1 shape this module:

- its right arm is built from the LEFT arm's stadia (``_define_arm_solids`` passes ``self._La``
  for both arms), so right-arm perimeters and widths are ignored. Every body side is therefore
  read from the LEFT limbs of a Human: the measured one for the left side and a mirrored one
  (left and right measurements swapped) for the right side.
- ``Human.scale_human_by_mass`` rescales the class-wide density table, so a second Human would
  inherit the first one's scaling. Mass scaling is done here instead (uniform density ratio:
  masses and inertias scale, COMs do not).

At yeadon's zero configuration the body stands upright with the limbs hanging and the feet
pointing down along the shank axis; x is medio-lateral, so the transverse (sagittal-plane)
moment of inertia is I_xx about the segment COM.
"""

from __future__ import annotations

import contextlib
import io
import warnings
from dataclasses import dataclass

import numpy as np

from fastbowl.subject.wobbling import Body

#: Solid indices (into the left-side solid lists of yeadon.Human) of each planar part.
LEG_PARTS = {"thigh": (0, 3), "shank": (3, 5), "foot": (5, 8), "toes": (8, 9)}
ARM_PARTS = {"upper_arm": (0, 2), "forearm": (2, 4), "hand": (4, 7), "forearm_hand": (2, 7)}
TORSO_PARTS = {"trunk": (0, 5), "head": (5, 8)}


def mirrored(values: dict[str, float]) -> dict[str, float]:
    """Swap left and right limb measurements (La <-> Lb, Lj <-> Lk)."""
    swap = {"a": "b", "b": "a", "j": "k", "k": "j"}
    out = {}
    for key, v in values.items():
        if key[0] == "L" and key[1] in swap:
            out["L" + swap[key[1]] + key[2:]] = v
        else:
            out[key] = v
    return out


def build_human(values_m: dict[str, float]):
    """A ``yeadon.Human`` (Dempster densities, asymmetric) from measurements in metres.

    yeadon's own prints and stadium warnings are swallowed: ``measurements.check_measurements``
    has already reported them by name.
    """
    import yeadon

    with warnings.catch_warnings(), contextlib.redirect_stdout(io.StringIO()):
        warnings.simplefilter("ignore")
        return yeadon.Human(dict(values_m), symmetric=False)


def combine_solids(solids, toward_positive_z: bool) -> Body:
    """Planar inertia of consecutive yeadon solids: mass (kg), COM from the proximal end along the
    segment (m), transverse MOI I_xx about the combined COM (kg m^2), length (m)."""
    if toward_positive_z:
        proximal, distal = solids[0].pos, solids[-1].end_pos
    else:  # yeadon builds limbs from the joint downward: end_pos is the proximal face
        proximal, distal = solids[0].end_pos, solids[-1].pos
    proximal = np.asarray(proximal, float).ravel()
    distal = np.asarray(distal, float).ravel()
    length = float(np.linalg.norm(distal - proximal))
    axis = (distal - proximal) / length
    masses = np.array([s.mass for s in solids])
    coms = np.array([np.asarray(s.center_of_mass, float).ravel() for s in solids])
    mass = float(masses.sum())
    com = (masses[:, None] * coms).sum(axis=0) / mass
    rel = coms - com
    ixx = sum(float(np.asarray(s.inertia)[0, 0]) for s in solids) \
        + float((masses * (rel[:, 1] ** 2 + rel[:, 2] ** 2)).sum())
    return Body(mass, float((com - proximal) @ axis), ixx, length)


@dataclass(frozen=True)
class SideParts:
    """One body side's planar parts (unscaled Yeadon masses)."""

    leg: dict[str, Body]
    arm: dict[str, Body]


def side_parts(human) -> SideParts:
    """The LEFT limbs of ``human`` combined into planar parts (see LEG_PARTS, ARM_PARTS)."""
    leg = {k: combine_solids(human._j_solids[a:b], False) for k, (a, b) in LEG_PARTS.items()}
    arm = {k: combine_solids(human._a_solids[a:b], False) for k, (a, b) in ARM_PARTS.items()}
    return SideParts(leg, arm)


def torso_parts(human) -> dict[str, Body]:
    """Trunk (hip centre -> acromion) and head-neck (acromion -> top of head)."""
    return {k: combine_solids(human._s[a:b], True) for k, (a, b) in TORSO_PARTS.items()}


@dataclass(frozen=True)
class YeadonBody:
    """Everything the inertia pipeline needs from yeadon, unscaled, plus the model's total mass."""

    left: SideParts
    right: SideParts
    torso: dict[str, Body]
    total_mass: float


def yeadon_body(values_m: dict[str, float]) -> YeadonBody:
    """Run yeadon on the measurements (and their mirror image) and collect the planar parts."""
    human = build_human(values_m)
    mirror = build_human(mirrored(values_m))
    return YeadonBody(side_parts(human), side_parts(mirror), torso_parts(human), float(human.mass))
