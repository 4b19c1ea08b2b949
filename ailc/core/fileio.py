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
import io
import json
import os
import stat
import tempfile
import time
import zipfile
from pathlib import Path
from typing import TYPE_CHECKING, Any

try:  # POSIX: flock, released by the system however the process ends
    import fcntl
except ImportError:  # (Windows: msvcrt's byte-range lock instead)
    fcntl = None  # type: ignore[assignment]  # (mypy types an import as a module, never None)
try:
    import msvcrt
except ImportError:
    msvcrt = None  # type: ignore[assignment]  # (mypy types an import as a module, never None)

import numpy as np
import yaml

from ailc.core.errors import AILCError

__all__ = [
    "write_bytes",
    "write_text",
    "write_json",
    "write_npz",
    "read_npz",
    "write_csv",
    "csv_lines",
    "check_can_write",
    "read_capped",
    "read_user_text",
    "parse_yaml",
    "read_yaml",
    "read_record",
    "Damaged",
    "os_message",
    "FolderLock",
    "LOCK",
    "exchange_folders",
    "MAX_YAML_BYTES",
    "MAX_YAML_VALUES",
    "MAX_RECORD_BYTES",
    "MAX_RESULT_BYTES",
    "read_json",
]

#: the largest YAML file read (a scenario is a few kB)
MAX_YAML_BYTES = 1 << 20
#: the largest JSON record of a folder read back (a sweep plan holds its sweep file: <= 1 MiB)
MAX_RECORD_BYTES = 4 << 20
#: the largest NPZ archive or table of results read back (a kept trace of a long trial is ~ 100 MB)
MAX_RESULT_BYTES = 1 << 30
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


def read_npz(
    path: str | Path, what: str = "NPZ archive", most: int = MAX_RESULT_BYTES
) -> dict[str, np.ndarray]:
    """The arrays of the NPZ archive ``path`` (what :func:`write_npz` writes; a ``what``), read
    safely: a regular file (not a FIFO, which would block, nor a device such as /dev/zero, which
    never ends) of at most ``most`` bytes, each member's header read and its size checked
    against the member's before its array is allocated, no pickles. :class:`Damaged` (one line
    naming the file) otherwise; a missing file is a :class:`Damaged` too."""
    path = Path(path)
    try:
        opened = _open_capped(path, what, most)
    except Damaged as err:
        if not os.path.lexists(path):
            raise
        why = str(err).removeprefix(f"{path}: ")
        raise Damaged(f"{path}: damaged ({why})") from None
    with opened as f:
        try:
            arrays = _npz_arrays(f, most)
        except Damaged as err:
            raise Damaged(f"{path}: damaged ({err}); not the {what} ailc wrote") from None
        except (
            zipfile.BadZipFile,
            ValueError,
            OSError,
            EOFError,
            KeyError,
            MemoryError,
            RuntimeError,
        ) as err:
            why = " ".join(str(err).split())[:80]
            name = type(err).__name__ + (f": {why}" if why else "")
            raise Damaged(f"{path}: damaged ({name}); not the {what} ailc wrote") from None
    return arrays


def _npz_arrays(f, most: int) -> dict[str, np.ndarray]:
    out = {}
    with zipfile.ZipFile(f) as zf:
        infos = zf.infolist()
        if sum(i.file_size for i in infos) > most:
            raise Damaged(f"its members hold more than {most} bytes")
        for info in infos:
            if not info.filename.endswith(".npy"):
                raise Damaged(f"member {info.filename[:40]!r} is not an array")
            with zf.open(info) as m:
                version = np.lib.format.read_magic(m)
                if version == (1, 0):
                    shape, fortran, dtype = np.lib.format.read_array_header_1_0(m)
                else:
                    shape, fortran, dtype = np.lib.format.read_array_header_2_0(m)
                if dtype.hasobject:
                    raise Damaged(f"member {info.filename[:40]!r} holds Python objects")
                if int(np.prod(shape, dtype=object)) * dtype.itemsize > info.file_size:
                    raise Damaged(f"member {info.filename[:40]!r} is shorter than its header says")
            with zf.open(info) as m:
                out[info.filename[: -len(".npy")]] = np.lib.format.read_array(m, allow_pickle=False)
    return out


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


if TYPE_CHECKING:  # (mypy takes no base class chosen at run time; the C one has the same methods)
    _SafeLoader = yaml.SafeLoader
else:
    _SafeLoader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


class _Loader(_SafeLoader):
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
                        None,
                        None,
                        f"duplicate key {_excerpt(key)} (each key may appear once)",
                        key_node.start_mark,
                    )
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
            raise ValueError(
                f"it expands to more than {limit} values (aliases count as what they "
                "stand for; an alias bomb?)"
            )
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


def _open_capped(path: Path, what: str, most: int):
    """The binary file ``path`` (a ``what``), open only if it is a regular file of at most
    ``most`` bytes (:func:`_open_checked`: the open does not block on a FIFO); a one-line
    :class:`Damaged` naming it otherwise."""
    f, size = _open_checked(path, what, Damaged)
    if size > most:
        f.close()
        raise Damaged(f"{path}: larger than {most} bytes, the most a {what} may be")
    return f


