"""Wrappers: what sits between the controller and a plant, written once for every plant.

A :class:`PlantWrapper` is a :class:`~ailc.plants.base.Plant` around another one (Gymnasium's
wrapper idea): it forwards the contract to the inner plant and changes what it says it
changes. Its kernel calls the inner plant's step, compiled when the inner one is (a numba
closure over the inner step, made once per inner step function) and as plain Python
otherwise, so the same wrapper works on the reduced model and on JSBSim.

- :class:`InputMeter` counts the samples whose input lies outside a range (the elevator
  range of a JSBSim plant that the reduced twin stands beside), without changing the input.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from .base import Kernel, Plant
from .facts import ModelParams, PlantFacts

__all__ = ["PlantWrapper", "InputMeter"]


class PlantWrapper(Plant):
    """A plant that forwards everything to ``inner``; subclasses override what they change.

    The class-level hooks (``findings``, ``report_sections``, ``figures``, ``learning_bar``)
    are looked up by the facts' ``kind``, which is the inner plant's.
    """

    def __init__(self, inner: Plant):
        self.inner = inner
        self.kind, self.dt, self.jit = inner.kind, inner.dt, inner.jit
        self.telemetry_labels, self.telemetry_units = inner.telemetry_labels, inner.telemetry_units
        self.trial_columns, self.learning_bar = inner.trial_columns, inner.learning_bar
        self.disturbance_inputs = inner.disturbance_inputs

    @classmethod
    def validate_config(cls, path, cfg):
        raise TypeError("a wrapper is built around a plant, not from a scenario")

    @classmethod
    def from_config(cls, cfg, **kw):
        raise TypeError("a wrapper is built around a plant, not from a scenario")

    def reset(self) -> np.ndarray:
        return self.inner.reset()

    def kernel(self) -> Kernel:
        return self.inner.kernel()

    def facts(self, *, linearise: bool = False) -> PlantFacts:
        return self.inner.facts(linearise=linearise)

    def status_message(self, code: int) -> str:
        return self.inner.status_message(code)

    def initial_condition(self):
        return self.inner.initial_condition()

    def linearise(self) -> ModelParams | None:
        return self.inner.linearise()

    def trial_metrics(self, telem: np.ndarray) -> dict:
        return self.inner.trial_metrics(telem[:, :len(self.inner.telemetry_labels)])

    def begin_trial(self, k: int) -> None:
        self.inner.begin_trial(k)

    def airspeed(self) -> float:
        return self.inner.airspeed()

    def set_gust(self, w_up_mps) -> None:
        self.inner.set_gust(w_up_mps)

    def set_initial_error(self, dx) -> None:
        self.inner.set_initial_error(dx)

    def set_atmosphere(self, turbulence, wind) -> None:
        self.inner.set_atmosphere(turbulence, wind)

    def true_state(self, telem: np.ndarray) -> np.ndarray | None:
        return self.inner.true_state(telem[:, :len(self.inner.telemetry_labels)])

    def close(self) -> None:
        self.inner.close()


class InputMeter(PlantWrapper):
    """Counts the samples whose u lies outside ``u_range`` = (lo, hi) rad; u is applied unchanged.

    Adds the telemetry column ``saturated`` (1.0 beyond the range) and the per-trial column
    ``sat_steps``, named as the JSBSim plant's, so that a reduced twin's trials.csv carries
    the same saturation column as the JSBSim plant it stands beside.
    """

    def __init__(self, inner: Plant, u_range: tuple[float, float]):
        super().__init__(inner)
        self.u_range = (float(u_range[0]), float(u_range[1]))
        self.telemetry_labels = (*inner.telemetry_labels, "saturated")
        self.telemetry_units = (*inner.telemetry_units, "1")
        self.trial_columns = (*inner.trial_columns, "sat_steps")

    def kernel(self) -> Kernel:
        from .wrappers_kernel import meter_step            # numba: imported when a trial flies

        step, handle, params = self.inner.kernel()
        col = len(self.inner.telemetry_labels)
        return Kernel(meter_step(step), handle, (params, *self.u_range, col))

    def trial_metrics(self, telem: np.ndarray) -> dict:
        return {**super().trial_metrics(telem), "sat_steps": int(np.count_nonzero(telem[:, -1]))}

    def facts(self, *, linearise: bool = False) -> PlantFacts:
        f = self.inner.facts(linearise=linearise)
        lo, hi = self.u_range
        note = (f"samples with u outside [{lo:.4g}, {hi:.4g}] rad (the JSBSim elevator's range from trim); "
                f"the {f.label} applies u unclipped")
        return dataclasses.replace(f, details={**f.details, "sat_steps_counts": note})
