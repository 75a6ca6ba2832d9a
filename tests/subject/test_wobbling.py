"""Comparison with published tables: the rigid/wobbling split (thesis Appendix 4) and the rigid
trunk + head combination (Appendix 5), from the Appendix 3 segment values and 7.7% body fat.

Tolerances are the issue's: masses +-0.1 kg, COM +-0.01 m, MOI +-0.01 kg m^2 (the thesis prints
one or two decimals, so these are its rounding). Where the thesis's own arithmetic disagrees with
itself, the test says so and asserts the self-consistent value.
"""

import math

import pytest

from fastbowl.subject.trunk_head import combine_trunk_head
from fastbowl.subject.wobbling import Body, method_1, method_2, split_segment, wobbling_fraction

FAT = 7.7  # thesis section 6.1, Yuhasz equation
# Appendix 3: mass (kg), length (m), COM from proximal (m), MOI (kg m^2)
APPENDIX_3 = {
    "trunk": (37.465, 0.650, 0.343, 1.490, "trunk"),
    "l_thigh": (10.637, 0.443, 0.196, 0.175, "thigh"),
    "l_shank": (4.580, 0.492, 0.203, 0.085, "shank"),
    "r_thigh": (10.854, 0.462, 0.200, 0.193, "thigh"),
    "r_shank": (4.636, 0.471, 0.202, 0.078, "shank"),
}
HEAD = Body(4.876, 0.126, 0.027, 0.259)
COLUMNS = ["trunk", "l_thigh", "l_shank", "r_thigh", "r_shank"]
# Appendix 4, as printed
METHOD_1_WOBBLING_KG = [32.6, 9.7, 3.6, 9.9, 3.6]
METHOD_1_RIGID_KG = [4.9, 1.0, 1.0, 1.0, 1.0]
METHOD_2_WOBBLING_KG = [30.7, 9.1, 3.3, 9.3, 3.3]
METHOD_2_RIGID_KG = [6.7, 1.5, 1.3, 1.6, 1.3]
AVERAGE_WOBBLING_KG = [31.6, 9.4, 3.4, 9.6, 3.5]
AVERAGE_RIGID_KG = [5.8, 1.2, 1.1, 1.3, 1.2]
RIGID_COM_M = [0.33, 0.22, 0.25, 0.23, 0.24]
RIGID_RADIUS_M = [0.05, 0.03, 0.02, 0.03, 0.03]
RIGID_MOI = [0.21, 0.02, 0.02, 0.02, 0.02]
WOBBLING_COM_M = [0.32, 0.20, 0.19, 0.20, 0.19]
WOBBLING_MOI = [1.26, 0.15, 0.06, 0.17, 0.05]


def _split(col):
    m, L, d, i, kind = APPENDIX_3[col]
    return split_segment(Body(m, d, i, L), kind, FAT)


def test_composition_percentages_match_appendix_4():
    # Method 1 wobbling % (trunk, thigh, shank) 87.0, 90.9, 78.3; method 2 82.0, 85.8, 71.5
    for kind, w1, w2 in (("trunk", 87.0, 82.0), ("thigh", 90.9, 85.8), ("shank", 78.3, 71.5)):
        assert method_1(kind, FAT).wobbling_percent == pytest.approx(w1, abs=0.05)
        assert method_2(kind, FAT).wobbling_percent == pytest.approx(w2, abs=0.05)
    # subject segment fat % 7.3, 9.5, 6.4
    assert [round(method_1(k, FAT).fat_percent, 1) for k in ("trunk", "thigh", "shank")] == [7.3, 9.5, 6.4]


@pytest.mark.parametrize("i,col", list(enumerate(COLUMNS)))
def test_method_masses_match_appendix_4(i, col):
    m = APPENDIX_3[col][0]
    kind = APPENDIX_3[col][4]
    w1 = m * method_1(kind, FAT).wobbling_percent / 100
    w2 = m * method_2(kind, FAT).wobbling_percent / 100
    assert w1 == pytest.approx(METHOD_1_WOBBLING_KG[i], abs=0.1)
    assert m - w1 == pytest.approx(METHOD_1_RIGID_KG[i], abs=0.1)
    assert w2 == pytest.approx(METHOD_2_WOBBLING_KG[i], abs=0.1)
    # The thesis prints R thigh method-2 rigid 1.6 kg; 10.854 * 14.2% = 1.54 (a rounding slip
    # of the thesis, felton2014.toml appendix_4.method_2.notes) - still within 0.1 kg.
    assert m - w2 == pytest.approx(METHOD_2_RIGID_KG[i], abs=0.1)


@pytest.mark.parametrize("i,col", list(enumerate(COLUMNS)))
def test_average_split_matches_appendix_4(i, col):
    # The thesis prints the trunk segment mass as 37.4 (method tables) and 37.7 (Table 1), but
    # every derived trunk mass follows from Appendix 3's 37.465 (e.g. 37.465 * 0.87 = 32.6), so
    # 37.465 is used (felton2014.toml [inconsistencies] appendix_4_trunk_values).
    s = _split(col)
    assert s.wobbling.mass == pytest.approx(AVERAGE_WOBBLING_KG[i], abs=0.1)
    assert s.rigid.mass == pytest.approx(AVERAGE_RIGID_KG[i], abs=0.1)
    assert s.rigid.mass + s.wobbling.mass == pytest.approx(APPENDIX_3[col][0], abs=1e-12)
    assert s.rigid.com == pytest.approx(RIGID_COM_M[i], abs=0.01)
    assert s.rigid_radius == pytest.approx(RIGID_RADIUS_M[i], abs=0.01)
    assert s.rigid.inertia == pytest.approx(RIGID_MOI[i], abs=0.01)


