"""Butcher tableaus of the explicit Runge-Kutta methods the integrator can use.

Each states its order. The choice of default is measured, not assumed: see bench/integrators.py
and docs/simulator.md.
"""

from __future__ import annotations

from fractions import Fraction as Fr

import numpy as np

from fastbowl.simulate.integrator import Tableau


def _tab(a, b, bhat, c, order, fsal, adaptive=True, ai=None):
    a = np.array(a, dtype=float)
    b = np.array(b, dtype=float)
    e = b - np.array(bhat, dtype=float) if adaptive else np.zeros_like(b)
    imex = ai is not None
    ai = np.zeros_like(a) if ai is None else np.array(ai, dtype=float)
    return Tableau(a, b, e, np.array(c, dtype=float), order, fsal, adaptive, ai, imex)


def kutta_merson() -> Tableau:
    """Merson (1957) 4th-order, 5 stages, with Merson's error estimate (the thesis's integrator)."""
    a = [[0, 0, 0, 0, 0],
         [1 / 3, 0, 0, 0, 0],
         [1 / 6, 1 / 6, 0, 0, 0],
         [1 / 8, 0, 3 / 8, 0, 0],
         [1 / 2, 0, -3 / 2, 2, 0]]
    b = [1 / 6, 0, 0, 2 / 3, 1 / 6]
    bhat = [1 / 10, 0, 3 / 10, 2 / 5, 1 / 5]  # E = (2k1 - 9k3 + 8k4 - k5) h / 30
    return _tab(a, b, bhat, [0, 1 / 3, 1 / 3, 1 / 2, 1], 3, False)


def dopri5() -> Tableau:
    """Dormand & Prince (1980) 5(4), 7 stages, first-same-as-last."""
    a = [[0, 0, 0, 0, 0, 0, 0],
         [1 / 5, 0, 0, 0, 0, 0, 0],
         [3 / 40, 9 / 40, 0, 0, 0, 0, 0],
         [44 / 45, -56 / 15, 32 / 9, 0, 0, 0, 0],
         [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729, 0, 0, 0],
         [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656, 0, 0],
         [35 / 384, 0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84, 0]]
    b = [35 / 384, 0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84, 0]
    bhat = [5179 / 57600, 0, 7571 / 16695, 393 / 640, -92097 / 339200, 187 / 2100, 1 / 40]
    return _tab(a, b, bhat, [0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1, 1], 4, True)


def bogacki_shampine() -> Tableau:
    """Bogacki & Shampine (1989) 3(2), 4 stages, first-same-as-last."""
    a = [[0, 0, 0, 0], [1 / 2, 0, 0, 0], [0, 3 / 4, 0, 0], [2 / 9, 1 / 3, 4 / 9, 0]]
    b = [2 / 9, 1 / 3, 4 / 9, 0]
    bhat = [7 / 24, 1 / 4, 1 / 3, 1 / 8]
    return _tab(a, b, bhat, [0, 1 / 2, 3 / 4, 1], 2, True)


def rk4() -> Tableau:
    """Classical 4th-order Runge-Kutta at a fixed step (no error control)."""
    a = [[0, 0, 0, 0], [1 / 2, 0, 0, 0], [0, 1 / 2, 0, 0], [0, 0, 1, 0]]
    b = [1 / 6, 1 / 3, 1 / 3, 1 / 6]
    return _tab(a, b, b, [0, 1 / 2, 1 / 2, 1], 4, False, adaptive=False)


def _fr(rows):
    """Rational coefficients as printed ("p/q" strings or ints) -> float array."""
    return np.array([[float(Fr(x)) for x in r] for r in rows], dtype=float)


def _lower(rows, s):
    """Strictly/weakly lower-triangular s x s matrix from its printed rows (row i: a_i1..)."""
    a = [["0"] * s for _ in range(s)]
    for i, r in enumerate(rows):
        for j, x in enumerate(r):
            a[i][j] = x
    return a


def _ark(e_rows, i_rows, b, bhat, c, order):
    s = len(b)
    a = _fr(_lower(e_rows, s))
    ai = _fr(_lower(i_rows, s))
    bb = _fr([b])[0]
    bh = _fr([bhat])[0]
    cc = _fr([c])[0]
    return Tableau(a, bb, bb - bh, cc, order, False, True, ai, True)


def ark324() -> Tableau:
    """Kennedy & Carpenter (2003) ARK3(2)4L[2]SA, 4 stages: explicit ERK + L-stable, stiffly
    accurate ESDIRK (gamma = 0.4359) sharing b, b_hat and c; 3rd order, 2nd-order embedding.
    C.A. Kennedy, M.H. Carpenter, "Additive Runge-Kutta schemes for convection-diffusion-reaction
    equations", Appl. Numer. Math. 44 (2003) 139-181, Table/Appendix C (coefficients as printed
    there; checked against the order and coupling conditions in tests/simulate)."""
    g = "1767732205903/4055673282236"
    e_rows = [[], ["1767732205903/2027836641118"],
              ["5535828885825/10492691773637", "788022342437/10882634858940"],
              ["6485989280629/16251701735622", "-4246266847089/9704473918619",
               "10755448449292/10357097424841"]]
    b = ["1471266399579/7840856788654", "-4482444167858/7529755066697",
         "11266239266428/11593286722821", g]
    bhat = ["2756255671327/12835298489170", "-10771552573575/22201958757719",
            "9247589265047/10645013368117", "2193209047091/5459859503100"]
    i_rows = [[], [g, g], ["2746238789719/10658868560708", "-640167445237/6845629431997", g], b]
    c = ["0", "1767732205903/2027836641118", "3/5", "1"]
    return _ark(e_rows, i_rows, b, bhat, c, 2)


