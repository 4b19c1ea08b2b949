"""The Controller contract, beside the Plant contract (:mod:`ailc.plants.base`).

A controller is flown by the one trial loop (:func:`ailc.flying.trial.fly_trial`) and the one
campaign loop (:func:`ailc.flying.campaign.run_campaign`). Rules for an implementation (checked by
:func:`check_controller`):

1. :meth:`Controller.kernel` returns a :class:`~ailc.kernels.types.Kernel`
   ``(step, handle, params)`` with ``step(handle, params, x, t, yr, yr_dot, trace, n) -> u``:
   from the measured state ``x`` (3,) (rad, rad, rad/s) at time ``t`` (s) and the reference
   ``yr``, ``yr_dot`` (rad, rad/s) return the input ``u`` (rad) for the next sample, and
   write trace row ``n``: the columns :data:`COMMON_TRACE` first (by calling
   :func:`~ailc.kernels.controller.sample_head`), then the controller's own
   (:attr:`Controller.trace_labels`, which include ``z1`` = x1 - yr and ``u``).
2. A measured state beyond the bounds of :meth:`Controller.set_state_bounds` (or NaN) is
   not acted on: :func:`~ailc.kernels.controller.sample_head` fills the row with NaN but for
   the common columns and the step returns NaN, its learned state untouched (the loop then stops the trial).
3. :meth:`Controller.begin_trial` prepares trial k (1-based); :meth:`Controller.end_trial`
   sees the trial's trace (where a trial-to-trial update, such as an ILC's, happens).
4. :meth:`Controller.state` / :meth:`Controller.load_state` save and restore everything
   learned (a checkpoint); the same state and inputs give bit-identical outputs.
5. :meth:`Controller.trial_metrics` returns the values of :attr:`Controller.trial_columns`
   at the end of a trial (added to trials.csv).

A controller class is registered under its :attr:`Controller.kind` in the entry-point group
``ailc.controllers`` (:mod:`ailc.core.registry`); it validates its own scenario section
(:meth:`Controller.validate_config`, :meth:`Controller.config_from`), builds itself from
that config (:meth:`Controller.build`), describes it for the report
(:meth:`Controller.choices`) and may add verdicts of its own (:meth:`Controller.findings`).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

from ailc.core import schema
from ailc.core.errors import AILCError, ScenarioError
from ailc.core.findings import Experiment
from ailc.kernels.types import Kernel
from ailc.plants.facts import Assumption3, ModelParams

__all__ = ["Controller", "COMMON_TRACE", "check_controller", "FlightContext", "LinearFeedback"]

#: the first trace columns of every controller: time (s), measured state (rad, rad, rad/s), y_r (rad)
COMMON_TRACE = ("t", "x1", "x2", "x3", "yr")
#: trace columns every controller must have among its own
REQUIRED_TRACE = ("z1", "u")


@dataclass(frozen=True)
class FlightContext:
    """What a controller's warnings before a flight (:meth:`Controller.advice`) read of its scenario
    and plant: the trial length ``T`` and sample period ``dt`` (s), the reference's range
    ``yr_range`` (rad), the actuator's range of u (rad; None: none known), the sensor noise's
    standard deviation per channel (gamma rad, alpha rad, q rad/s; zeros: none) and the
    Assumption-3 bounds in force."""

    T: float
    dt: float
    yr_range: tuple[float, float]
    u_range: tuple[float, float] | None = None
    sensor_noise: tuple[float, float, float] = (0.0, 0.0, 0.0)
    bounds: Assumption3 = Assumption3()


class LinearFeedback(NamedTuple):
    """A linear law's state feedback: the gain row K (rad of u per rad, rad, rad/s[, rad s]) on
    (gamma - y_r, alpha - alpha_r, q - q_r[, xi]), ``integral``: xi, the integral of gamma - y_r
    advanced by forward Euler, is its fourth state."""

    K: np.ndarray
    integral: bool


class Controller(ABC):
    """Abstract sampled controller; see the module docstring for the contract."""

    #: registry name ("ailc", ...)
    kind: str = "controller"
    #: every trace column, :data:`COMMON_TRACE` first
    trace_labels: tuple[str, ...] = COMMON_TRACE
    #: per-trial columns :meth:`trial_metrics` returns
    trial_columns: tuple[str, ...] = ()
    #: those of them the report's per-trial excerpt shows
    summary_columns: tuple[str, ...] = ()
    #: capability: it can be flown in continuous time (``time.mode: continuous``, the AILC's laws
    #: integrated with the plant: :mod:`ailc.flying.continuous`)
    continuous: bool = False

    if TYPE_CHECKING:  # (every controller is built as cls(config, dt): :meth:`build`)

        def __init__(self, config: Any, dt: float) -> None: ...

    # --- the scenario's controller section --------------------------------------------
    @classmethod
    def validate_config(cls, path: str, raw: Any) -> dict:
        """Check the scenario's ``controller`` mapping (without ``type``); return it normalised.
        Default: by :meth:`config_schema`, so that ``ailc validate`` and the editor's schema read
        the same keys; a controller with checks a schema cannot state overrides it."""
        return cls.config_schema()(path, raw)

    @classmethod
    def config_schema(cls):
        """The validator of the ``controller`` section (without ``type``) that carries its JSON
        Schema (:func:`ailc.core.schema.json_schema`, read by ``ailc schema``); default: anything."""
        return schema.anything

    @classmethod
    @abstractmethod
    def config_from(cls, validated: dict, T: float) -> Any:
        """The typed configuration from a validated section (``T``: trial length, s)."""

    @classmethod
    def build(cls, config: Any, dt: float, bounds: Assumption3, source: str = "<scenario>") -> "Controller":
        """The controller for sample period ``dt`` (s), given the Assumption-3 bounds in force;
        an error in the configuration names ``source`` (the scenario file). Default: ``cls(config,
        dt)``, for a design that does not read the bounds."""
        try:
            return cls(config, dt)
        except ScenarioError as err:
            raise err.with_source(source) from None

    @classmethod
    def continuous_refusal(cls, config: Any) -> str | None:
        """Why this configuration cannot be flown in continuous time (a clause naming the key), or
        None when it can (only asked of a class with the :attr:`continuous` capability)."""
        return None

    @classmethod
    def choices(cls, config: Any) -> list[tuple[str, str]]:
        """(setting, value) rows for the report's table of choices."""
        return []

    @classmethod
    def baseline_section(cls, own_type: str, own_section: dict, model: ModelParams, basis) -> dict:
        """The scenario's ``controller`` section when this controller flies as a baseline
        (``ailc baselines``) beside a scenario whose own controller is ``own_type`` with the section
        ``own_section`` (as given), on a plant whose reduced model is ``model``, its default design
        drawn from ``basis`` (:class:`ailc.controllers.linear_design.Basis`: the plant's and the
        reference's facts). An AILCError when it cannot fly beside that scenario; by default it is
        no baseline."""
        raise AILCError(f"{cls.kind} is not a baseline")

    @classmethod
    def experiments(cls, config: Any, k: int) -> list[Experiment]:
        """The suspects of a failing trial k that this controller can remove by experiment
        (:mod:`ailc.explain`: each an :class:`ailc.core.findings.Experiment`). None by default."""
        return []

    def linear_feedback(self) -> "LinearFeedback | None":
        """The law's state feedback when it is linear, u = -K (x - x_r[, xi]) (the margins check it
        on the plant's linearised closed loop, :mod:`ailc.margins`); None (the default): not a
        linear law."""
        return None

    @classmethod
    def longer_trial(cls, section: dict, T: float) -> dict:
        """The scenario's ``controller`` section for a flight longer than the trial length ``T``
        (s) with the same law: whatever it derives from T pinned to T's values (the margins'
        longer flight). Unchanged by default."""
        return section

    def design_json(self) -> dict:
        """The design the baselines report shows (gains, poles, a convergence condition), JSON-able;
        none by default."""
        return {}

    @classmethod
    def findings(cls, rows: list[dict], config: Any, model: ModelParams | None, bounds: Assumption3) -> list:
        """Controller-specific verdicts (:class:`ailc.judging.verdicts.Finding`) on a campaign's rows."""
        return []

    @classmethod
    def advice(cls, config: Any, context: FlightContext) -> list[str]:
        """Warnings on a configuration before it flies (``ailc validate``, ``ailc init``): e.g.
        networks whose ranges miss the trial or the reference's range, a sensor noise the laws
        amplify beyond the actuator's travel. None by default."""
        return []

    # --- the contract -----------------------------------------------------------------
    @abstractmethod
    def kernel(self) -> Kernel:
        """The per-sample :class:`Kernel` (rule 1)."""

    @abstractmethod
    def set_state_bounds(self, max_abs_x) -> None:
        """Refuse to act on a measured state with |x_i| > max_abs_x[i] or NaN (rule 2)."""

    @abstractmethod
    def begin_trial(self, k: int) -> None:
        """Prepare trial k = 1, 2, ... (rule 3)."""

    def end_trial(self, k: int, trace: np.ndarray) -> None:
        """After trial k: ``trace`` holds its flown rows (rule 3). Nothing by default."""

    @abstractmethod
    def state(self) -> np.ndarray:
        """A copy of everything learned, as one float array (rule 4)."""

    @abstractmethod
    def load_state(self, state: np.ndarray, /) -> None:
        """Restore what :meth:`state` returned (rule 4)."""

    @abstractmethod
    def trial_metrics(self) -> dict:
        """Values of :attr:`trial_columns` at the end of the current trial (rule 5)."""


