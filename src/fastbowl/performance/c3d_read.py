"""Read a C3D file with ezc3d and check it against its own header before trusting it.

``ezc3d.c3d(path)`` happily reads a truncated file and returns fewer frames, and a bit flip in
the header or the data goes unnoticed. :func:`read_c3d` therefore checks, and raises
:class:`fastbowl.errors.InputError` naming the file and what is wrong when:

- the file is not a C3D (byte 2 of the header must be 0x50) or ezc3d cannot parse it;
- the file is shorter than its header and POINT/ANALOG parameters say the data block is
  (unless the data ends exactly on a frame boundary with nothing after it, as in the real
  Optotrak sample whose writer declared 1149 frames and wrote 29: then a warning);
- the header disagrees with the parameters (point count, rates, analog samples, data start);
  header frame words that disagree with POINT:FRAMES are only a warning, because readers
  (ezc3d included) use POINT:FRAMES and real files (the Optotrak sample) carry such headers;
- the file holds more whole frames than POINT:FRAMES declares (beyond one 512-byte block of
  padding);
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
        warnings: harmless inconsistencies found (e.g. header frame words that disagree with
            POINT:FRAMES while the file size agrees with POINT:FRAMES, as in Optotrak.c3d).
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
    warnings: list = field(default_factory=list)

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


def _raw_header(head: bytes, param_block: bytes) -> dict | None:
    """The header words fastbowl cross-checks, decoded from the file's own bytes.

    ezc3d rewrites its header view to what it managed to read (a truncated file reports fewer
    frames), so the checks need the bytes. Returns None for DEC-format files (processor type 2),
    whose floats are not IEEE; their rate and scale checks are skipped.
    """
    ptype = param_block[3] - 83 if len(param_block) >= 4 else 1
    if ptype == 2:
        order = "<"
        dec = True
    else:
        order = ">" if ptype == 3 else "<"
        dec = False
    w = np.frombuffer(head[:24], dtype=f"{order}u2")
    out = {"n_points": int(w[1]), "analog_words_per_frame": int(w[2]), "first": int(w[3]),
           "last": int(w[4]), "data_start": int(w[8]), "analog_per_frame": int(w[9])}
    if dec:
        out["scale"] = None
        out["rate"] = None
    else:
        out["scale"] = float(np.frombuffer(head[12:16], dtype=f"{order}f4")[0])
        out["rate"] = float(np.frombuffer(head[20:24], dtype=f"{order}f4")[0])
    return out


def _s8(b: int) -> int:
    return b - 256 if b > 127 else b


def _raw_parameters(raw: bytes, order: str, dec: bool) -> dict[tuple[str, str], float]:
    """First value of every numeric scalar-ish parameter, keyed (GROUP, NAME), from the bytes.

    Only what the checks need: ezc3d rewrites POINT:FRAMES in its own view to the frames it
    could read, so the declared value must come from the file. Stops quietly at anything odd.
    """
    out: dict[tuple[str, str], float] = {}
    groups: dict[int, str] = {}
    start = max(raw[0] - 1, 0) * 512
    pos = start + 4
    n_blocks = raw[start + 2] if len(raw) > start + 2 else 0
    end = min(len(raw), start + max(n_blocks, 1) * 512)
    pending = []
    while pos + 2 <= end:
        nlen = abs(_s8(raw[pos]))
        gid = _s8(raw[pos + 1])
        if nlen == 0 or pos + 2 + nlen + 2 > end:
            break
        name = raw[pos + 2:pos + 2 + nlen].decode("ascii", "replace").strip().upper()
        q = pos + 2 + nlen
        off = int(np.frombuffer(raw[q:q + 2], f"{order}i2")[0])
        if gid < 0:
            groups[-gid] = name
        elif gid > 0 and q + 4 <= end:
            typ = _s8(raw[q + 2])
            nd = raw[q + 3]
            d = q + 4 + nd
            if typ == 2 and d + 2 <= end:
                pending.append((gid, name, float(np.frombuffer(raw[d:d + 2], f"{order}u2")[0])))
            elif typ == 4 and d + 4 <= end and not dec:
                pending.append((gid, name, float(np.frombuffer(raw[d:d + 4], f"{order}f4")[0])))
        if off == 0:
            break
        pos = q + off
    for gid, name, v in pending:
        if gid in groups:
            out[(groups[gid], name)] = v
    return out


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
        fh.seek(0)
        raw_bytes = fh.read(max(head[0] - 1, 0) * 512 + 512 * 255)  # header + parameter section
    raw = _raw_header(head, raw_bytes[max(head[0] - 1, 0) * 512:])
    ptype = raw_bytes[max(head[0] - 1, 0) * 512 + 3] - 83 if len(raw_bytes) > 512 else 1
    declared = _raw_parameters(raw_bytes, ">" if ptype == 3 else "<", ptype == 2)
    try:
        c = ezc3d.c3d(src)
    except Exception as exc:  # ezc3d raises RuntimeError/IOError with C++ messages
        raise InputError(src, None, f"ezc3d cannot read the file: {exc}") from None

    h = c["header"]
    params = c["parameters"]
    n_frames_hdr = raw["last"] - raw["first"] + 1
    n_points = raw["n_points"]
    n_analog = int(h["analogs"]["size"])
    point_rate = float(h["points"]["frame_rate"])
    analog_rate = float(h["analogs"]["frame_rate"]) if n_analog else 0.0

    # --- the file's header bytes against its parameters ---
    used = _param_scalar(params, "POINT", "USED", 0)
    if int(used) != n_points:
        raise InputError(src, "POINT:USED", f"parameter says {int(used)} markers, header says {n_points}")
    rate_p = _param_scalar(params, "POINT", "RATE", None)
    if rate_p is None or not np.isfinite(rate_p) or rate_p <= 0:
        raise InputError(src, "POINT:RATE", f"invalid point rate {rate_p}")
    if raw["rate"] is not None and abs(float(rate_p) - raw["rate"]) > 1e-3 * float(rate_p):
        raise InputError(src, "POINT:RATE", f"parameter {float(rate_p)} Hz disagrees with the "
                         f"header's point rate {raw['rate']} Hz")
    point_rate = float(rate_p)
    # ezc3d rewrites POINT:FRAMES to what it read, so the declared count comes from the bytes
    frames_p = declared.get(("POINT", "FRAMES"))
    if frames_p is None or not 0 < frames_p < 65535:
        frames_p = float(n_frames_hdr)
    n_frames_par = int(frames_p)
    warnings = []
    spf = 0
    if n_analog:
        a_used = int(_param_scalar(params, "ANALOG", "USED", 0))
        if a_used != n_analog:
            raise InputError(src, "ANALOG:USED", f"parameter says {a_used} channels, header says {n_analog}")
        a_rate = _param_scalar(params, "ANALOG", "RATE", None)
        if a_rate is None or not np.isfinite(a_rate) or a_rate <= 0:
            raise InputError(src, "ANALOG:RATE", f"invalid analog rate {a_rate}")
        ratio = float(a_rate) / point_rate
        if abs(ratio - round(ratio)) > 1e-6 or round(ratio) < 1:
            raise InputError(src, "ANALOG:RATE", f"analog rate {float(a_rate)} Hz is not a whole "
                             f"multiple of the point rate {point_rate} Hz")
        spf = int(round(ratio))
        if raw["analog_per_frame"] and raw["analog_per_frame"] != spf:
            raise InputError(src, "ANALOG:RATE", f"analog rate {float(a_rate)} Hz gives {spf} samples "
                             f"per frame, the header says {raw['analog_per_frame']}")
        if raw["analog_words_per_frame"] != spf * n_analog:
            raise InputError(src, "header", f"header says {raw['analog_words_per_frame']} analog values "
                             f"per frame, parameters say {spf} x {n_analog} channels")
        analog_rate = float(a_rate)

    # --- data block length against the file size ---
    data_start = int(_param_scalar(params, "POINT", "DATA_START", 0))
    if data_start < 2 or data_start != raw["data_start"]:
        raise InputError(src, "POINT:DATA_START", f"parameter says block {data_start}, header says "
                         f"{raw['data_start']}")
    scale = raw["scale"] if raw["scale"] is not None else float(_param_scalar(params, "POINT", "SCALE", -1.0))
    word = 4 if scale < 0 else 2
    frame_bytes = word * (4 * n_points + spf * n_analog)
    in_file = max(0, size - (data_start - 1) * 512) // frame_bytes if frame_bytes else 0
    if n_frames_par == n_frames_hdr or in_file not in (n_frames_par, n_frames_hdr):
        n_frames = n_frames_par
        expected = (data_start - 1) * 512 + n_frames * frame_bytes
        exact = frame_bytes and size == (data_start - 1) * 512 + in_file * frame_bytes
        if size < expected and exact and in_file > 0:
            # the data ends exactly on a frame boundary with nothing after it: a writer that
            # declared the wrong count (the real Optotrak sample: 1149 declared, 29 written).
            # A transfer cut almost never ends so; ezc3d reads the same frames.
            warnings.append(f"the file declares {n_frames} frames but holds exactly {in_file} whole "
                            f"frames and nothing after them; {in_file} are used")
            n_frames = in_file
        elif size < expected:
            raise InputError(src, "data", f"truncated: the file declares {n_frames} frames "
                             f"({expected} bytes) but has {size} bytes ({in_file} whole frames)")
        # writers pad the data to a 512-byte block, and ezc3d adds a whole block when the frames
        # already end on one: up to 512 bytes after the last frame are padding
        if in_file > n_frames and size - expected > 512:
            raise InputError(src, "POINT:FRAMES", f"the file holds {in_file} frames but declares "
                             f"{n_frames} (header and POINT:FRAMES): a corrupt frame count?")
    else:
        # header and POINT:FRAMES disagree and the file size matches one of them: use that one
        n_frames = in_file
        other = n_frames_hdr if in_file == n_frames_par else n_frames_par
        where = "the header's first/last frame words" if other == n_frames_hdr else "POINT:FRAMES"
        warnings.append(f"{where} say {other} frames; the file size and the other count say "
                        f"{n_frames}, which is used")
    if n_frames <= 0:
        raise InputError(src, "POINT:FRAMES", "no frames")

    pts = np.asarray(c["data"]["points"], dtype=float)  # (4, n_markers, n_frames)
    if pts.shape[2] != n_frames:
        why = f" ({warnings[0]})" if warnings else ""
        raise InputError(src, "POINT:FRAMES", f"ezc3d read {pts.shape[2]} frames where the file holds "
                         f"{n_frames}: a corrupt frame count{why}")
    res = np.asarray(c["data"]["meta_points"]["residuals"], dtype=float)[0].T
    an = np.asarray(c["data"]["analogs"], dtype=float)
    analogs = an[0] if an.size else np.zeros((0, 0))
    if n_analog and analogs.shape[1] != n_frames * spf:
        raise InputError(src, "data", f"ezc3d returned {analogs.shape[1]} analog samples, "
                         f"expected {n_frames * spf}")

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
                    point_unit_scale=k, warnings=warnings)
