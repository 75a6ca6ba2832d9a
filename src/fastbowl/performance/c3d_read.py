"""Read a C3D file with ezc3d and check it against its own header before trusting it.

``ezc3d.c3d(path)`` happily reads a truncated file and returns fewer frames, and a bit flip in
the header or the data goes unnoticed. :func:`read_c3d` therefore checks, and raises
:class:`fastbowl.errors.InputError` naming the file and what is wrong when:

- the file is not a C3D (byte 2 of the header must be 0x50) or ezc3d cannot parse it;
- the file is shorter than its header and POINT/ANALOG parameters say the data block is;
- the header disagrees with the parameters (frame count, point count, rates, analog samples);
- ezc3d returned a different number of frames than the header declares;
- a coordinate or analog value is non-finite or absurd (|x| > 1e5 m, |analog| > 1e12): the
  tell-tale of a flipped exponent bit in a float data block.

A bit flip that changes a data value to another plausible value cannot be detected (C3D has no
checksum); that is said in docs/performance.md.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from fastbowl.errors import InputError

_UNIT_TO_M = {"mm": 1e-3, "cm": 1e-2, "m": 1.0, "dm": 0.1}


@dataclass
class C3DTrial:
    """The parts of a C3D file fastbowl uses, in SI units.

    Attributes:
        path: the file, as given.
        point_rate: marker frame rate (Hz).
        analog_rate: analog sample rate (Hz), 0 when there are no analog channels.
        first_frame: the header's first frame number (C3D counts from 1 in most writers).
        labels: marker labels, in file order.
        points: (n_frames, n_markers, 3) marker positions in metres, lab axes; NaN in gaps.
        residuals: (n_frames, n_markers) residuals as stored (−1 = invalid point).
        analog_labels: analog channel labels.
        analogs: (n_channels, n_samples) analog values, scaled as ezc3d scales them
            ((raw − OFFSET) × SCALE × GEN_SCALE).
        analog_units: unit string per channel.
        parameters: the ezc3d parameter dictionary (groups → parameters → {"value": ...}).
        point_unit_scale: metres per stored point unit (0.001 for "mm").
    """

    path: str
    point_rate: float
    analog_rate: float
    first_frame: int
    labels: list[str]
    points: np.ndarray
    residuals: np.ndarray
    analog_labels: list[str]
    analogs: np.ndarray
    analog_units: list[str]
    parameters: dict = field(repr=False)
    point_unit_scale: float = 1e-3

    @property
    def n_frames(self) -> int:
        return self.points.shape[0]

    @property
    def samples_per_frame(self) -> int:
        if self.analogs.shape[1] == 0 or self.point_rate <= 0:
            return 0
        return int(round(self.analog_rate / self.point_rate))

    def param(self, group: str, name: str, default=None):
        """A parameter's value, or ``default`` when the group or parameter is absent."""
        grp = self.parameters.get(group)
        if grp is None or name not in grp:
            return default
        return grp[name]["value"]


def _param_scalar(params, group, name, default=None):
    try:
        v = params[group][name]["value"]
    except KeyError:
        return default
    arr = np.atleast_1d(np.asarray(v))
    if arr.size == 0:
        return default
    return arr.ravel()[0]


