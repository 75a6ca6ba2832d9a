"""Names and orders shared by the kernels and the builders (no numba, no numpy)."""

#: Anatomical angles in ``ang`` (float64[13]); the Autolev code names are in ANGLE_CODES.
ANGLES = ("front_mtp", "front_ankle", "front_knee", "front_hip", "back_hip", "front_shoulder",
          "bowling_shoulder", "bowling_elbow", "bowling_wrist", "back_mtp", "back_ankle",
          "back_knee", "front_elbow")
ANGLE_CODES = ("AABF", "ABCF", "ACDF", "ADRF", "AKRF", "AFSE", "AHSE", "AIHF", "AJIF",
               "-", "-", "-", "-")

#: Generalised coordinates of ``tau_out`` (float64[9]) and their joints.
TAU_COORDS = ("q21", "q22", "q23", "q24", "q25", "q26", "q27", "q28", "q29")
TAU_JOINTS = ("front_mtp", "front_ankle", "front_knee", "front_hip", "back_hip", "front_shoulder",
              "bowling_wrist", "bowling_elbow", "bowling_shoulder")

#: The 12 generators with a series elastic component (order of theta_cc, dcc_out, gen/act rows).
GENERATORS = (
    "front_ankle_dorsiflexion", "front_ankle_plantarflexion",
    "front_knee_flexion", "front_knee_extension",
    "front_hip_flexion", "front_hip_extension",
    "back_hip_flexion", "back_hip_extension",
    "front_shoulder_flexion", "front_shoulder_extension",
    "bowling_wrist_flexion", "bowling_wrist_extension",
)
#: Rows of ``gen`` and ``act``: the 12 generators, then the bowling shoulder extensor (row 12).
ACTIONS = GENERATORS + ("bowling_shoulder_extension",)
N_SEC = 12
BOWLING_SHOULDER = 12