# Appendix 12 INPUT (the values the thesis simulations used): rigid masses mc, md, mk, ml and
# wobbling MOIs iwc, iwd, iwk, iwl to 4 decimals - a tighter check than the 1-2 printed decimals.
AUTOLEV = {"l_shank": (1.1496, 0.0586), "l_thigh": (1.2378, 0.1539),
           "r_thigh": (1.2630, 0.1686), "r_shank": (1.1637, 0.0545)}


@pytest.mark.parametrize("col", list(AUTOLEV))
def test_limb_split_matches_autolev_inputs(col):
    s = _split(col)
    assert s.rigid.mass == pytest.approx(AUTOLEV[col][0], abs=0.003)
    assert s.wobbling.inertia == pytest.approx(AUTOLEV[col][1], abs=0.0005)


@pytest.mark.parametrize("i,col", [(i, c) for i, c in enumerate(COLUMNS) if c != "trunk"])
def test_limb_wobbling_com_and_moi_match_appendix_4(i, col):
    s = _split(col)
    assert s.wobbling.com == pytest.approx(WOBBLING_COM_M[i], abs=0.01)
    assert s.wobbling.inertia == pytest.approx(WOBBLING_MOI[i], abs=0.01)


def test_trunk_wobbling_com_and_moi_thesis_inconsistency():
    # THESIS INCONSISTENCY: Appendix 4 prints the trunk wobbling COM as 0.32 m, but its own moment
    # balance gives (37.465*0.343 - 5.8166*0.325)/31.6484 = 0.346 m, and its wobbling MOI (1.26)
    # is consistent with ~0.347 m, not 0.32 (which would give 1.83 kg m^2). We assert the
    # consistent 0.346 m.
    s = _split("trunk")
    assert s.wobbling.com == pytest.approx(0.346, abs=0.01)
    assert abs(s.wobbling.com - 0.32) > 0.02  # the printed value does not follow from the method
    # The moment balance holds exactly (independent re-statement of eq 3 of Appendix 4).
    m, L, d, _, _ = APPENDIX_3["trunk"]
    assert s.rigid.mass * s.rigid.com + s.wobbling.mass * s.wobbling.com == pytest.approx(m * d, rel=1e-12)
    # The printed trunk wobbling MOI 1.26 (Autolev iwe 1.2568) is 0.02 below what the stated
    # inputs give (1.279); unresolved in the thesis (felton2014.toml appendix_4.table_1.notes).
    # The limbs agree to 0.0005, so the method is right; we assert the consistent value and
    # bound the discrepancy with the printed one.
    assert s.wobbling.inertia == pytest.approx(1.279, abs=0.002)
    assert abs(s.wobbling.inertia - 1.26) < 0.025


def test_parallel_axis_identity_holds():
    # Physical check: rigid + wobbling reassemble the segment's MOI about the proximal joint.
    for col in COLUMNS:
        m, L, d, i, _ = APPENDIX_3[col]
        s = _split(col)
        about_joint = (s.rigid.inertia + s.rigid.mass * s.rigid.com ** 2
                       + s.wobbling.inertia + s.wobbling.mass * s.wobbling.com ** 2)
        assert about_joint == pytest.approx(i + m * d ** 2, rel=1e-12)


def test_trunk_head_matches_appendix_5():
    s = _split("trunk")
    th = combine_trunk_head(s.rigid, HEAD)
    # Appendix 5: 10.7 kg, COM 0.53 m from the hip, MOI 0.78 kg m^2 (Autolev me 10.6925, ie 0.7750).
    assert th.mass == pytest.approx(10.7, abs=0.1)
    assert th.com == pytest.approx(0.53, abs=0.01)
    assert th.inertia == pytest.approx(0.78, abs=0.01)
    assert th.inertia == pytest.approx(0.7750, abs=0.002)
    assert th.length == pytest.approx(0.909, abs=1e-9)


def test_trunk_head_printed_substitution_is_inconsistent():
    # THESIS INCONSISTENCY: Appendix 5 eq 5 substitutes rounded values,
    # 0.03 + 4.9 (0.65 + 0.13)^2 + 0.21 + 5.8 * 0.33^2 - 10.7 * 0.53^2, which evaluates to 0.85,
    # not the printed 0.78: the rounded COM 0.53 (vs 0.536 from those inputs) in the last term
    # costs 0.07 kg m^2. With the COM that the same rounded inputs give, the equation yields
    # 0.78, as printed, so the combination (not the substitution line) is what we assert.
    printed_line = 0.03 + 4.9 * (0.65 + 0.13) ** 2 + 0.21 + 5.8 * 0.33 ** 2 - 10.7 * 0.53 ** 2
    assert printed_line == pytest.approx(0.85, abs=0.005)
    th = combine_trunk_head(Body(5.8, 0.33, 0.21, 0.65), Body(4.9, 0.13, 0.03, 0.26))
    assert th.com == pytest.approx(0.536, abs=0.001)
    assert th.inertia == pytest.approx(0.78, abs=0.01)


def test_body_fat_outside_method_range_is_rejected():
    with pytest.raises(ValueError):
        wobbling_fraction("trunk", 40.0)
    with pytest.raises(ValueError):
        wobbling_fraction("trunk", 0.0)
