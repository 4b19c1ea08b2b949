"""The tool's version (what ``pyproject.toml`` reads, what run folders and resume digests record),
and the provenance every summary records: the versions a result was made with, and when.

Versions are read from the installed distributions' metadata (:mod:`importlib.metadata`), so
nothing is imported for them; a distribution that is not installed is left out.
"""

from __future__ import annotations

import datetime
import functools
import platform
from importlib import metadata
from pathlib import Path

__version__ = "0.1.0"

__all__ = ["__version__", "RECORDED", "versions", "provenance", "host", "git_commit", "ISA_FLAGS"]

#: the distributions whose versions every result records, besides the plant's simulators
RECORDED = ("numpy", "numba")
#: the simulators a host record names whatever the plant (their libm calls decide JSBSim's last digits)
HOST_SIMULATORS = ("jsbsim",)
#: the CPU features that change floating-point results: numba compiles for the host CPU, and with
#: FMA or wider vectors a sum or a product-and-add rounds differently (x86 names; others: none)
ISA_FLAGS = ("sse4_2", "avx", "avx2", "fma", "avx512f")


def versions(simulators: tuple[str, ...] | list[str] = ()) -> dict[str, str]:
    """{name: version}: ``ailc``, ``python``, the :data:`RECORDED` distributions and those of
    ``simulators`` (a plant's :attr:`~ailc.plants.base.Plant.simulators`) that are installed."""
    out = {"ailc": __version__, "python": platform.python_version()}
    for name in (*RECORDED, *simulators):
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            pass
    return out


def provenance(simulators: tuple[str, ...] | list[str] = (), *, dated: bool = True) -> dict[str, str]:
    """What a summary records under ``provenance``: :func:`versions` and (``dated``) ``date``, the
    time it was written (UTC, ISO 8601, to the second). Kept out of the data files (trials.csv,
    traces, sweep.csv), which stay byte-identical for equal campaigns; a document promised
    byte-identical whatever the runner (compare's, baselines') records the versions alone, the
    dates being in its run folders' summaries."""
    if not dated:
        return versions(simulators)
    now = datetime.datetime.now(datetime.timezone.utc).replace(microsecond=0)
    return {**versions(simulators), "date": now.isoformat()}


@functools.lru_cache(maxsize=1)
def _cpu() -> tuple[str, tuple[str, ...]]:
    """(the CPU model, e.g. "AMD EPYC"; the :data:`ISA_FLAGS` it has) from /proc/cpuinfo when
    there is one (the first CPU's lines), else ("", ())."""
    try:
        with open("/proc/cpuinfo", encoding="utf-8", errors="replace") as f:
            text = f.read(1 << 16)
    except OSError:
        return "", ()
    model, flags = "", ()  # type: tuple[str, tuple[str, ...]]
    for line in text.splitlines():
        key, _, value = (part.strip() for part in line.partition(":"))
        if key in ("model name", "Model", "CPU part") and not model:
            model = " ".join(value.split())[:80]
        elif key in ("flags", "Features") and not flags:
            flags = tuple(f for f in ISA_FLAGS if f in set(value.split()))
    return model, flags


def git_commit(package: Path | None = None) -> str | None:
    """The commit of the git checkout the package runs from (None: not a checkout, or unreadable),
    read from ``.git`` without running git: HEAD, a branch's ref file or packed-refs (a worktree's
    ``.git`` file points to its own folder, whose ``commondir`` holds the refs). Uncommitted
    changes are not seen."""
    root = (package or Path(__file__).resolve().parents[1]).parent
    try:
        git = root / ".git"
        if git.is_file():
            git = (root / git.read_text(encoding="utf-8").split("gitdir:", 1)[1].strip()).resolve()
        head = (git / "HEAD").read_text(encoding="utf-8").strip()
        if not head.startswith("ref:"):
            return head if len(head) == 40 else None
        ref = head[4:].strip()
        common = git / (git / "commondir").read_text().strip() if (git / "commondir").is_file() else git
        for base in (git, common):
            if (base / ref).is_file():
                return (base / ref).read_text(encoding="utf-8").strip()
        for line in (common / "packed-refs").read_text(encoding="utf-8").splitlines():
            if line.endswith(" " + ref):
                return line.split()[0]
    except (OSError, ValueError, IndexError):
        return None
    return None


def host() -> dict:
    """What decides a result's last bits, as ``run.json`` records it: the machine
    (platform.machine()), the CPU model and its :data:`ISA_FLAGS`, the C library (its libm;
    platform.libc_ver()), the versions (:func:`versions`, with jsbsim's) and the commit of the git
    checkout the package runs from (None: an installed package). Two results with equal records
    are bit-identical (:mod:`ailc.flying.sameness`)."""
    cpu, isa = _cpu()
    libc, libc_version = platform.libc_ver()
    return {
        "machine": platform.machine(),
        "cpu": cpu,
        "isa": list(isa),
        "libc": f"{libc} {libc_version}".strip(),
        "system": platform.system(),
        "versions": versions(HOST_SIMULATORS),
        "commit": git_commit(),
    }
