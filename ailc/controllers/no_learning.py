"""``ailc_no_learning``: the paper's AILC with its learning switched off (a baseline).

The same controller as :class:`~ailc.controllers.ailc.AILC` (the same scenario keys, the same
laws (21)-(26), the same compiled kernel), except that every trial starts from the initial
estimates (``controller.initial``) instead of those the previous trial ended with, and
Delta_k is held at Delta_1 (1/Delta_k grows with k: it is part of what the iterations
change). Within a trial the estimates still adapt by (24)-(26); nothing is carried from one
trial to the next, so every trial is the same (bit-identical on a deterministic plant).
What the AILC achieves beyond this controller is what its iterative learning adds.
"""

from __future__ import annotations

import numpy as np

from ailc.controllers.ailc import AILC, AILCConfig
from ailc.core.errors import AILCError
from ailc.core.registry import controller_class
from ailc.plants.facts import ModelParams

__all__ = ["AILCNoLearning"]


class AILCNoLearning(AILC):
    """The AILC reset to its initial estimates at the start of every trial."""

    kind = "ailc_no_learning"

    def __init__(self, config: AILCConfig, dt: float):
        super().__init__(config, dt)
        self._initial = self.estimates()

    def delta(self, k: int) -> float:
        """Delta_1 for every trial (the robust gain of trial 1)."""
        return super().delta(1)

    def begin_trial(self, k: int) -> None:
        """Trial k: the AILC's preparation, then every estimate back to its initial value."""
        super().begin_trial(k)
        self.set_estimates(self._initial)

    @classmethod
    def choices(cls, config: AILCConfig) -> list[tuple[str, str]]:
        return [
            (
                "learning",
                "off: every trial starts from the initial estimates, Delta_k = Delta_1 (ailc_no_learning)",
            ),
            *super().choices(config),
        ]

    @classmethod
    def baseline_section(cls, own_type: str, own_section: dict, model: ModelParams, basis) -> dict:
        """The scenario's own AILC section with this type: the same keys, learning off."""
        if controller_class(own_type) is not AILC:
            raise AILCError(
                "ailc_no_learning reuses the scenario's AILC section; this scenario's "
                f"controller is {own_type!r}"
            )
        return {**own_section, "type": cls.kind}

    def initial_estimates(self) -> np.ndarray:
        """The estimates every trial starts from."""
        return self._initial.copy()
