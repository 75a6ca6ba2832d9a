"""``fastbowl c3d-info``: a JSON-able summary of a validated C3D file."""

from __future__ import annotations

import numpy as np

from fastbowl.performance.c3d_read import C3DTrial, read_c3d
from fastbowl.performance.forceplates import (CONTACT_THRESHOLD_N, contact_onset, first_above,
                                              noise_floor, plate_forces)


def c3d_info(path: str, threshold: float = CONTACT_THRESHOLD_N) -> dict:
    """Summary of a C3D file: rates, frames, labels, force plates and first loaded frame.

    ``first_frame`` is ezc3d's header value (0-based: the file's 1-based first frame minus 1).
    Per plate, ``contact_frame_index`` is the 0-based point frame containing the first analog
    sample whose vertical force exceeds ``threshold`` (N), or None if it never does;
    ``noise_floor`` and ``process_contact_analog_sample`` are what ``fastbowl process`` uses
    (the threshold from the noise floor before contact, docs/performance.md).
    """
    trial: C3DTrial = read_c3d(path)
    plates = plate_forces(trial)
    spf = max(trial.samples_per_frame, 1)
    plate_info = []
    for pf in plates:
        v = pf.vertical
        j = first_above(v, threshold)
        floor = noise_floor(v, trial.analog_rate)
        plate_info.append({
            "index": pf.index + 1,
            "type": pf.type,
            "peak_vertical_force_N": float(np.max(v)) if v.size else None,
            "contact_analog_sample": j,
            "contact_frame_index": None if j is None else j // spf,
            "contact_frame": None if j is None else trial.first_frame + j // spf,
            "contact_time_s": None if j is None else j / trial.analog_rate,
            "sign_flipped": pf.flipped,
            "noise_floor": {"baseline_N": floor.baseline, "sd_N": floor.sd, "samples": floor.samples,
                            "threshold_N": floor.threshold},
            "process_contact_analog_sample": contact_onset(v, floor),
        })
    fp_types = trial.param("FORCE_PLATFORM", "TYPE")
    types = [int(t) for t in np.atleast_1d(fp_types)] if fp_types is not None and np.size(fp_types) else []
    return {
        "file": str(path),
        "point_rate_hz": trial.point_rate,
        "analog_rate_hz": trial.analog_rate,
        "n_frames": trial.n_frames,
        "first_frame": trial.first_frame,
        "n_markers": len(trial.labels),
        "marker_labels": trial.labels,
        "n_analog_channels": len(trial.analog_labels),
        "analog_labels": trial.analog_labels,
        "force_plates": {"count": len(plates), "types": types[: len(plates)], "plates": plate_info},
        "contact_threshold_N": threshold,
        "warnings": trial.warnings,
    }