def _open_checked(path: Path, what: str, error: type[AILCError]):
    """The open binary file ``path`` and its size, if it is a regular file (a one-line ``error``
    otherwise: missing, a folder, a device, FIFO or socket, unreadable). The one check of
    every file the tool reads."""
    a = f"{what} " if what else ""
    try:  # (non-blocking: a FIFO would block a plain open; O_NONBLOCK is POSIX's)
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_BINARY", 0))
    except FileNotFoundError:
        raise error(f"{path}: no such {a}file") from None
    except IsADirectoryError:
        raise error(f"{path}: is a folder, not a {a}file") from None
    except OSError as err:
        raise error(f"{path}: cannot read it: {os_message(err)}") from None
    try:
        st = os.fstat(fd)
        if stat.S_ISDIR(st.st_mode):
            raise error(f"{path}: is a folder, not a {a}file")
        if not stat.S_ISREG(st.st_mode):
            raise error(f"{path}: not a regular file (a device, FIFO or socket); give a {a}file")
        if hasattr(os, "set_blocking"):
            os.set_blocking(fd, True)
    except BaseException:
        os.close(fd)
        raise
    return open(fd, "rb"), st.st_size


def read_capped(path: str | Path, what: str, most: int) -> bytes:
    """The bytes of the user's file ``path`` (a ``what`` file), at most ``most`` of them: a
    regular file (not a folder, a device such as /dev/zero, a FIFO), read no further than the
    cap. Every failure is a one-line AILCError naming the file."""
    path = Path(path)
    a = f"{what} " if what else ""
    f, _ = _open_checked(path, what, AILCError)
    with f:
        try:
            data = f.read(most + 1)
        except OSError as err:
            raise AILCError(f"{path}: cannot read it: {os_message(err)}") from None
    if len(data) > most:
        raise AILCError(f"{path}: larger than {most} bytes, the most a {a}file may be")
    return data


def read_user_text(path: str | Path, what: str = "YAML", most: int = MAX_YAML_BYTES) -> str:
    """The UTF-8 text of the user's file ``path`` (:func:`read_capped`: at most ``most`` bytes of
    a regular file); a one-line AILCError naming the file otherwise."""
    data = read_capped(path, what, most)
    try:
        return _decode(data)
    except ValueError as err:
        raise AILCError(f"{path}: cannot be read as text: {err}") from None


def parse_yaml(text: str, source: str | Path) -> Any:
    """The content of YAML ``text`` (from ``source``, which errors name), read safely: at most
    :data:`MAX_YAML_VALUES` values, no key twice in a mapping."""
    try:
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
        raise AILCError(f"{source}: not valid YAML{where}: {' '.join(str(problem).split())[:200]}") from None
    except RecursionError:
        raise AILCError(f"{source}: not valid YAML: nested too deeply") from None
    except ValueError as err:  # from _count_values, or a number of > 4300 digits
        raise AILCError(f"{source}: cannot be read as YAML: {' '.join(str(err).split())[:200]}") from None


def read_yaml(path: str | Path, what: str = "YAML") -> Any:
    """The content of the YAML file ``path`` (a ``what`` file), read safely: at most
    :data:`MAX_YAML_BYTES` of UTF-8 text of a regular file (:func:`read_user_text`), at most
    :data:`MAX_YAML_VALUES` values, no key twice in a mapping (:func:`parse_yaml`). Every failure
    is a one-line AILCError naming the file."""
    return parse_yaml(read_user_text(path, what), Path(path))


# --- reading back what a command wrote -------------------------------------------------------------


class Damaged(AILCError):
    """A file of a folder the tool reads back is missing, not a file, or not what the tool wrote."""


def _kinds(kinds) -> tuple:
    return kinds if isinstance(kinds, tuple) else (kinds,)


def _is(v, kinds: tuple) -> bool:
    """``v`` of one of ``kinds`` (int never matching a bool, float matching an int)."""
    for k in kinds:
        if k is None and v is None:
            return True
        if k is int and isinstance(v, int) and not isinstance(v, bool):
            return True
        if k is float and isinstance(v, (int, float)) and not isinstance(v, bool):
            return True
        if k not in (None, int, float) and isinstance(v, k):
            return True
    return False


def _kind_names(kinds: tuple) -> str:
    names = {
        None: "null",
        int: "an integer",
        float: "a number",
        str: "a string",
        bool: "true or false",
        dict: "a mapping",
        list: "a list",
    }
    return " or ".join(names.get(k, getattr(k, "__name__", str(k))) for k in kinds)


def read_json(path: str | Path, what: str, redo: str = "", *, most: int = MAX_RECORD_BYTES) -> Any:
    """The JSON value of the file ``path`` a command wrote (its ``what``), read safely: a regular
    file of at most ``most`` bytes (:func:`read_capped`), UTF-8 JSON. :class:`Damaged` otherwise
    (one line naming the file, what is wrong and ``redo``: what to do)."""
    path = Path(path)
    then = f"; {redo}" if redo else ""
    try:
        data = read_capped(path, what, most)
    except AILCError as err:
        raise Damaged(f"{err}{then}") from None
    try:
        return json.loads(data.decode("utf-8"))
    except (ValueError, RecursionError) as err:
        raise Damaged(f"{path}: damaged (not JSON: {type(err).__name__}){then}") from None


