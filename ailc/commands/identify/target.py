"""What ``ailc identify`` (and ``ailc init``, which designs from the identified model) is given: an
aircraft profile (a shipped profile's name, or a YAML file with ``model:``) or a scenario (a
:class:`~ailc.scenario.file.Scenario`, a file, or a shipped scenario's name), and the plant it
builds.

:class:`Target` and :func:`resolve_target` as :mod:`ailc.commands.init.starter` defines them (the
same code): identify's package cannot import them from there, since init builds on identify (its
starter imports this package's machinery: a cycle of imports); init can import them from here.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

from ailc.core.catalog import find_scenario, is_name, shipped
from ailc.core.errors import AILCError
from ailc.core.fileio import read_yaml
from ailc.core.registry import plant_class, profile_plant
from ailc.flying.assembly import build_plant
from ailc.scenario.file import Scenario, load_scenario

__all__ = ["Target", "resolve_target", "target_of"]


@dataclass
class Target:
    """What ``ailc init`` (and ``ailc identify``) was given: the scenario's ``plant`` section
    (with ``type``; paths absolute), the sample period (s), and the scenario it came from (None for
    an aircraft profile)."""

    plant: dict
    dt: float
    source: str
    scenario: object | None = None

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


def target_of(target: Scenario | str | Path) -> Target:
    """:func:`resolve_target`, or a :class:`Scenario` as it is (its plant, at its sample period)."""
    if isinstance(target, Scenario):
        return Target(dict(target.plant), target.dt, target.source or target.name, target)
    return resolve_target(str(target))
