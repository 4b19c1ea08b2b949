"""What the commands take, checked once for the command line and for Python alike: a scenario (a
:class:`~ailc.scenario.file.Scenario`, a file, or a shipped scenario's name) with ``trials`` and
dotted-key ``overrides``, the counts every command checks the same way (trials, workers), and
where a command writes (:data:`AUTO`: the folder the command line writes by default), and the
aircraft a command that builds a plant alone is given (:class:`Target`: a profile or a scenario).

The messages are the command line's (``--trials: must be >= 1, got 0``): a keyword of a command's
function is its option.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence, TypeAlias

from ailc.core.catalog import find_scenario, is_name, shipped
from ailc.core.errors import AILCError, ScenarioError
from ailc.core.fileio import read_yaml
from ailc.core.registry import plant_class, profile_plant
from ailc.core.schema import LIMITS
from ailc.flying.assembly import build_plant
from ailc.flying.store import LOCK, read_marker
from ailc.scenario.file import Scenario, folder_name, load_scenario

__all__ = [
    "AUTO",
    "DEFAULT",
    "Out",
    "load",
    "load_file",
    "scenario_and_text",
    "check_trials",
    "check_workers",
    "with_trials",
    "output_folder",
    "named_folder",
    "path_arg",
    "list_text",
]


class _Auto:
    """The type of :data:`AUTO` (and of :data:`DEFAULT`, a kind of it)."""

    _instance = None

    def __new__(cls):
        if cls._instance is None:
            cls._instance = super().__new__(cls)
        return cls._instance

    def __repr__(self) -> str:
        return "ailc.AUTO"


class _Default(_Auto):
    """The type of :data:`DEFAULT`."""

    _instance = None

    def __repr__(self) -> str:
        return "ailc.commands.inputs.DEFAULT"


#: ``out=AUTO`` (Python): a fresh folder named as the command line's default (a scenario's
#: ``output`` key for ``run``, ``runs/<command>_<name>`` for the others, relative to the working
#: directory), numbered ``-2``, ``-3``, ... when that one is taken (exists and is not empty), so
#: that a notebook cell run again writes a new folder and never replaces or refuses the last one
AUTO = _Auto()
#: the command line's default folder as it is (what ``--out`` omitted means): an empty or new
#: folder, or a folder of the command's own kind, replaced as a whole; anything else refused
DEFAULT = _Default()

#: what a command's ``out`` takes: a folder (or file), :data:`AUTO`, or None (in memory)
Out: TypeAlias = str | Path | _Auto | None


def check_trials(trials: int) -> None:
    """``--trials``: a count of trials within the limit."""
    lim = LIMITS["trials"]
    if isinstance(trials, bool) or not isinstance(trials, int):
        raise AILCError(f"--trials: a whole number of trials, got {trials!r}")
    if trials < 1:
        raise AILCError(f"--trials: must be >= 1, got {trials}")
    if trials > lim.most:
        raise AILCError(f"--trials: must be <= {lim.most:g}, got {trials} ({lim.why})")


def check_workers(workers: int | None) -> None:
    """``--workers``: at least one."""
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int)):
        raise AILCError(f"--workers: a whole number of processes, got {workers!r}")
    if workers is not None and workers < 1:
        raise AILCError(f"--workers: must be >= 1, got {workers}")


def with_trials(scenario: Scenario, trials: int | None) -> Scenario:
    """The scenario with ``--trials`` applied (if given)."""
    if trials is None:
        return scenario
    check_trials(trials)
    return scenario.with_overrides({"trials": trials})


def load_file(path: Path) -> Scenario:
    """The scenario file ``path``; a run folder's own ``scenario.yaml`` is read with the
    original's folder, as ``--resume`` reads it."""
    base = None
    if path.name == "scenario.yaml":
        try:
            marker = read_marker(path.parent) or {}
        except AILCError:
            marker = {}
        if marker.get("kind") == "run" and isinstance(marker.get("base_dir"), str):
            base = Path(marker["base_dir"])
    return load_scenario(path, base)


def load(
    scenario: Scenario | str | Path, *, trials: int | None = None, overrides: dict[str, Any] | None = None
) -> Scenario:
    """A scenario: a :class:`Scenario` as it is, a file, or the name of a shipped scenario
    (``ailc list``), with ``overrides`` (dotted keys: ``{"plant.params.M_delta": 2.0}``) and then
    ``trials`` applied and validated."""
    if overrides is not None and not isinstance(overrides, dict):
        raise AILCError(f"overrides: a mapping of dotted keys to values, got {type(overrides).__name__}")
    bad = next((k for k in overrides or () if not isinstance(k, str) or not all(k.split("."))), None)
    if bad is not None:
        raise AILCError(f"overrides: a key is a dotted name such as plant.params.M_delta, got {bad!r}")
    s = scenario if isinstance(scenario, Scenario) else load_file(find_scenario(str(scenario)))
    if overrides:
        s = s.with_overrides(dict(overrides))
    return with_trials(s, trials)


def scenario_and_text(
    scenario: Scenario | str | Path, trials: int | None = None, overrides: dict[str, Any] | None = None
) -> tuple[Scenario, bytes | None]:
    """(:func:`load`'s scenario, the bytes of the file it was read from) for a command that copies
    its scenario file into its folder: the file's own bytes when it is read from a file without
    overrides (``trials`` go to the folder's marker), else None (the folder then holds the
    normalised mapping, which reads the same from any folder)."""
    s = load(scenario, trials=trials, overrides=overrides)
    if isinstance(scenario, Scenario) or overrides:
        return s, None
    return s, Path(s.source).read_bytes()


