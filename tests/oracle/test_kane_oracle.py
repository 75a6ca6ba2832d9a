"""Physical verification: the numerical core against the independent sympy KanesMethod oracle.

At seeded random states near a bowling posture (some contact points below their natural length,
others not; wobbling offsets of a few cm; speeds of a few m/s or rad/s; random joint torques) the
core's ``full_mass_matrix_forcing`` and the oracle must give the same mass matrix M (33x33),
forcing F (33) and accelerations M^-1 F.

Error measure (oracle as reference): ||X_core - X_oracle|| / ||X_oracle||, the Frobenius norm
for M and the 2-norm for F and the accelerations, per state; the worst over the states must be
<= 1e-9. The oracle reads its numbers from the bowler TOML itself, so this also checks the core's
reading of the file.

Two bowlers: the built-in felton2014, and a "scrambled" copy whose numbers are each perturbed
by up to 15 % (so that equal thesis values -- front/back wobbling springs, the two foot triangles
-- can no longer hide a swapped constant) with the back-foot contact springs switched on.
"""

from __future__ import annotations

import copy

import numpy as np
import pytest

import kane_model
import oracle_bowler
from oracle_states import IDX, base_posture, random_states, relative_error

TOLERANCE = 1e-9
N_STATES = 24

#: Where the hand's reaction to the ball spring-damper acts (kane_model.py, "hand-ball"): at the
#: spring's anchor G = P17 + q19_0 J1 (the lead's corrected spec, 03:37; the first spec's P17 is
#: not conservative: test_oracle_self_checks.py::test_ball_spring_reaction_at_P17_is_not_
#: conservative). This is the oracle's default too; stated here so the comparison says it.
BALL_READING = {"ball_reaction_anchor": 1.0, "ball_reaction_at_ball": 0.0}

try:  # the core is being written alongside this test
    from fastbowl.simulate.dynamics import full_mass_matrix_forcing
except ModuleNotFoundError as exc:  # only a missing module skips; a broken one fails
    if exc.name not in ("fastbowl.simulate.dynamics", "fastbowl.simulate", "fastbowl.model"):
        raise
    pytest.skip(f"numerical core not in the tree yet ({exc.name})", allow_module_level=True)
from fastbowl.bowler import load_bowler  # noqa: E402
from fastbowl.model import build_model  # noqa: E402


def _worst_entries(diff: np.ndarray, ref: np.ndarray, n: int = 5) -> str:
    names = kane_model.COORDINATES
    flat = np.argsort(np.abs(diff).ravel())[::-1][:n]
    out = []
    for k in flat:
        idx = np.unravel_index(k, diff.shape)
        label = ",".join(names[i] for i in idx)
        out.append(f"[{label}] core-oracle={diff[idx]:.3e} (oracle {ref[idx]:.6e})")
    return "; ".join(out)


def compare(core_model, oracle, states):
    """Relative errors (M, F, accelerations) per state, and a description of the worst."""
    rows, worst, worst_err = [], "", -1.0
    for n, (q, u, tau, x0) in enumerate(states):
        Mc, Fc = full_mass_matrix_forcing(core_model, 0.0, q, u, tau, x0)
        Mc, Fc = np.asarray(Mc, dtype=float), np.asarray(Fc, dtype=float)
        Mo, Fo = oracle.mass_matrix_forcing(q, u, tau, x0)
        ac, ao = np.linalg.solve(Mc, Fc), np.linalg.solve(Mo, Fo)
        errs = (relative_error(Mc, Mo), relative_error(Fc, Fo), relative_error(ac, ao))
        rows.append(errs)
        if max(errs) > worst_err:
            worst_err = max(errs)
            worst = (f"state {n}: M {_worst_entries(Mc - Mo, Mo)}\n  F {_worst_entries(Fc - Fo, Fo)}"
                     f"\n  acc {_worst_entries(ac - ao, ao)}")
    return np.array(rows), worst


def _report(label, errs):
    m, f, a = errs.max(axis=0)
    print(f"\n{label}: {len(errs)} states, max relative error M {m:.2e}, F {f:.2e}, "
          f"accelerations {a:.2e}")


@pytest.fixture(scope="module")
def core_builtin():
    return build_model(load_bowler("felton2014"))


def test_core_matches_oracle_builtin_bowler(oracle, core_builtin):
    core = core_builtin
    oracle = oracle.with_constants(**BALL_READING)
    states = random_states(oracle, N_STATES, seed=2014)
    # the states must exercise both branches of the front-foot contact law
    heights = np.array([oracle.contact_kinematics(q, u)[:3, 1] for q, u, _, _ in states])
    rho = np.array([oracle.constants[f"rho_{p}"] for p in kane_model.CONTACT_POINTS[:3]])
    below = heights < rho
    assert 0.1 < below.mean() < 0.9, below.mean()
    clipped = sum(int(((r[:3, 1] == 0) & (h < rho)).any())  # in contact but moving up fast
                  for r, h in zip((oracle.contact_forces(q, u, x0) for q, u, _, x0 in states),
                                  heights))
    assert clipped >= 1
    errs, worst = compare(core, oracle, states)
    _report("felton2014", errs)
    assert errs.max() <= TOLERANCE, f"max relative errors {errs.max(axis=0)}; worst {worst}"


