"""Combine the rigid trunk element and the head into one rigid body (thesis section 6.1.2, Appendix 5).

The head sits on top of the trunk: its COM is ``L_T + d_H`` from the hip centre. The combined COM
comes from moments about the hip centre and the combined moment of inertia from the parallel axis
theorem about it:

    M = m_T + m_H
    d = (m_H (L_T + d_H) + m_T d_T) / M
    I = I_H + m_H (L_T + d_H)^2 + I_T + m_T d_T^2 - M d^2
"""

from __future__ import annotations

from fastbowl.subject.wobbling import Body


def combine_trunk_head(trunk_rigid: Body, head: Body) -> Body:
    """Return the trunk+head body: mass (kg), COM from the hip centre (m), MOI about its COM (kg m^2).

    ``trunk_rigid.length`` (hip centre -> neck base, m) places the head; ``head.com`` is from the
    head's own proximal end. The result's length is trunk + head length (hip -> top of head).
    """
    if trunk_rigid.length is None:
        raise ValueError("the rigid trunk needs a length to place the head")
    mass = trunk_rigid.mass + head.mass
    d_head = trunk_rigid.length + head.com
    com = (head.mass * d_head + trunk_rigid.mass * trunk_rigid.com) / mass
    inertia = (head.inertia + head.mass * d_head ** 2
               + trunk_rigid.inertia + trunk_rigid.mass * trunk_rigid.com ** 2
               - mass * com ** 2)
    length = trunk_rigid.length + (head.length or 0.0)
    return Body(mass, com, inertia, length)
