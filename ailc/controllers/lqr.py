"""``lqr``: a fixed-gain LQR tracking law with integral action on gamma (a baseline, no learning).

    u[n] = -K (gamma - y_r, alpha - alpha_r, q - q_r, xi)[n],   xi[n+1] = xi[n] + dt (gamma - y_r)[n]

(rad; xi in rad s), K the discrete LQR gain on the scenario's design model
(:mod:`ailc.controllers.linear_design`: the reduced model linearised and sampled at dt, Riccati
equation by scipy), alpha_r, q_r the model's reference feed-forward (``feedforward: model``,
the default) or zero (``none``). The integrator restarts at 0 with every trial; nothing is
carried from trial to trial, so every trial is flown by the same law.

Scenario keys (``controller.*``): ``model`` (required: the design model's parameters,
e.g. a reduced scenario's ``plant.params`` or ``ailc identify``'s for JSBSim), ``basis`` (the
facts the default weights are drawn from: :class:`~ailc.controllers.linear_design.Basis`, written by
``ailc baselines``), ``weights`` {gamma, alpha, q, integral, u} (each not given: Bryson's rule on
the basis, see :mod:`ailc.controllers.linear_design`), ``feedforward`` (model | none).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ailc.controllers.base import COMMON_TRACE, Controller, LinearFeedback
from ailc.controllers.linear_design import (
    Basis,
    Design,
    Weights,
    basis_spec,
    design_lqr,
    design_weights,
    model_spec,
    weights_spec,
)
from ailc.core import schema
from ailc.kernels.lqr_layout import M_AR_PREV, M_FIRST, M_X1, M_X3, M_XI, N_MEM
from ailc.kernels.types import Kernel
from ailc.plants.facts import ModelParams

__all__ = [
    "LQRConfig",
    "LQR",
    "TRACE_LABELS",
    "feedback_gains",
    "common_spec",
    "common_config",
    "model_baseline",
    "design_choices",
    "design_weights_json",
]

#: the trace columns: COMMON_TRACE, z1 (rad), u (rad), alpha_r (rad), q_r (rad/s), xi (rad s)
TRACE_LABELS = (*COMMON_TRACE, "z1", "u", "alpha_r", "q_r", "xi")


@dataclass(frozen=True)
class LQRConfig:
    """``lqr`` settings: the design model, the weights in force (and how each was set:
    ``weight_rules``), the reference feed-forward, the basis of the default design (None: none)."""

    model: ModelParams
    weights: Weights = field(default_factory=Weights)
    feedforward: bool = True
    basis: Basis | None = None
    weight_rules: dict = field(default_factory=dict, compare=False)


def feedback_gains(design: Design, model: ModelParams, feedforward: bool, dt: float) -> np.ndarray:
    """The kernel's gain array (G_* slots) of a design (K_int = 0 without integral action)."""
    k = design.K[0]
    return np.array(
        [k[0], k[1], k[2], k[3] if design.integral else 0.0, 1.0 / model.Lbar_a if feedforward else 0.0, dt]
    )


def common_spec(integral: bool) -> dict:
    """The keys every model-based baseline shares (model, basis, weights, feedforward)."""
    return {
        "model": model_spec,
        "basis": basis_spec,
        "weights": weights_spec(integral),
        "feedforward": schema.choice(("model", "none")),
    }


def common_config(v: dict, integral: bool) -> dict:
    """The typed values of :func:`common_spec`'s keys (``LQRConfig``'s fields but the weights'
    rules are those of :func:`~ailc.controllers.linear_design.design_weights`)."""
    basis = Basis.from_mapping(v["basis"]) if v.get("basis") else None
    weights, rules = design_weights(v.get("weights") or {}, basis, integral)
    return {
        "model": ModelParams.from_mapping(v["model"]),
        "weights": weights,
        "weight_rules": rules,
        "feedforward": v.get("feedforward", "model") == "model",
        "basis": basis,
    }


def model_baseline(kind: str, model: ModelParams, basis: Basis) -> dict:
    """The section of a model-based baseline: its defaults, designed on ``model`` from ``basis``."""
    return {"type": kind, "model": model.as_dict(), "basis": basis.as_dict()}


