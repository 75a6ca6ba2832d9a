"""Rigid/wobbling split of the shanks, thighs and trunk (thesis section 6.1.1, Appendix 4).

The mass of a segment is divided into a rigid element (bone) and a wobbling element (muscle + fat)
by the method of Allen (2010): two ways of redistributing the bowler's "missing" fat, relative to
the cadavers of Clarys and Marfell-Jones (1986), are averaged.

- Method 1: the excess fat becomes muscle; the bone fraction is the literature's.
- Method 2: the fat-free mass keeps the literature's bone:fat-free ratio.

The rigid element is a uniform cylinder of bone density spanning the whole segment (COM at its
midpoint); the wobbling element's COM follows from moments about the proximal joint and its
moment of inertia from the parallel axis theorem.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

#: Clarys and Marfell-Jones (1986), percentages of segment mass, and the cadavers' whole-body fat %.
LITERATURE = {
    "trunk": {"fat": 32.7, "muscle": 54.3, "bone": 13.1},
    "thigh": {"fat": 42.6, "muscle": 48.3, "bone": 9.0},
    "shank": {"fat": 28.8, "muscle": 49.5, "bone": 21.7},
}
LITERATURE_BODY_FAT_PERCENT = 34.6

#: Bone densities of the rigid elements, kg/m^3 (Dempster 1955; Clarys and Marfell-Jones 1986),
#: as used in Appendix 4 Table 1.
BONE_DENSITY = {"trunk": 1100.0, "thigh": 1218.0, "shank": 1207.5}


@dataclass(frozen=True)
class Composition:
    """Per-segment percentages (of segment mass) for one redistribution method."""

    fat_percent: float
    wobbling_percent: float

    @property
    def rigid_percent(self) -> float:
        return 100.0 - self.wobbling_percent


def segment_fat_percent(kind: str, body_fat_percent: float) -> float:
    """The bowler's fat % of a segment: body fat % times the literature segment:body fat ratio."""
    lit = LITERATURE[kind]
    return body_fat_percent * lit["fat"] / LITERATURE_BODY_FAT_PERCENT


def method_1(kind: str, body_fat_percent: float) -> Composition:
    """Excess fat redistributed as muscle (Appendix 4, method 1).

    wobbling % = subject fat % + literature muscle % + (literature fat % - subject fat %).
    """
    lit = LITERATURE[kind]
    fat = segment_fat_percent(kind, body_fat_percent)
    new_muscle = lit["fat"] - fat
    return Composition(fat, fat + lit["muscle"] + new_muscle)


def method_2(kind: str, body_fat_percent: float) -> Composition:
    """Muscle:bone ratio kept (Appendix 4, method 2; Pain 1999).

    bone % = (100 - subject fat %) * literature bone / (bone + muscle); wobbling % = 100 - bone %.
    """
    lit = LITERATURE[kind]
    fat = segment_fat_percent(kind, body_fat_percent)
    fat_free = 100.0 - fat
    bone = fat_free * lit["bone"] / (lit["bone"] + lit["muscle"])
    return Composition(fat, fat + (fat_free - bone))


def wobbling_fraction(kind: str, body_fat_percent: float) -> float:
    """Fraction (0-1) of the segment mass in the wobbling element: the mean of methods 1 and 2."""
    if not 0.0 < body_fat_percent < LITERATURE_BODY_FAT_PERCENT:
        raise ValueError(f"body fat {body_fat_percent}% outside (0, {LITERATURE_BODY_FAT_PERCENT})%")
    w1 = method_1(kind, body_fat_percent).wobbling_percent
    w2 = method_2(kind, body_fat_percent).wobbling_percent
    return 0.5 * (w1 + w2) / 100.0


@dataclass(frozen=True)
class Body:
    """Planar inertia of a body: mass (kg), COM from the proximal joint (m), MOI about COM (kg m^2)."""

    mass: float
    com: float
    inertia: float
    length: float | None = None


@dataclass(frozen=True)
class Split:
    """Result of splitting one segment: the rigid and the wobbling element, plus the cylinder radius."""

    rigid: Body
    wobbling: Body
    rigid_radius: float


def split_segment(segment: Body, kind: str, body_fat_percent: float,
                  bone_density: float | None = None) -> Split:
    """Split a whole segment (from Yeadon) into rigid and wobbling elements (Appendix 4).

    ``segment.length`` (m) is the joint-to-joint length; COMs are from the proximal joint.
    The rigid cylinder: COM at L/2, radius r = sqrt(m / (pi L rho)), I = m L^2/12 + m r^2/4.
    Wobbling COM: (M d - m_r d_r) / m_w; MOI: I + M d^2 - (I_r + m_r d_r^2) - m_w d_w^2.
    """
    if segment.length is None or segment.length <= 0:
        raise ValueError("segment length must be positive")
    rho = BONE_DENSITY[kind] if bone_density is None else bone_density
    L = segment.length
    m_w = wobbling_fraction(kind, body_fat_percent) * segment.mass
    m_r = segment.mass - m_w
    d_r = 0.5 * L
    r = math.sqrt(m_r / (math.pi * L * rho))
    i_r = m_r * L ** 2 / 12.0 + m_r * r ** 2 / 4.0
    d_w = (segment.mass * segment.com - m_r * d_r) / m_w
    i_w = (segment.inertia + segment.mass * segment.com ** 2
           - (i_r + m_r * d_r ** 2) - m_w * d_w ** 2)
    if i_w <= 0:
        raise ValueError(f"wobbling {kind} inertia came out non-positive ({i_w:.4g} kg m^2): "
                         "segment inertia too small for a rigid cylinder of that length")
    return Split(Body(m_r, d_r, i_r, L), Body(m_w, d_w, i_w, L), r)
