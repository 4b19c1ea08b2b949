"""Warnings before a campaign flies (``ailc validate`` prints them on stderr, exit 0): what is
valid but will likely not work, each from the part that knows (the controller's
:meth:`~ailc.control.base.Controller.advice`, the plant's :meth:`~ailc.plants.base.Plant.advice`)."""

from __future__ import annotations

import numpy as np

from .registry import controller_class
from .scenario import Scenario

__all__ = ["advice"]


def advice(scenario: Scenario, plant) -> list[str]:
    """The warnings on ``scenario`` flown on ``plant`` (built, reset: its initial gamma is the
    reference's offset when ``reference.offset: initial``)."""
    t = np.arange(scenario.n_samples) * scenario.dt
    ref = scenario.reference
    if scenario.reference_offset_initial:
        ref = ref.with_offset(float(plant.reset()[0]))
    samples = ref.sample(t)
    yr_range = (float(samples[:, 0].min()), float(samples[:, 0].max()))
    return (controller_class(scenario.controller_type).advice(scenario.controller, scenario.T, yr_range)
            + plant.advice(samples))
