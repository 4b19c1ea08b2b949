"""Plants and controllers by name: the entry-point groups ``ailc.plants`` and ``ailc.controllers``.

A plant or controller class is found by the name a scenario gives (``plant.type``,
``controller.type``) and imported only then, so that ``ailc`` never imports
``jsbsim_bridge`` (or jsbsim) unless a scenario asks for it. A third-party package adds its
own by declaring an entry point in the same group.
"""

from __future__ import annotations

import functools
from importlib.metadata import entry_points

from ailc.core.errors import ScenarioError

__all__ = [
    "PLANT_GROUP",
    "CONTROLLER_GROUP",
    "plant_class",
    "controller_class",
    "names",
    "profile_plant",
    "plant_simulators",
]

PLANT_GROUP = "ailc.plants"
CONTROLLER_GROUP = "ailc.controllers"


@functools.lru_cache(maxsize=None)
def _entry_points(group: str) -> dict:
    return {ep.name: ep for ep in entry_points(group=group)}


def names(group: str) -> list[str]:
    """The names registered in ``group``, sorted."""
    return sorted(_entry_points(group))


def _load(group: str, name: str, key: str, what: str):
    eps = _entry_points(group)
    if name not in eps:
        raise ScenarioError(key, f"unknown {what} {name!r} (installed: {', '.join(sorted(eps)) or 'none'})")
    try:
        return eps[name].load()
    except ImportError as err:  # e.g. jsbsim missing
        raise ScenarioError(key, f"{what} {name!r} cannot be loaded: {err}") from None


def plant_class(name: str):
    """The Plant class registered under ``name`` (``plant.type``)."""
    return _load(PLANT_GROUP, name, "plant.type", "plant")


def controller_class(name: str):
    """The Controller class registered under ``name`` (``controller.type``)."""
    return _load(CONTROLLER_GROUP, name, "controller.type", "controller")


def profile_plant():
    """The registered plant class that flies aircraft profiles (the one with a ``profile_key``)."""
    for name in names(PLANT_GROUP):
        cls = plant_class(name)
        if getattr(cls, "profile_key", None):
            return cls
    raise ScenarioError("plant.type", "no installed plant flies aircraft profiles (install jsbsim_bridge)")


def plant_simulators(kinds) -> tuple[str, ...]:
    """The simulators (:attr:`ailc.plants.base.Plant.simulators`) of the registered plant classes
    ``kinds`` (``plant.type`` names), each once, in order: the distributions whose versions a
    result of those plants records."""
    out: list[str] = []
    for kind in kinds:
        out += [s for s in plant_class(kind).simulators if s not in out]
    return tuple(out)
