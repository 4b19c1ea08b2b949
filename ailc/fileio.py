"""Atomic, deterministic file writing: a reader never sees half a file, and the same data
always gives the same bytes (NPZ archives carry no timestamps).

Atomic means against a killed process (write a temporary file, then rename), which is what
resuming needs; files are not fsync'ed (a campaign checkpoints after every trial, and an
fsync each time would cost more than short trials do), so a power cut may lose the last
checkpoints.
"""

from __future__ import annotations

import csv
import io
import json
import os
import shutil
import tempfile
import zipfile
from pathlib import Path

import numpy as np

from .errors import AILCError

__all__ = ["write_bytes", "write_text", "write_json", "write_npz", "read_npz", "write_csv", "csv_lines",
           "prepare_folder"]

_EPOCH = (1980, 1, 1, 0, 0, 0)


def _file_mode() -> int:
    """Permissions of a newly created file under the current umask (mkstemp would give 0600)."""
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


_MODE = _file_mode()


def prepare_folder(folder: str | Path, outputs: tuple[str, ...], patterns: tuple[str, ...] = ()) -> bool:
    """Create ``folder``, or remove a previous run's ``outputs`` (files or folders) and the
    files matching ``patterns`` from it (nothing else). Returns True if it was created."""
    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise AILCError(f"{folder}: exists and is not a folder")
    created = not folder.exists()
    folder.mkdir(parents=True, exist_ok=True)
    for name in outputs:
        p = folder / name
        if p.is_dir():
            shutil.rmtree(p)
        elif p.exists():
            p.unlink()
    for pattern in patterns:
        for p in folder.glob(pattern):
            p.unlink()
    return created


def write_bytes(path: str | Path, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically (temporary file in the same folder, then rename)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.chmod(tmp, _MODE)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise


def write_text(path: str | Path, text: str) -> None:
    write_bytes(path, text.encode())


def write_json(path: str | Path, obj) -> None:
    write_text(path, json.dumps(obj, indent=2, sort_keys=True, allow_nan=True) + "\n")


def write_npz(path: str | Path, arrays: dict[str, np.ndarray]) -> None:
    """Save arrays as an uncompressed NPZ with fixed timestamps (byte-identical for equal data)."""
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", compression=zipfile.ZIP_STORED) as zf:
        for name in sorted(arrays):
            member = io.BytesIO()
            np.lib.format.write_array(member, np.asarray(arrays[name]), allow_pickle=False)
            info = zipfile.ZipInfo(f"{name}.npy", date_time=_EPOCH)
            info.external_attr = 0o644 << 16
            zf.writestr(info, member.getvalue())
    write_bytes(path, buf.getvalue())


def read_npz(path: str | Path) -> dict[str, np.ndarray]:
    with np.load(path, allow_pickle=False) as z:
        return {k: z[k] for k in z.files}


def csv_lines(rows: list[list]) -> str:
    """CSV lines with floats written exactly (repr), so equal numbers give equal files."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    for row in rows:
        w.writerow([repr(v) if isinstance(v, float) else v for v in row])
    return buf.getvalue()


def write_csv(path: str | Path, columns: list[str], rows: list[list]) -> None:
    """A CSV file (header and rows, see :func:`csv_lines`), written atomically."""
    write_text(path, csv_lines([columns]) + csv_lines(rows))
