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

import abc
import dataclasses
import inspect
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

from ailc.kernels.types import Kernel
from ailc.plants.base import Plant
from ailc.plants.facts import PlantFacts

__all__ = ["PlantWrapper", "InputMeter", "MeterParams"]


class PlantWrapper(Plant):
    """A plant around ``inner`` (Gymnasium's ``Wrapper``): every member of the Plant contract
    and every capability is forwarded to ``inner`` (generically: each public method and class
    attribute :class:`Plant` defines, so a member added to the contract is forwarded too), and
    :attr:`unwrapped` is the plant inside all wrappers. A subclass overrides what it changes;
    its telemetry columns and trial columns start as the inner plant's (instance attributes).
    A member only the inner plant's class has (e.g. ``JSBSimPlant.fdm``) is reached through
    ``inner`` or :attr:`unwrapped`, not forwarded.
    """

    def __init__(self, inner: Plant):
        self.inner = inner
        self.telemetry_labels, self.telemetry_units = inner.telemetry_labels, inner.telemetry_units
        self.trial_columns = inner.trial_columns

    @classmethod
    def validate_config(cls, path, cfg, *, base_dir=None):
        raise TypeError("a wrapper is built around a plant, not from a scenario")

    @classmethod
    def from_config(cls, cfg, **kw):
        raise TypeError("a wrapper is built around a plant, not from a scenario")

    @property
    def unwrapped(self) -> Plant:
        return self.inner.unwrapped

    def trial_metrics(self, telem: np.ndarray) -> dict:
        return self.inner.trial_metrics(telem[:, : len(self.inner.telemetry_labels)])

    def true_state(self, telem: np.ndarray) -> np.ndarray | None:
        return self.inner.true_state(telem[:, : len(self.inner.telemetry_labels)])

    if TYPE_CHECKING:  # the contract's abstract members, forwarded by the loop below (unseen by mypy)

        def reset(self) -> np.ndarray: ...

        def kernel(self) -> Kernel: ...

        def facts(self, *, linearise: bool = False) -> PlantFacts: ...


def _forward_method(name: str):
    def method(self, *args, **kwargs):
        return getattr(self.inner, name)(*args, **kwargs)

    method.__name__, method.__doc__ = name, f"The inner plant's ``{name}``."
    return method


def _forward_attribute(name: str) -> property:
    return property(lambda self: getattr(self.inner, name), doc=f"The inner plant's ``{name}``.")


#: Plant's own helpers, built on the members above: a wrapper runs them itself (on its own kernel)
_NOT_FORWARDED = {"step", "unwrapped"}
#: the class attributes a wrapper holds as its own (what it changes)
_OWN_ATTRIBUTES = {"telemetry_labels", "telemetry_units", "trial_columns"}
for _name, _member in vars(Plant).items():
    if _name.startswith("_") or _name in vars(PlantWrapper) or _name in _NOT_FORWARDED:
        continue
    if inspect.isfunction(_member):
        setattr(PlantWrapper, _name, _forward_method(_name))
    elif not isinstance(_member, (classmethod, staticmethod, property)) and _name not in _OWN_ATTRIBUTES:
        setattr(PlantWrapper, _name, _forward_attribute(_name))
for _name in Plant.__annotations__:  # declared without a class value (dt)
    if _name not in vars(PlantWrapper) and _name not in _OWN_ATTRIBUTES and not _name.startswith("_"):
        setattr(PlantWrapper, _name, _forward_attribute(_name))
abc.update_abstractmethods(PlantWrapper)  # (the members forwarded above are not abstract any more)


class MeterParams(NamedTuple):
    """The metered step's constants: the inner plant's params, the range (lo, hi) of u (rad), the
    telemetry column of the count, and whether u is clipped to the range (else applied as it is)."""

    inner: Any
    lo: float
    hi: float
    col: int
    clip: bool


class InputMeter(PlantWrapper):
    """Counts the samples whose u lies outside ``u_range`` = (lo, hi) rad; u is applied unchanged,
    or clipped to the range with ``clip`` (a limiter: the reduced twin with the elevator limits of
    the aircraft it stands beside, :mod:`ailc.explain`).

    Adds the telemetry column ``saturated`` (1.0 beyond the range) and the per-trial column
    ``sat_steps``, named as the JSBSim plant's, so that a reduced twin's trials.csv carries
    the same saturation column as the JSBSim plant it stands beside.
    """

    def __init__(self, inner: Plant, u_range: tuple[float, float], clip: bool = False):
        super().__init__(inner)
        self.u_range, self.clip = (float(u_range[0]), float(u_range[1])), bool(clip)
        self.telemetry_labels = (*inner.telemetry_labels, "saturated")
        self.telemetry_units = (*inner.telemetry_units, "1")
        self.trial_columns = (*inner.trial_columns, "sat_steps")

    def kernel(self) -> Kernel:
        from ailc.kernels.wrappers import meter_step  # deferred (numba): building imports none

        step, handle, params = self.inner.kernel()
        col = len(self.inner.telemetry_labels)
        return Kernel(meter_step(step), handle, MeterParams(params, *self.u_range, col, self.clip))

    def trial_metrics(self, telem: np.ndarray) -> dict:
        return {**super().trial_metrics(telem), "sat_steps": int(np.count_nonzero(telem[:, -1]))}

    def facts(self, *, linearise: bool = False) -> PlantFacts:
        f = self.inner.facts(linearise=linearise)
        lo, hi = self.u_range
        note = (
            f"samples with u outside [{lo:.4g}, {hi:.4g}] rad (the JSBSim elevator's range from trim); "
            f"the {f.label} applies u " + ("clipped to it" if self.clip else "unclipped")
        )
        return dataclasses.replace(f, details={**f.details, "sat_steps_counts": note})
