"""Output helpers shared by every command: all-or-nothing output folders, JSON, CSV, OpenSim .sto."""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import tempfile
from pathlib import Path
from typing import Iterator, Mapping, Sequence

import numpy as np


def umask() -> int:
    """The process's umask (read without changing it where Linux shows it in /proc)."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("Umask:"):
                return int(line.split()[1], 8)
    except (OSError, ValueError):
        pass
    mask = os.umask(0o022)   # elsewhere: set and restore (the only portable way to read it)
    os.umask(mask)
    return mask


def mkstemp_beside(path: str | os.PathLike, suffix: str = "") -> tuple[int, str]:
    """``tempfile.mkstemp`` in ``path``'s folder, but with the mode a newly created file gets
    under the user's umask (mkstemp's 0600 would survive the rename into place)."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=suffix, dir=path.parent)
    os.fchmod(fd, 0o666 & ~umask())
    return fd, tmp


@contextlib.contextmanager
def atomic_output_dir(out: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary folder beside ``out``; move it to ``out`` only if the block succeeds.

    The folder gets the mode a newly created one has under the user's umask.
    On any exception the temporary folder is removed, so a failed command leaves no partial
    output. An existing ``out`` is replaced only after the new one is complete.
    """
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=out.parent))
    os.chmod(tmp, 0o777 & ~umask())   # mkdtemp's 0700 would survive the rename into place
    try:
        yield tmp
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    if out.exists():
        old = out.with_name(f".{out.name}.old")
        shutil.rmtree(old, ignore_errors=True)
        out.rename(old)
        tmp.rename(out)
        shutil.rmtree(old, ignore_errors=True)
    else:
        tmp.rename(out)


def atomic_write_text(path: str | os.PathLike, text: str) -> None:
    """Write a text file all-or-nothing (write to a temporary name, then rename); its mode is
    what the user's umask gives a new file."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = mkstemp_beside(path)
    try:
        with os.fdopen(fd, "w") as fh:
            fh.write(text)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def _jsonable(obj):
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, (np.floating,)):
        return float(obj)
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (np.bool_,)):
        return bool(obj)
    raise TypeError(f"not JSON serialisable: {type(obj)!r}")


def write_json(path: str | os.PathLike, data: Mapping) -> None:
    """Write ``data`` as indented JSON (numpy values converted); non-finite floats become null."""
    text = json.dumps(_finite(data), indent=2, default=_jsonable, allow_nan=False)
    Path(path).write_text(text + "\n")


def _finite(obj):
    if isinstance(obj, float):
        return obj if np.isfinite(obj) else None
    if isinstance(obj, Mapping):
        return {k: _finite(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_finite(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _finite(obj.tolist())
    if isinstance(obj, np.floating):
        return _finite(float(obj))
    return obj


def write_csv(path: str | os.PathLike, columns: Sequence[str], data: np.ndarray) -> None:
    """Write a table with a header row; ``data`` has shape (n_rows, len(columns))."""
    data = np.asarray(data, dtype=float)
    if data.ndim != 2 or data.shape[1] != len(columns):
        raise ValueError(f"data shape {data.shape} does not match {len(columns)} columns")
    np.savetxt(path, data, delimiter=",", header=",".join(columns), comments="", fmt="%.10g")


def write_sto(path: str | os.PathLike, name: str, columns: Sequence[str], data: np.ndarray,
              in_degrees: bool = False) -> None:
    """Write an OpenSim storage (.sto) file, version 1; the first column must be ``time``."""
    data = np.asarray(data, dtype=float)
    if not columns or columns[0] != "time":
        raise ValueError("the first column of a .sto file must be 'time'")
    header = (
        f"{name}\nversion=1\nnRows={data.shape[0]}\nnColumns={data.shape[1]}\n"
        f"inDegrees={'yes' if in_degrees else 'no'}\nendheader\n"
    )
    with open(path, "w") as fh:
        fh.write(header)
        fh.write("\t".join(columns) + "\n")
        np.savetxt(fh, data, delimiter="\t", fmt="%.10g")