def test_core_matches_oracle_at_rest_lengths(oracle, core_builtin):
    """The bowler's own front-foot-contact posture: every wobbling mass at rest (s = 0 for all
    ten springs, where s' is undefined and the damping is taken as 0) and the ball at its rest
    point; once at rest, once with wobbling and ball speeds."""
    oracle = oracle.with_constants(**BALL_READING)
    q = base_posture(oracle.data)
    q[IDX["q19"]] = -(oracle.constants["lj"] - oracle.constants["ball_from_wrist"])
    rng = np.random.default_rng(3)
    u = rng.normal(0.0, 2.0, len(q))
    slow = u.copy()
    for name in ("q4", "q5", "q6", "q7", "q8", "q9", "q10", "q11", "q12", "q13", "q14", "q15",
                 "q16", "q17", "q18", "q19", "q20"):
        slow[IDX[name]] = 0.0
    tau = rng.normal(0.0, 100.0, len(kane_model.JOINTS))
    x0 = oracle.contact_kinematics(q, u)[:, 0]
    errs, worst = compare(core_builtin, oracle, [(q, slow, tau, x0), (q, u, tau, x0)])
    _report("rest lengths", errs)
    assert errs.max() <= TOLERANCE, f"max relative errors {errs.max(axis=0)}; worst {worst}"


def _scrambled_bowler(oracle, tmp_path):
    """A copy of the built-in file with every mass, length, COM, inertia, spring constant and
    damping scaled by U(0.85, 1.15) and the back-foot contact springs switched on (front foot's
    values, scaled again)."""
    import tomli_w

    rng = np.random.default_rng(7)
    data = copy.deepcopy(oracle.data)

    def scale(tab, keys):
        for k in keys:
            if k in tab and isinstance(tab[k], (int, float)) and tab[k] != 0:
                tab[k] = float(tab[k]) * rng.uniform(0.85, 1.15)

    for tab in data["segments"].values():
        scale(tab, ["mass", "length", "com", "inertia", "mtp_heel", "triangle_angle",
                    "com_along_heel", "com_normal"])
    for tab in data["wobbling"].values():
        scale(tab, ["mass", "length", "com", "inertia", "stiffness", "damping"])
    scale(data["ball"], ["mass", "distance_from_wrist", "stiffness", "damping"])
    for where in ("toe", "mtp", "heel"):
        front, back = data["contact"]["front"][where], data["contact"]["back"][where]
        scale(front, ["vertical_stiffness", "vertical_damping", "horizontal_stiffness",
                      "horizontal_damping"])
        for k in ("vertical_stiffness", "vertical_damping", "horizontal_stiffness",
                  "horizontal_damping"):
            back[k] = front[k] * rng.uniform(0.85, 1.15)
    path = tmp_path / "scrambled.toml"
    path.write_bytes(tomli_w.dumps(data).encode())
    return path


def _back_foot_states(model, seed):
    """random_states, with every other state lowered or raised (q2) so that its back toe sits
    within 3 cm of its natural length: the back-foot contact law is then exercised too."""
    rng = np.random.default_rng(seed + 1)
    rho_toe = model.constants["rho_P22"]
    states = random_states(model, N_STATES, seed=seed)
    for n in range(0, len(states), 2):
        q, u, tau, x0 = states[n]
        back_toe = model.contact_kinematics(q, u)[3, 1]
        q[1] += rho_toe - back_toe + rng.uniform(-0.03, 0.03)
    return states


def test_core_matches_oracle_scrambled_bowler_with_back_contact(oracle, tmp_path):
    path = _scrambled_bowler(oracle, tmp_path)
    scrambled = oracle_bowler.OracleModel(path).with_constants(**BALL_READING)
    core = build_model(load_bowler(path))
    states = _back_foot_states(scrambled, seed=99)
    heights = np.array([scrambled.contact_kinematics(q, u)[:, 1] for q, u, _, _ in states])
    rho = np.array([scrambled.constants[f"rho_{p}"] for p in kane_model.CONTACT_POINTS])
    below = heights < rho
    assert below[:, 3:].any() and not below[:, 3:].all()
    assert below[:, :3].any() and not below[:, :3].all()
    errs, worst = compare(core, scrambled, states)
    _report("scrambled", errs)
    assert errs.max() <= TOLERANCE, f"max relative errors {errs.max(axis=0)}; worst {worst}"
