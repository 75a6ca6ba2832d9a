"""The force laws of the model, each written once (thesis chapter 4).

One module per law, each a few small compiled functions of scalars that return the force and,
for the observer, the stored energy:

- :mod:`~fastbowl.forces.contact`: foot-ground contact (eqs 4.2-4.4), with the touchdown /
  take-off bookkeeping the integrator does between steps;
- :mod:`~fastbowl.forces.wobbling`: the cubic radial spring-dampers of the wobbling masses;
- :mod:`~fastbowl.forces.grip`: the hand-ball springs (before release).

Both coordinate paths of the simulator (the full reference path, fastbowl.simulate.reference,
and the free fast path, fastbowl.simulate.free) call them; they are ``inline="always"``, so
each caller compiles them into its own loop (no call overhead in the right-hand side).
"""

from fastbowl.forces.contact import contact_energy, contact_force, penetration
from fastbowl.forces.grip import grip_energy, grip_force
from fastbowl.forces.wobbling import spring_energy, spring_force

__all__ = ["contact_energy", "contact_force", "penetration", "grip_energy", "grip_force",
           "spring_energy", "spring_force"]
