"""Names of joint actions: dynamometer/architecture names and the model's torque generators.

The dynamometer measures one side; the thesis assumes bilateral symmetry (section 6.2.1): the back
hip is given the front hip's values and the front (non-bowling) shoulder the measured shoulder's.
"""

from __future__ import annotations

from fastbowl.model.layout import SEC_GENERATORS

#: Measured action -> the model generators it sets (docs/torque-model.md section 2).
GENERATORS_OF = {
    "dorsiflexion": ("front_ankle_dorsiflexion",),
    "plantarflexion": ("front_ankle_plantarflexion",),
    "knee_flexion": ("front_knee_flexion",),
    "knee_extension": ("front_knee_extension",),
    "hip_flexion": ("front_hip_flexion", "back_hip_flexion"),
    "hip_extension": ("front_hip_extension", "back_hip_extension"),
    "shoulder_flexion": ("front_shoulder_flexion",),
    "shoulder_extension": ("front_shoulder_extension",),
    "wrist_flexion": ("bowling_wrist_flexion",),
    "wrist_extension": ("bowling_wrist_extension",),
}
#: the model's generators with a series elastic component (fastbowl.model.layout)
GENERATORS = SEC_GENERATORS
assert sorted(g for gens in GENERATORS_OF.values() for g in gens) == sorted(GENERATORS)


def generators_for(name: str) -> tuple[str, ...]:
    """Generators set by a measured action name, or by a generator name itself."""
    if name in GENERATORS_OF:
        return GENERATORS_OF[name]
    if name in GENERATORS:
        return (name,)
    raise KeyError(name)


def action_of_generator(generator: str) -> str:
    """The measured action whose data a generator takes (inverse of GENERATORS_OF)."""
    for action, gens in GENERATORS_OF.items():
        if generator in gens:
            return action
    raise KeyError(generator)