def design_weights_json(weights: Weights, rules: dict, basis: Basis | None, integral: bool) -> dict:
    """The weights in force with the rule that set each, and the basis (the baselines report's)."""
    names = ("gamma", "alpha", "q", *(("integral",) if integral else ()), "u")
    table = {k: {"value": float(getattr(weights, k)), "rule": rules.get(k, "given")} for k in names}
    return {"weights": table, "basis": basis.as_dict() if basis is not None else None}


def design_choices(
    model: ModelParams, weights: Weights, rules: dict, feedforward: bool, integral: bool
) -> list:
    """The report's rows for an LQR design: every weight with the rule that set it."""
    names = ("gamma", "alpha", "q", *(("integral",) if integral else ()), "u")
    units = {
        "gamma": "1/rad^2",
        "alpha": "1/rad^2",
        "q": "s^2/rad^2",
        "integral": "1/(rad s)^2",
        "u": "1/rad^2",
    }
    return [
        ("design model (linearised reduced model at gamma = 0)", model.summary()),
        *(
            (f"LQR weight on {k}", f"{getattr(weights, k):.4g} {units[k]} ({rules.get(k, 'given')})")
            for k in names
        ),
        (
            "LQR design",
            "discrete (ZOH at dt, scipy.linalg.solve_discrete_are)"
            + (", integral of gamma - y_r as a fourth state" if integral else ", no integrator"),
        ),
        (
            "reference feed-forward",
            "alpha_r = y_r_dot/Lbar_a, q_r = y_r_dot + alpha_r_dot"
            if feedforward
            else "none (alpha and q regulated to 0)",
        ),
    ]


class LQR(Controller):
    """The fixed-gain LQR tracking law (module docstring). ``design`` holds the gains."""

    kind = "lqr"
    trace_labels = TRACE_LABELS
    trial_columns = ()
    summary_columns = ()

    def __init__(self, config: LQRConfig, dt: float, path: str = "controller"):
        self.config, self.dt = config, float(dt)
        self.design = design_lqr(config.model, self.dt, config.weights, integral=True, path=path)
        self.gains = feedback_gains(self.design, config.model, config.feedforward, self.dt)
        self.mem = np.zeros(N_MEM)
        self.mem[M_X1 : M_X3 + 1] = np.inf
        self.k = 0

    @classmethod
    def config_schema(cls):
        return schema.fields(common_spec(True), required=("model",))

    @classmethod
    def config_from(cls, validated: dict, T: float) -> LQRConfig:
        return LQRConfig(**common_config(validated, True))

    @classmethod
    def choices(cls, config: LQRConfig) -> list[tuple[str, str]]:
        return design_choices(config.model, config.weights, config.weight_rules, config.feedforward, True)

    @classmethod
    def baseline_section(cls, own_type: str, own_section: dict, model: ModelParams, basis: Basis) -> dict:
        """Its defaults, designed on the plant's reduced model from the basis."""
        return model_baseline(cls.kind, model, basis)

    def design_json(self) -> dict:
        c = self.config
        return {**self.design.to_json(), **design_weights_json(c.weights, c.weight_rules, c.basis, True)}

    def linear_feedback(self) -> LinearFeedback:
        return LinearFeedback(self.design.K[0].copy(), True)

    def kernel(self) -> Kernel:
        from ailc.kernels.lqr import lqr_step  # deferred (numba): when a trial flies

        return Kernel(lqr_step, self.mem, self.gains)

    def set_state_bounds(self, max_abs_x) -> None:
        self.mem[M_X1 : M_X3 + 1] = max_abs_x

    def begin_trial(self, k: int) -> None:
        """Trial k: the integrator and the feed-forward's difference restart."""
        self.k = k
        self.mem[M_XI] = self.mem[M_AR_PREV] = 0.0
        self.mem[M_FIRST] = 1.0

    def state(self) -> np.ndarray:
        """Nothing is learned: an empty array."""
        return np.zeros(0)

    def load_state(self, state: np.ndarray) -> None:
        if np.asarray(state).size:
            raise ValueError(f"an lqr controller has no learned state, got {np.asarray(state).shape}")

    def trial_metrics(self) -> dict:
        return {}
