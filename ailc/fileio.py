"""Atomic, deterministic file writing: a reader never sees half a file, and the same data
always gives the same bytes (NPZ archives carry no timestamps).

Atomic means against a killed process (write a temporary file, then rename), which is what
resuming needs; files are not fsync'ed (a campaign checkpoints after every trial, and an
fsync each time would cost more than short trials do), so a power cut may lose the last
checkpoints.
"""

from __future__ import annotations

import csv
import ctypes
import errno
import fcntl
import io
import json
import os
import stat
import tempfile
import zipfile
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from .errors import AILCError

__all__ = ["write_bytes", "write_text", "write_json", "write_npz", "read_npz", "write_csv", "csv_lines",
           "check_can_write", "read_yaml", "os_message", "FolderLock", "LOCK", "exchange_folders",
           "MAX_YAML_BYTES", "MAX_YAML_VALUES"]

#: the largest YAML file read (a scenario is a few kB)
MAX_YAML_BYTES = 1 << 20
#: the most values (scalars, lists, mappings; an alias counts as what it stands for) a YAML file
#: may hold: what keeps an alias bomb (a few kB that expand to gigabytes) out
MAX_YAML_VALUES = 100_000
#: the lock file of a folder held by a command (its pid inside)
LOCK = ".ailc.lock"

_EPOCH = (1980, 1, 1, 0, 0, 0)


def _file_mode() -> int:
    """Permissions of a newly created file under the current umask (mkstemp would give 0600)."""
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


_MODE = _file_mode()


def check_can_write(path: str | Path) -> None:
    """Check, before any work, that file ``path`` can be written: not a folder, no file in its
    path, its deepest existing folder writable (a probe file is made and removed there)."""
    path = Path(path)
    if path.is_dir():
        raise AILCError(f"{path}: is a folder; give a file name")
    p = path.parent
    while not p.exists() and p != p.parent:
        p = p.parent
    if not p.is_dir():
        raise AILCError(f"{path}: {p} is a file, not a folder")
    try:
        fd, probe = tempfile.mkstemp(dir=p, prefix=".ailc-probe-")
        os.close(fd)
        os.unlink(probe)
    except OSError as err:
        raise AILCError(f"{path}: cannot write in {p}: {os_message(err)}") from None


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


# --- reading YAML safely ---------------------------------------------------------------------------

def os_message(err: OSError) -> str:
    """An OSError in a few words (no file name: the caller names it)."""
    if err.errno == errno.ELOOP:
        return "too many levels of symbolic links (a symlink loop?)"
    if err.errno == errno.ENOTDIR:
        return "a part of the path is a file, not a folder"
    return err.strerror or type(err).__name__


class _Loader(getattr(yaml, "CSafeLoader", yaml.SafeLoader)):
    """PyYAML's safe loader (its C parser, libyaml, where PyYAML was built with it: ~7x faster
    than the Python one) that refuses a key given twice in one mapping (merge keys ``<<`` aside,
    whose values explicit keys may override)."""

    def construct_mapping(self, node, deep=False):
        if isinstance(node, yaml.MappingNode):
            seen = set()
            for key_node, _ in node.value:
                if key_node.tag == "tag:yaml.org,2002:merge" or not isinstance(key_node, yaml.ScalarNode):
                    continue
                key = self.construct_object(key_node)
                if key in seen:
                    raise yaml.constructor.ConstructorError(
                        None, None, f"duplicate key {_excerpt(key)} (each key may appear once)",
                        key_node.start_mark)
                seen.add(key)
        return super().construct_mapping(node, deep=deep)


def _excerpt(v, n: int = 40) -> str:
    text = repr(v)
    return text if len(text) <= n else text[:n] + "..."


def _count_values(node, limit: int) -> None:
    """Raise ValueError when the composed document holds more than ``limit`` values, aliases
    counted as what they stand for (linear in the distinct nodes), or refers to itself."""
    sizes: dict[int, int] = {}
    busy: set[int] = set()

    def size(n) -> int:
        key = id(n)
        if key in sizes:
            return sizes[key]
        if key in busy:
            raise ValueError("an alias refers to the value that contains it")
        busy.add(key)
        total = 1
        if isinstance(n, yaml.MappingNode):
            total += sum(size(k) + size(v) for k, v in n.value)
        elif isinstance(n, yaml.SequenceNode):
            total += sum(size(v) for v in n.value)
        busy.discard(key)
        sizes[key] = min(total, limit + 1)
        if total > limit:
            raise ValueError(f"it expands to more than {limit} values (aliases count as what they "
                             "stand for; an alias bomb?)")
        return sizes[key]

    size(node)


def _decode(data: bytes) -> str:
    if data.startswith((b"\xff\xfe", b"\xfe\xff", b"\x00\x00\xfe\xff")):
        raise ValueError("it is UTF-16 or UTF-32 text; save it as UTF-8")
    nul = data.find(b"\x00")
    if nul >= 0:
        raise ValueError(f"it holds a NUL byte (offset {nul}): not a text file")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as err:
        raise ValueError(f"not UTF-8 text (byte 0x{data[err.start]:02x} at offset {err.start})") from None