def check_controller(ctl: Controller, dt: float, n_steps: int = 20) -> None:
    """Check that ``ctl`` honours the contract; raise ``AssertionError`` naming what failed.

    Flies ``n_steps`` samples on a synthetic measured state, twice from the same loaded
    state (bit-identical), checks the common trace columns, z1 and u in the trace, the
    refusal of a state beyond its bounds (NaN, learned state untouched) and the trial
    columns.
    """
    labels = ctl.trace_labels
    assert labels[: len(COMMON_TRACE)] == COMMON_TRACE, (
        f"trace_labels must start with {COMMON_TRACE}, got {labels}"
    )
    missing = [c for c in REQUIRED_TRACE if c not in labels]
    assert not missing, f"trace_labels lack {missing}"
    start = ctl.state()

    def fly():
        ctl.load_state(start)
        ctl.set_state_bounds((np.inf, np.inf, np.inf))
        ctl.begin_trial(1)
        step, handle, params = ctl.kernel()
        trace = np.zeros((n_steps, len(labels)))
        us = np.empty(n_steps)
        for n in range(n_steps):
            t = n * dt
            x = np.array([0.01 * np.sin(t), 0.02 * np.cos(t), -0.01 * t])
            us[n] = step(handle, params, x, t, 0.005 * t, 0.005, trace, n)
            assert np.array_equal(trace[n, :5], [t, *x, 0.005 * t]), f"sample {n}: common trace columns wrong"
            assert trace[n, labels.index("z1")] == x[0] - 0.005 * t, f"sample {n}: z1 != x1 - yr"
            assert trace[n, labels.index("u")] == us[n], f"sample {n}: trace u != returned u"
        ctl.end_trial(1, trace)
        return us, ctl.state(), ctl.trial_metrics()

    a, b = fly(), fly()
    assert np.all(np.isfinite(a[0])), "non-finite u on a small, smooth state"
    assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1]), "two flights from one state differ"
    assert set(a[2]) == set(ctl.trial_columns), f"trial_metrics keys {sorted(a[2])} != {ctl.trial_columns}"
    ctl.load_state(start)
    ctl.set_state_bounds((0.1, 0.1, 0.1))
    ctl.begin_trial(1)
    step, handle, params = ctl.kernel()
    trace = np.zeros((1, len(labels)))
    u = step(handle, params, np.array([0.5, 0.0, 0.0]), 0.0, 0.0, 0.0, trace, 0)
    assert np.isnan(u), f"a state beyond the bounds must be refused with u = NaN, got {u}"
    assert np.array_equal(ctl.state(), start), "a refused sample changed the learned state"
    ctl.load_state(start)
