"""A sweep that varies ``controller.type``: each type flies with its default design, the one
``ailc baselines`` gives it beside the base scenario.

The rule (:func:`case_controllers`): the base scenario's own type keeps its own ``controller``
section; every other type's section is :func:`ailc.batch.designs.baseline_scenarios`'s (the
baselines' default designs drawn from the plant's facts by :mod:`ailc.batch.designs`), drawn
from the *base* scenario's plant, once: a baseline is designed on the nominal airframe and then
flown over the sweep's cases unchanged, as the AILC's gains are (a case redesigning it on its own
dispersed plant would hand it the knowledge a dispersion is meant to withhold). A sweep key under
``controller.`` other than the type applies to the types that take the base's own section (the
base's type and ``ailc_no_learning``, which reuses the AILC's keys); a model-based baseline flies
its default design whatever such a key says (the value stays in the case's row). Units: those of
the scenario (rad, rad/s, s).
"""

from __future__ import annotations

import copy
from dataclasses import dataclass

from ailc.core.errors import AILCError, ScenarioError
from ailc.scenario.file import Scenario

__all__ = ["TYPE_KEY", "CaseControllers", "case_controllers"]

#: the sweep key that picks a case's controller
TYPE_KEY = "controller.type"


@dataclass(frozen=True)
class CaseControllers:
    """Each type's ``controller`` section (``sections``) and the types a sweep's other
    ``controller.*`` keys apply to (``takes_keys``)."""

    sections: dict
    takes_keys: frozenset

    def overrides(self, values: dict) -> dict:
        """A case's overrides of the base scenario for its values (key path -> value): the type's
        section first, then the values that apply to it (module docstring)."""
        kind = values[TYPE_KEY]
        out = {"controller": copy.deepcopy(self.sections[kind])}
        for key, value in values.items():
            if key == TYPE_KEY or (key.startswith("controller.") and kind not in self.takes_keys):
                continue
            out[key] = value
        return out


def case_controllers(base: Scenario, kinds: list, key: str, source: str) -> CaseControllers:
    """The sections of the types ``kinds`` (the values of sweep key ``key`` of sweep file
    ``source``) beside ``base``; a ScenarioError naming that key when a type cannot fly there
    (an unknown type, one with no default design, a design that fails on the base's plant)."""
    # deferred (start-up): the plant and the designs, only when a sweep varies controller.type
    from ailc.batch.designs import baseline_scenarios, plant_facts

    names = []
    for kind in kinds:
        if not isinstance(kind, str):
            raise ScenarioError(key, f"a controller type must be a name, got {kind!r}", source)
        if kind not in names:
            names.append(kind)
    try:
        others = [k for k in names if k != base.controller_type]
        flown = baseline_scenarios(base, others, plant_facts(base)) if others else {}
    except AILCError as err:
        raise ScenarioError(
            key, f"cannot fly every type beside the base scenario with its default design: {err}", source
        ) from None
    own = base.raw["controller"]
    sections = {
        k: copy.deepcopy(own if k == base.controller_type else flown[k].raw["controller"]) for k in names
    }
    bare = lambda s: {k: v for k, v in s.items() if k != "type"}  # noqa: E731
    return CaseControllers(sections, frozenset(k for k, s in sections.items() if bare(s) == bare(own)))