def read_yaml(path: str | Path, what: str = "YAML") -> Any:
    """The content of the YAML file ``path`` (a ``what`` file), read safely: at most
    :data:`MAX_YAML_BYTES` of UTF-8 text, at most :data:`MAX_YAML_VALUES` values, no key twice
    in a mapping. Every failure is a one-line AILCError naming the file."""
    path = Path(path)
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK)      # (a FIFO would block a plain open)
        with open(fd, "rb") as f:
            if not stat.S_ISREG(os.fstat(fd).st_mode):
                raise AILCError(f"{path}: not a regular file")
            os.set_blocking(fd, True)
            data = f.read(MAX_YAML_BYTES + 1)
    except FileNotFoundError:
        raise AILCError(f"{path}: no such {what + ' ' if what else ''}file") from None
    except IsADirectoryError:
        raise AILCError(f"{path}: is a folder, not a {what + ' ' if what else ''}file") from None
    except OSError as err:
        raise AILCError(f"{path}: cannot read it: {os_message(err)}") from None
    if len(data) > MAX_YAML_BYTES:
        raise AILCError(f"{path}: larger than {MAX_YAML_BYTES} bytes, the most a {what} file may be "
                        "(a scenario is a few kB)")
    try:
        text = _decode(data)
        loader = _Loader(text)
        try:
            node = loader.get_single_node()
            if node is None:
                return None
            _count_values(node, MAX_YAML_VALUES)
            return loader.construct_document(node)
        finally:
            loader.dispose()
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        where = f" (line {mark.line + 1}, column {mark.column + 1})" if mark else ""
        problem = getattr(err, "problem", None) or getattr(err, "reason", None) or str(err)
        raise AILCError(f"{path}: not valid YAML{where}: {' '.join(str(problem).split())[:200]}") from None
    except RecursionError:
        raise AILCError(f"{path}: not valid YAML: nested too deeply") from None
    except ValueError as err:          # from _decode / _count_values, or a number of > 4300 digits
        raise AILCError(f"{path}: cannot be read as YAML: {' '.join(str(err).split())[:200]}") from None


# --- a folder held by one command ------------------------------------------------------------------

class FolderLock:
    """An exclusive lock on ``folder`` for a command's life: ``folder/.ailc.lock`` holds the pid
    and an ``fcntl.flock`` (released by the system however the process ends). A second taker
    gets a one-line AILCError naming the holder's pid. :meth:`release` removes the file."""

    def __init__(self, folder: str | Path):
        self.folder = Path(folder)
        self.fd: int | None = None
        path = self.folder / LOCK
        while True:
            try:
                fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o644)
            except OSError as err:
                raise AILCError(f"{self.folder}: cannot write in it: {os_message(err)}") from None
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                pid = os.pread(fd, 32, 0).decode(errors="replace").strip()
                os.close(fd)
                raise AILCError(f"{self.folder}: in use by another ailc command (pid {pid or 'unknown'}); "
                                "wait for it to end, or choose another folder") from None
            st = os.fstat(fd)
            try:
                now = os.stat(path)
            except FileNotFoundError:
                now = None
            if now is not None and (now.st_ino, now.st_dev) == (st.st_ino, st.st_dev):
                break
            os.close(fd)            # the holder removed the file as we opened it: take the new one
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        self.fd = fd

    def release(self, remove: bool = True) -> None:
        """Remove the lock file (if ``remove``) and release the lock. Idempotent."""
        if self.fd is None:
            return
        if remove:
            try:
                os.unlink(self.folder / LOCK)
            except OSError:
                pass
        os.close(self.fd)
        self.fd = None


_RENAME_EXCHANGE = 2


def exchange_folders(a: Path, b: Path) -> None:
    """Swap folders ``a`` and ``b`` atomically (Linux renameat2 RENAME_EXCHANGE; elsewhere
    three renames, which a kill can interrupt between them)."""
    try:
        fn = ctypes.CDLL(None, use_errno=True).renameat2
    except (AttributeError, OSError):
        fn = None
    if fn is not None:
        at_fdcwd = -100
        if fn(at_fdcwd, os.fsencode(str(a)), at_fdcwd, os.fsencode(str(b)), _RENAME_EXCHANGE) == 0:
            return
        code = ctypes.get_errno()
        if code not in (errno.ENOSYS, errno.EINVAL, errno.ENOTSUP):
            raise OSError(code, os.strerror(code), str(b))
    tmp = Path(tempfile.mkdtemp(dir=a.parent, prefix=f".{b.name}.swap-"))
    os.rmdir(tmp)
    os.rename(b, tmp)
    os.rename(a, b)
    os.rename(tmp, a)
