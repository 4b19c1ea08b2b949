"""Assembly: a scenario's plant and controller built from their registered classes
(:mod:`ailc.core.registry`), above the scenario (:mod:`ailc.scenario.file`) that only reads and validates.
Building imports no numba: the kernels are imported when a trial flies."""

from __future__ import annotations

from pathlib import Path

from ailc.core.registry import controller_class, plant_class
from ailc.plants.disturbed import wrap
from ailc.scenario.file import Scenario

__all__ = ["build_plant", "build_controller", "preflight"]


def build_plant(scenario: Scenario, run_dir: Path | None, *, disturbed: bool = True):
    """Instantiate the scenario's plant (may raise AILCError, e.g. a JSBSim trim failure),
    with the scenario's disturbances around it unless ``disturbed`` is False."""
    cfg = {k: v for k, v in scenario.plant.items() if k != "type"}
    cls = plant_class(scenario.plant_type)
    plant = cls.from_config(
        cfg, dt=scenario.dt, T=scenario.T, run_dir=run_dir, source=scenario.source or "<scenario>"
    )
    return wrap(plant, scenario.disturbances, scenario.n_samples) if disturbed else plant


def build_controller(scenario: Scenario, facts):
    """The scenario's controller for its plant (``facts``: the Assumption-3 bounds in force)."""
    cls = controller_class(scenario.controller_type)
    return cls.build(
        scenario.controller, scenario.dt, scenario.assumption3(facts), scenario.source or "<scenario>"
    )


def preflight(scenario: Scenario):
    """Every check a command makes before its first trial: the plant built (a JSBSim plant
    loaded, its properties set and trimmed), the controller resolved on it (e.g. P boxes from
    Assumption 3's bounds). Returns (plant, controller); the caller closes the plant."""
    plant = build_plant(scenario, None)
    try:
        return plant, build_controller(scenario, plant.facts())
    except BaseException:
        plant.close()
        raise
