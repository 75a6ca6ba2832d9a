"""Reproduce the stand-in trunk functions of the built-in felton2014 bowler.

The thesis gives only the fit quality of its Fourier functions (Tables 5.1, 5.2), their domain
(trunk angle about 20-100 deg) and, through Appendix 9/11 and Table 9.1, the values at front foot
contact (ARE = -92.1 deg, ASE = +91.8 deg at q3 = 93.6 deg). The stand-in is a straight line in
trunk angle through those anchors to a plausible release posture (q3 = 30 deg), fitted by least
squares with the thesis's own form: a third-order Fourier series in q3 with omega = 1/rad over
20-100 deg. Run: python tools/standin_trunk_functions.py  (prints the TOML tables).
"""

import numpy as np

Q_FFC, Q_BR = 93.6, 30.0  # deg: trunk angle at front foot contact and (stand-in) at release

# name: (value at FFC, value at release, unit conversion to SI, reasoning)
LINES = {
    "pelvis_orientation": (-92.1 + 90.0, -170.0 + 90.0, np.pi / 180,
                           "pelvis line (front hip -> back hip) from 185.7 deg at FFC (side-on, pointing back) "
                           "to 200 deg at release as the pelvis turns front-on"),
    "shoulder_orientation": (91.8 - 90.0, 175.0 - 90.0, np.pi / 180,
                             "shoulder line (bowling -> front shoulder) from 1.8 deg at FFC (side-on) to -145 deg "
                             "at release: the bowling shoulder comes up and over, 2.3x the trunk's rotation"),
    "pelvis_length": (0.20, 0.12, 1.0,
                      "hip joint centres ~0.20 m apart projected side-on at FFC, shortening to 0.12 m as the "
                      "pelvis turns front-on"),
    "shoulder_length": (0.38, 0.30, 1.0,
                        "shoulder joint centres ~0.38 m apart side-on at FFC, 0.30 m projected at release"),
    "trunk_head_length": (0.909, 0.85, 1.0,
                          "0.909 m = trunk 0.650 + head 0.259 (Appendix 3) upright at FFC, 0.85 m projected at "
                          "release (side flexion)"),
    "hip_shoulder_length": (0.650, 0.60, 1.0,
                            "0.650 m = Appendix 3 trunk length (hip to shoulder level) at FFC, 0.60 m at release"),
}


def fit(f_ffc: float, f_br: float, scale: float, order: int = 3, omega: float = 1.0):
    q_deg = np.linspace(20.0, 100.0, 161)
    line = f_ffc + (f_br - f_ffc) * (Q_FFC - q_deg) / (Q_FFC - Q_BR)
    q = np.radians(q_deg)
    cols = [np.ones_like(q)]
    for n in range(1, order + 1):
        cols += [np.cos(n * omega * q), np.sin(n * omega * q)]
    coef, *_ = np.linalg.lstsq(np.stack(cols, axis=1), line * scale, rcond=None)
    resid = np.stack(cols, axis=1) @ coef - line * scale
    return coef[0], coef[1::2], coef[2::2], float(np.sqrt(np.mean(resid**2)))


if __name__ == "__main__":
    for name, (a, b, scale, why) in LINES.items():
        a0, ac, bs, rmse = fit(a, b, scale)
        print(f"[trunk_functions.{name}]")
        print(f"a0 = {float(a0)!r}")
        print(f"a = [{', '.join(repr(float(x)) for x in ac)}]")
        print(f"b = [{', '.join(repr(float(x)) for x in bs)}]")
        print("omega = 1.0")
        print(f"fit_rmse_to_stand_in_line = {rmse:.3g}")
        print("stand_in = true")
        print(f'reasoning = "{why}"')
        print()