def ark436() -> Tableau:
    """Kennedy & Carpenter (2003) ARK4(3)6L[2]SA, 6 stages (gamma = 1/4): 4th order, 3rd-order
    embedding; ESDIRK part L-stable and stiffly accurate. Source as ark324."""
    e_rows = [[], ["1/2"], ["13861/62500", "6889/62500"],
              ["-116923316275/2393684061468", "-2731218467317/15368042101831",
               "9408046702089/11113171139209"],
              ["-451086348788/2902428689909", "-2682348792572/7519795681897",
               "12662868775082/11960479115383", "3355817975965/11060851509271"],
              ["647845179188/3216320057751", "73281519250/8382639484533",
               "552539513391/3454668386233", "3354512671639/8306763924573", "4040/17871"]]
    b = ["82889/524892", "0", "15625/83664", "69875/102672", "-2260/8211", "1/4"]
    bhat = ["4586570599/29645900160", "0", "178811875/945068544", "814220225/1159782912",
            "-3700637/11593932", "61727/225920"]
    i_rows = [[], ["1/4", "1/4"], ["8611/62500", "-1743/31250", "1/4"],
              ["5012029/34652500", "-654441/2922500", "174375/388108", "1/4"],
              ["15267082809/155376265600", "-71443401/120774400", "730878875/902184768",
               "2285395/8070912", "1/4"], b]
    c = ["0", "1/2", "83/250", "31/50", "17/20", "1"]
    return _ark(e_rows, i_rows, b, bhat, c, 3)


def ark548() -> Tableau:
    """Kennedy & Carpenter (2003) ARK5(4)8L[2]SA, 8 stages (gamma = 41/200): 5th order,
    4th-order embedding. Source as ark324."""
    g = "41/200"
    e_rows = [[], ["41/100"], ["367902744464/2072280473677", "677623207551/8224143866563"],
              ["1268023523408/10340822734521", "0", "1029933939417/13636558850479"],
              ["14463281900351/6315353703477", "0", "66114435211212/5879490589093",
               "-54053170152839/4284798021562"],
              ["14090043504691/34967701212078", "0", "15191511035443/11219624916014",
               "-18461159152457/12425892160975", "-281667163811/9011619295870"],
              ["19230459214898/13134317526959", "0", "21275331358303/2942455364971",
               "-38145345988419/4862620318723", "-1/8", "-1/8"],
              ["-19977161125411/11928030595625", "0", "-40795976796054/6384907823539",
               "177454434618887/12078138498510", "782672205425/8267701900261",
               "-69563011059811/9646580694205", "7356628210526/4942186776405"]]
    b = ["-872700587467/9133579230613", "0", "0", "22348218063261/9555858737531",
         "-1143369518992/8141816002931", "-39379526789629/19018526304540",
         "32727382324388/42900044865799", g]
    bhat = ["-975461918565/9796059967033", "0", "0", "78070527104295/32432590147079",
            "-548382580838/3424219808633", "-33438840321285/15594753105479",
            "3629800801594/4656183773603", "4035322873751/18575991585200"]
    i_rows = [[], [g, g], ["41/400", "-567603406766/11931857230679", g],
              ["683785636431/9252920307686", "0", "-110385047103/1367015193373", g],
              ["3016520224154/10081342136671", "0", "30586259806659/12414158314087",
               "-22760509404356/11113319521817", g],
              ["218866479029/1489978393911", "0", "638256894668/5436446318841",
               "-1179710474555/5321154724896", "-60928119172/8023461067671", g],
              ["1020004230633/5715676835656", "0", "25762820946817/25263940353407",
               "-2161375909145/9755907335909", "-211217309593/5846859502534",
               "-4269925059573/7827059040749", g], b]
    c = ["0", "41/100", "2935347310677/11292855782101", "1426016391358/7196633302097",
         "92/100", "24/100", "3/5", "1"]
    return _ark(e_rows, i_rows, b, bhat, c, 4)


METHODS = {"kutta_merson": kutta_merson, "dopri5": dopri5, "bs3": bogacki_shampine, "rk4": rk4,
           "ark324": ark324, "ark436": ark436, "ark548": ark548}
ORDERS = {"kutta_merson": 4, "dopri5": 5, "bs3": 3, "rk4": 4, "ark324": 3, "ark436": 4, "ark548": 5}  # order of the propagated solution