def path_arg(option: str, value: object) -> Path:
    """A path a command is given (``--resume``, ``--out``, a folder to read): a str or a Path, not
    blank; anything else refused in one line naming ``option``."""
    if isinstance(value, bool) or not isinstance(value, (str, os.PathLike)):
        raise AILCError(f"{option}: a path (a str or a Path), got {type(value).__name__}")
    if not str(value).strip():
        raise AILCError(f"{option}: must not be empty")
    return Path(value)


def named_folder(command: str, name: str) -> str:
    """The default output folder a command derives from a name: ``runs/<command>_<name>`` (``runs/<name>``
    for ``command`` ""), the name refused in one line unless it is one folder name
    (:func:`ailc.scenario.file.folder_name`: no path separator, no leading dot, no control character),
    so that no name writes outside ``runs/``."""
    folder = f"{command}_{name}" if command else name
    try:
        folder_name("name", folder)
    except ScenarioError as err:
        raise AILCError(f"the default output folder runs/{folder} {err.message}: give --out") from None
    return f"runs/{folder}"


def fresh_folder(default: Path) -> Path:
    """``default`` if it is free (does not exist, or is an empty folder: a lock file aside), else
    the first free of ``default-2``, ``default-3``, ... (what :data:`AUTO` writes)."""

    def free(p: Path) -> bool:
        if not os.path.lexists(p):
            return True
        try:
            return p.is_dir() and not p.is_symlink() and all(e == LOCK for e in os.listdir(p))
        except OSError:
            return False

    if free(default):
        return default
    for k in range(2, 10_000):
        candidate = default.with_name(f"{default.name}-{k}")
        if free(candidate):
            return candidate
    raise AILCError(f"{default}: it and {default.name}-2 ... {default.name}-9999 are all taken; give out=")


def output_folder(out: Out, default: str | Path) -> Path | None:
    """Where a command writes: ``out`` as given, ``default`` for :data:`AUTO` (:func:`named_folder`, or
    a scenario's ``output`` key), None (in memory) for None; an empty path is refused."""
    if out is None:
        return None
    if isinstance(out, _Default):  # the command line's default, as it is
        return Path(default)
    if isinstance(out, _Auto):  # AUTO: the default, or the first free one numbered after it
        return fresh_folder(Path(default))
    if not isinstance(out, (str, os.PathLike)):
        raise AILCError(f"--out: a folder (a path), ailc.AUTO or None, got {type(out).__name__}")
    return path_arg("--out", out)


@dataclass
class Target:
    """What ``ailc identify``, ``ailc init``, ``ailc trim`` and ``ailc envelope`` are given: the
    scenario's ``plant`` section (with ``type``; paths absolute), the sample period (s), and the
    scenario it came from (None for an aircraft profile)."""

    plant: dict
    dt: float
    source: str
    scenario: Scenario | None = None

    def build(self):
        """The plant (trimmed, for JSBSim)."""
        if self.scenario is not None:
            return build_plant(self.scenario, None)
        cfg = {k: v for k, v in self.plant.items() if k != "type"}
        return plant_class(self.plant["type"]).from_config(
            cfg, dt=self.dt, T=None, run_dir=None, source=self.source
        )


def _profile_target(profile: str, source: str) -> Target:
    """The target of an aircraft profile (a shipped name or a file's absolute path): the plant that
    flies profiles (:func:`ailc.core.registry.profile_plant`), at its default sample period."""
    cls = profile_plant()
    return Target({"type": cls.kind, cls.profile_key: profile}, cls.default_dt, source)


def resolve_target(target: str) -> Target:
    """An aircraft profile (a shipped profile's name, or a YAML file with ``model:``) or a
    scenario (a file, or a shipped scenario's name)."""

    if is_name(target) and target in shipped("aircraft"):
        return _profile_target(target, target)
    if is_name(target) and target not in shipped("scenarios") and not Path(target).exists():
        raise AILCError(
            f"{target}: no shipped aircraft profile of that name (shipped: "
            f"{', '.join(shipped('aircraft'))}), and no file or shipped scenario either"
        )
    path = find_scenario(target) if is_name(target) else Path(target)
    raw = read_yaml(path, "")
    if isinstance(raw, dict) and "model" in raw and "plant" not in raw:
        return _profile_target(os.path.abspath(path), str(path))
    s = load_scenario(path)
    return Target(dict(s.plant), s.dt, str(path), s)


def target_of(target: Scenario | str | Path, command: str = "ailc identify") -> Target:
    """:func:`resolve_target`, or a :class:`Scenario` as it is (its plant, at its sample period);
    anything else is refused naming ``command``."""
    if isinstance(target, Scenario):
        return Target(dict(target.plant), target.dt, target.source or target.name, target)
    if not isinstance(target, (str, Path)):
        raise AILCError(
            f"{command}: a target is an aircraft profile or a scenario (a name, a file or a Scenario), "
            f"got {type(target).__name__}"
        )
    return resolve_target(str(target))


def list_text(value: str | Sequence[float] | None) -> str | None:
    """A list option given as numbers (``[1, 10, 50]``) written as the command line's LIST text
    (``1,10,50``), so that it is read and checked by the one parser (:mod:`ailc.core.cmdargs`),
    with the command line's messages; text (a LIST or RANGE ``1:400:100``) and None as they are."""
    if value is None or isinstance(value, str):
        return value
    try:
        return ",".join(str(v) for v in value)
    except TypeError:  # one number
        return str(value)
