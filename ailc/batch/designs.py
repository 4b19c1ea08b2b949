"""The baselines' default designs from the plant's and the reference's facts: the design basis
and each baseline's ``controller`` section beside a scenario.

:func:`design_basis` reads the facts a default design is drawn from
(:class:`~ailc.controllers.linear_design.Basis`): the elevator's travel from trim (the plant's u
range), the reference's peak deviation from its offset and its time scale (peak deviation /
peak |y_r_dot|), and the half-spans of the alpha_r, q_r and u_r it asks through the plant's
reduced model (:func:`ailc.judging.advice.demand`: the one rule on what a reference asks). Each
baseline turns the basis into its section (:meth:`~ailc.controllers.base.Controller.baseline_section`);
the rules that turn it into weights and gains are the controllers' own and are printed beside
each value in their reports.
Units: rad, rad/s, s.
"""

from __future__ import annotations

from typing import cast

import numpy as np

from ailc.controllers.linear_design import Basis
from ailc.core.errors import AILCError
from ailc.core.registry import controller_class
from ailc.flying.assembly import build_plant
from ailc.judging.advice import demand, reference_samples
from ailc.plants.facts import PlantFacts
from ailc.scenario.file import Scenario

__all__ = [
    "BASELINES",
    "plant_facts",
    "design_basis",
    "baseline_section",
    "baseline_scenarios",
    "controller_list",
    "FLOOR",
]

#: the baselines, in the report's order
BASELINES = ("ailc_no_learning", "pd_ilc", "lqr", "pid")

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
    assert facts.model is not None  # (the facts of plant_facts, which has a model)
    need = demand(samples, scenario.dt, facts.model)
    peak = float(np.max(np.abs(samples[:, 0] - offset)))
    rate = float(np.max(np.abs(samples[:, 1])))
    half = lambda span: max((span[1] - span[0]) / 2.0, FLOOR)  # noqa: E731
    return Basis(
        gamma=max(peak, FLOOR),
        time=max(peak / rate if rate > 0 else scenario.T, FLOOR),
        alpha=half(need.alpha),
        q=half(need.q),
        u_ask=half(need.u),
        u_range=cast("tuple[float, float]", tuple(float(v) for v in facts.u_range))
        if facts.u_range
        else None,
    )


def baseline_section(scenario: Scenario, kind: str, facts: PlantFacts) -> dict:
    """The ``controller`` section of baseline ``kind`` beside ``scenario`` on the plant of
    ``facts``; AILCError (naming the scenario) when it cannot fly there."""
    try:
        return controller_class(kind).baseline_section(
            scenario.controller_type, scenario.raw["controller"], facts.model, design_basis(scenario, facts)
        )
    except AILCError as err:
        raise AILCError(f"{scenario.source}: {err}") from None


def controller_list(text: str | None, own: str) -> list[str]:
    """The controllers to fly (``--controllers a,b``; default: the scenario's own and every
    baseline), the scenario's own first; AILCError for an unknown name."""
    allowed = [own] + [b for b in BASELINES if b != own]
    if text is None:
        return allowed
    names = [n.strip() for n in text.split(",") if n.strip()]
    bad = [n for n in names if n not in allowed]
    if bad or not names:
        raise AILCError(
            f"--controllers: unknown controller {', '.join(map(repr, bad)) or '(none given)'} "
            f"(choose from: {', '.join(allowed)})"
        )
    return [own] + [n for n in allowed[1:] if n in names]


def baseline_scenarios(scenario: Scenario, kinds: list[str], facts: PlantFacts) -> dict[str, Scenario]:
    """Each controller's scenario (module docstring), validated (errors name the file), each
    controller built once so that a bad design fails before anything is written."""
    out = {}
    for kind in kinds:
        if kind == scenario.controller_type:
            s = scenario
        else:
            s = scenario.with_overrides({"controller": baseline_section(scenario, kind, facts)})
        controller_class(s.controller_type).build(
            s.controller, s.dt, s.assumption3(facts), s.source or "<scenario>"
        )
        out[kind] = s
    return out