def read_record(
    path: str | Path,
    what: str,
    fields: dict[str, Any],
    redo: str,
    *,
    optional: dict[str, Any] | None = None,
    most: int = MAX_RECORD_BYTES,
) -> dict:
    """The JSON mapping a command wrote to ``path`` (its ``what``: "sweep plan", "case row",
    ...), read back and checked before any use: a regular file of at most ``most`` bytes, UTF-8
    JSON, a mapping that holds every key of ``fields`` (key -> a type or a tuple of types; None
    for null; int never a bool) and, where present, of ``optional``. The one loader of every
    record a folder holds. :class:`Damaged` otherwise (one line naming the file, what is wrong
    and ``redo``: what to do)."""
    path = Path(path)
    obj = read_json(path, what, redo, most=most)
    if not isinstance(obj, dict):
        raise Damaged(
            f"{path}: damaged (a {type(obj).__name__ if obj is not None else 'null'}, not the "
            f"mapping a {what} is); {redo}"
        )
    for key, kinds in {**fields, **(optional or {})}.items():
        if key not in obj:
            if key in fields:
                raise Damaged(f"{path}: damaged ({key} missing); {redo}")
            continue
        if not _is(obj[key], _kinds(kinds)):
            raise Damaged(
                f"{path}: damaged ({key} is {_shown(obj[key])}, not {_kind_names(_kinds(kinds))}); {redo}"
            )
    return obj


def _shown(v) -> str:
    text = json.dumps(v)
    return text if len(text) <= 40 else text[:40] + "..."


# --- a folder held by one command ------------------------------------------------------------------

#: where the Windows lock sits in the lock file (a byte beyond the pid, which others then still read)
_MSVCRT_AT = 1 << 20
#: how long a second taker waits for the holder's pid to appear in the lock file (s)
_PID_WAIT_S = 1.0


def _try_lock(fd: int) -> bool:
    """Take the exclusive lock of open file ``fd`` without waiting: False if another holds it.
    POSIX: ``fcntl.flock``; Windows: ``msvcrt.locking`` of one byte; elsewhere, a lock by pid
    only (held while the process named in the file lives; two commands started at the same
    instant are not told apart there)."""
    if fcntl is not None:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            return True
        except OSError:
            return False
    if msvcrt is not None:
        os.lseek(fd, _MSVCRT_AT, os.SEEK_SET)
        try:
            msvcrt.locking(fd, msvcrt.LK_NBLCK, 1)
            return True
        except OSError:
            return False
    text = _read_pid(fd)
    return not (text.isdigit() and int(text) != os.getpid() and _alive(int(text)))


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OSError):
        return True
    return True


def _read_pid(fd: int) -> str:
    os.lseek(fd, 0, os.SEEK_SET)
    return os.read(fd, 32).decode(errors="replace").strip()


class FolderLock:
    """An exclusive lock on ``folder`` for a command's life: ``folder/.ailc.lock`` holds the pid
    and the system's lock on it (:func:`_try_lock`: released by the system however the process
    ends). A second taker gets a one-line AILCError naming the holder's pid. :meth:`release`
    removes the file."""

    def __init__(self, folder: str | Path):
        self.folder = Path(folder)
        self.fd: int | None = None
        path = self.folder / LOCK
        while True:
            try:
                fd = os.open(
                    path,
                    os.O_RDWR | os.O_CREAT | getattr(os, "O_CLOEXEC", 0) | getattr(os, "O_BINARY", 0),
                    0o644,
                )
            except OSError as err:
                raise AILCError(f"{self.folder}: cannot write in it: {os_message(err)}") from None
            if not _try_lock(fd):
                pid = self._holder(fd)
                os.close(fd)
                raise AILCError(
                    f"{self.folder}: in use by another ailc command (pid {pid or 'unknown'}); "
                    "wait for it to end, or choose another folder"
                ) from None
            st = os.fstat(fd)
            try:
                now = os.stat(path)
            except FileNotFoundError:
                now = None
            if now is not None and (now.st_ino, now.st_dev) == (st.st_ino, st.st_dev):
                break
            os.close(fd)  # the holder removed the file as we opened it: take the new one
        os.ftruncate(fd, 0)
        os.lseek(fd, 0, os.SEEK_SET)
        os.write(fd, f"{os.getpid()}\n".encode())
        self.fd = fd

    @staticmethod
    def _holder(fd: int) -> str:
        """The holder's pid, waiting a moment for it (it writes it just after taking the lock)."""
        deadline = time.monotonic() + _PID_WAIT_S
        while True:
            pid = _read_pid(fd)
            if pid or time.monotonic() > deadline:
                return pid
            time.sleep(0.01)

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
