"""The hand-ball grip (thesis section 4.4): two linear spring-dampers along and across the hand
segment J (directions J1, J2), between the ball and its rest position on the hand (the grip
point); switched off at release."""

from __future__ import annotations

from numba import njit


@njit(cache=True, inline="always")
def grip_force(k, c, rest, along, perp, u_along, u_perp, cj, sj):
    """(Fx, Fy): the force (N) on the ball (the hand's grip point takes -F). ``along``, ``perp``:
    the ball's coordinates (m) along J1 from the hand end and along J2, ``u_*`` their rates;
    ``rest``: the rest position along J1; cj, sj: cosine and sine of the hand's angle."""
    fa = -k * (along - rest) - c * u_along
    fp = -k * perp - c * u_perp
    return fa * cj - fp * sj, fa * sj + fp * cj


@njit(cache=True, inline="always")
def grip_energy(k, rest, along, perp):
    """Energy (J) stored in the two grip springs."""
    return 0.5 * k * ((along - rest) ** 2 + perp ** 2)
