"""The tool's version (what ``pyproject.toml`` reads, what run folders and resume digests record),
and the provenance every summary records: the versions a result was made with, and when.

Versions are read from the installed distributions' metadata (:mod:`importlib.metadata`), so
nothing is imported for them; a distribution that is not installed is left out.
"""

from __future__ import annotations

import datetime
import platform
from importlib import metadata

__version__ = "0.1.0"

__all__ = ["__version__", "RECORDED", "versions", "provenance"]

#: the distributions whose versions every result records, besides the plant's simulators
RECORDED = ("numpy", "numba")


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
