"""The baselines' default designs from the plant's and the reference's facts: the design basis
and each baseline's ``controller`` section beside a scenario.

:func:`design_basis` reads the facts a default design is drawn from
(:class:`~ailc.control.linear_design.Basis`): the elevator's travel from trim (the plant's u
range), the reference's peak deviation from its offset and its time scale (peak deviation /
peak |y_r_dot|), and the half-spans of the alpha_r, q_r and u_r it asks through the plant's
reduced model (:func:`ailc.advice.demand`: the one rule on what a reference asks). Each
baseline turns the basis into its section (:meth:`~ailc.control.base.Controller.baseline_section`);
the rules that turn it into weights and gains are the controllers' own and are printed beside
each value in their reports.
Units: rad, rad/s, s.
"""

from __future__ import annotations

import numpy as np

from .advice import demand, reference_samples
from .assembly import build_plant
from .control.linear_design import Basis
from .errors import AILCError
from .plants.facts import PlantFacts
from .registry import controller_class
from .scenario import Scenario

__all__ = ["plant_facts", "design_basis", "baseline_section", "FLOOR"]

#: the smallest scale a basis holds (rad, rad/s, s): a reference that asks nothing of a state
FLOOR = 1e-6


def plant_facts(scenario: Scenario) -> PlantFacts:
    """The plant's facts with its reduced model (its own parameters, or its linearisation):
    the model the model-based baselines are designed on, the bounds the AILC's are built with."""
    plant = build_plant(scenario, None)
    try:
        facts = plant.facts(linearise=True)
    finally:
        plant.close()
    if facts.model is None:
        raise AILCError(f"{scenario.source}: the plant gives no reduced model to design the baselines on")
    return facts


def design_basis(scenario: Scenario, facts: PlantFacts) -> Basis:
    """The basis of the default designs: the scenario's reference flown by the plant's reduced
    model (``facts.model``) from its initial gamma, and the plant's u range (module docstring)."""
    offset = facts.x0[0] if scenario.reference_offset_initial else scenario.reference.offset
    samples = reference_samples(scenario, offset)
    need = demand(samples, scenario.dt, facts.model)
    peak = float(np.max(np.abs(samples[:, 0] - offset)))
    rate = float(np.max(np.abs(samples[:, 1])))
    half = lambda span: max((span[1] - span[0]) / 2.0, FLOOR)  # noqa: E731
    return Basis(gamma=max(peak, FLOOR), time=max(peak / rate if rate > 0 else scenario.T, FLOOR),
                 alpha=half(need.alpha), q=half(need.q), u_ask=half(need.u),
                 u_range=tuple(float(v) for v in facts.u_range) if facts.u_range else None)


def baseline_section(scenario: Scenario, kind: str, facts: PlantFacts) -> dict:
    """The ``controller`` section of baseline ``kind`` beside ``scenario`` on the plant of
    ``facts``; AILCError (naming the scenario) when it cannot fly there."""
    try:
        return controller_class(kind).baseline_section(scenario.controller_type, scenario.raw["controller"],
                                                       facts.model, design_basis(scenario, facts))
    except AILCError as err:
        raise AILCError(f"{scenario.source}: {err}") from None