def read_c3d(path: str | os.PathLike) -> C3DTrial:
    """Read and validate a C3D file; raise :class:`InputError` on anything suspicious."""
    import ezc3d  # heavy; imported here so `fastbowl --help` stays fast

    src = str(path)
    p = Path(path)
    if not p.is_file():
        raise InputError(src, None, "no such file")
    size = p.stat().st_size
    with open(p, "rb") as fh:
        head = fh.read(512)
    if len(head) < 512 or head[1] != 0x50:
        raise InputError(src, "header", "not a C3D file (byte 2 of the header is not 0x50)")
    try:
        c = ezc3d.c3d(src)
    except Exception as exc:  # ezc3d raises RuntimeError/IOError with C++ messages
        raise InputError(src, None, f"ezc3d cannot read the file: {exc}") from None

    h = c["header"]
    params = c["parameters"]
    n_frames_hdr = int(h["points"]["last_frame"]) - int(h["points"]["first_frame"]) + 1
    n_points = int(h["points"]["size"])
    n_analog = int(h["analogs"]["size"])
    point_rate = float(h["points"]["frame_rate"])
    analog_rate = float(h["analogs"]["frame_rate"]) if n_analog else 0.0

    # --- header against parameters ---
    used = _param_scalar(params, "POINT", "USED", 0)
    if int(used) != n_points:
        raise InputError(src, "POINT:USED", f"parameter says {int(used)} markers, header says {n_points}")
    rate_p = _param_scalar(params, "POINT", "RATE", None)
    if rate_p is None or not np.isfinite(rate_p) or rate_p <= 0:
        raise InputError(src, "POINT:RATE", f"invalid point rate {rate_p}")
    if abs(float(rate_p) - point_rate) > 1e-3 * point_rate:
        raise InputError(src, "POINT:RATE", f"parameter {float(rate_p)} Hz disagrees with header {point_rate} Hz")
    frames_p = _param_scalar(params, "POINT", "FRAMES", None)
    if frames_p is not None and int(frames_p) < 65535 and int(frames_p) != n_frames_hdr:
        raise InputError(src, "POINT:FRAMES",
                         f"parameter says {int(frames_p)} frames, header first/last frame say {n_frames_hdr}")
    if n_frames_hdr <= 0:
        raise InputError(src, "header", f"no frames (first {h['points']['first_frame']}, last {h['points']['last_frame']})")
    if n_analog:
        a_used = int(_param_scalar(params, "ANALOG", "USED", 0))
        if a_used != n_analog:
            raise InputError(src, "ANALOG:USED", f"parameter says {a_used} channels, header says {n_analog}")
        a_rate = _param_scalar(params, "ANALOG", "RATE", None)
        if a_rate is None or abs(float(a_rate) - analog_rate) > 1e-3 * analog_rate:
            raise InputError(src, "ANALOG:RATE", f"parameter {a_rate} Hz disagrees with header {analog_rate} Hz")
        ratio = analog_rate / point_rate
        if abs(ratio - round(ratio)) > 1e-6 or round(ratio) < 1:
            raise InputError(src, "ANALOG:RATE",
                             f"analog rate {analog_rate} Hz is not a whole multiple of the point rate {point_rate} Hz")

    # --- data block length against the file size ---
    data_start = int(_param_scalar(params, "POINT", "DATA_START", 0))
    scale = float(_param_scalar(params, "POINT", "SCALE", -1.0))
    word = 4 if scale < 0 else 2
    spf = int(round(analog_rate / point_rate)) if n_analog else 0
    frame_bytes = word * (4 * n_points + spf * n_analog)
    expected = (data_start - 1) * 512 + n_frames_hdr * frame_bytes
    if data_start < 2:
        raise InputError(src, "POINT:DATA_START", f"invalid data start block {data_start}")
    if size < expected:
        got = max(0, (size - (data_start - 1) * 512) // frame_bytes) if frame_bytes else 0
        raise InputError(src, "data", f"truncated: header declares {n_frames_hdr} frames "
                         f"({expected} bytes) but the file has {size} bytes (about {got} whole frames)")

    pts = np.asarray(c["data"]["points"], dtype=float)  # (4, n_markers, n_frames)
    if pts.shape[2] != n_frames_hdr:
        raise InputError(src, "data", f"ezc3d returned {pts.shape[2]} frames, header declares {n_frames_hdr}")
    res = np.asarray(c["data"]["meta_points"]["residuals"], dtype=float)[0].T
    an = np.asarray(c["data"]["analogs"], dtype=float)
    analogs = an[0] if an.size else np.zeros((0, 0))
    if n_analog and analogs.shape[1] != n_frames_hdr * spf:
        raise InputError(src, "data", f"ezc3d returned {analogs.shape[1]} analog samples, "
                         f"expected {n_frames_hdr * spf}")

    units = params["POINT"].get("UNITS", {}).get("value", ["mm"]) if "POINT" in params else ["mm"]
    unit = (units[0] if len(units) else "mm").strip().lower()
    if unit not in _UNIT_TO_M:
        raise InputError(src, "POINT:UNITS", f"unknown length unit {unit!r} (expected mm, cm or m)")
    k = _UNIT_TO_M[unit]
    xyz = np.transpose(pts[:3], (2, 1, 0)) * k  # (n_frames, n_markers, 3)

    finite = xyz[np.isfinite(xyz)]
    if finite.size and np.max(np.abs(finite)) > 1e5:
        raise InputError(src, "data", "a marker coordinate exceeds 100 km: the data block is corrupt "
                         "(for example a flipped bit)")
    if analogs.size:
        if not np.all(np.isfinite(analogs)):
            raise InputError(src, "data", "non-finite analog values: the data block is corrupt")
        if np.max(np.abs(analogs)) > 1e12:
            raise InputError(src, "data", "an analog value exceeds 1e12: the data block is corrupt")

    labels = [str(s).strip() for s in params["POINT"]["LABELS"]["value"]][:n_points]
    a_labels = [str(s).strip() for s in params["ANALOG"]["LABELS"]["value"]][:n_analog] if n_analog else []
    a_units = list(params["ANALOG"].get("UNITS", {}).get("value", [])) if n_analog else []
    return C3DTrial(path=src, point_rate=point_rate, analog_rate=analog_rate,
                    first_frame=int(h["points"]["first_frame"]), labels=labels, points=xyz,
                    residuals=res, analog_labels=a_labels, analogs=analogs,
                    analog_units=[str(u).strip() for u in a_units], parameters=params,
                    point_unit_scale=k)
