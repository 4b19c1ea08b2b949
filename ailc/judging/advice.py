"""Warnings before a campaign flies (``ailc validate`` prints them on stderr, exit 0): what is
valid but will likely not work, each from the part that knows (the controller's
:meth:`~ailc.controllers.base.Controller.advice`, the plant's :meth:`~ailc.plants.base.Plant.advice`),
and the one rule on what a reference asks of the plant (:func:`reference_limits`), which the
diagnosis of a stopped trial reuses (:func:`ailc.judging.verdicts.check_reference`).

The rule: through the plant's reduced model (eq. 2; its linearisation at trim on JSBSim), a
reference y_r(t) is flown with alpha_r = (y_r_dot - Lbar_0 + (g/VT) cos y_r) / Lbar_a (the alpha
a climb rate needs: y_r_dot / Lbar_a from trim), q_r = y_r_dot + alpha_r_dot and u_r = (q_r_dot -
M_alpha alpha_r - M_q q_r - M_0) / M_delta (the short period inverted). The
reference is beyond the plant when alpha_r leaves the alpha the plant's envelope leaves (or
the scenario's divergence bound on alpha) or u_r leaves the elevator's range (or the
divergence bound on u).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import cast

import numpy as np

from ailc.controllers.base import FlightContext
from ailc.core.registry import controller_class
from ailc.plants.facts import ModelParams, PlantFacts
from ailc.scenario.file import Scenario
from ailc.scenario.requirements import unevaluated

__all__ = [
    "advice",
    "actuator_limits",
    "assumption3_at_condition",
    "Demand",
    "demand",
    "reference_limits",
    "reference_samples",
]


@dataclass(frozen=True)
class Demand:
    """What a reference asks of the plant through its reduced model (deviations from trim):
    peak |y_r_dot| (rad/s) and |y_r_ddot| (rad/s^2), the range of alpha_r (rad), of q_r (rad/s),
    of u_r (rad), and the model's short period (rad/s) and damping (None: no short-period
    oscillation, :meth:`ModelParams.short_period`)."""

    rate: float
    accel: float
    alpha: tuple[float, float]
    q: tuple[float, float]
    u: tuple[float, float]
    omega_sp: float | None
    zeta_sp: float | None


def demand(samples: np.ndarray, dt: float, model: ModelParams) -> Demand:
    """The :class:`Demand` of ``samples`` ((N, 3): y_r, y_r_dot, y_r_ddot at dt s) on ``model``
    (eq. 2 inverted: x2 and u as the model's, i.e. deviations from trim for a linearisation)."""
    y, yd, ydd = samples[:, 0], samples[:, 1], samples[:, 2]
    gv = model.g / model.VT
    alpha_r = (yd - model.Lbar_0 + gv * np.cos(y)) / model.Lbar_a
    q_r = yd + (ydd - gv * np.sin(y) * yd) / model.Lbar_a
    q_r_dot = np.gradient(q_r, dt) if len(q_r) > 1 else np.zeros_like(q_r)
    u_r = (q_r_dot - model.M_alpha * alpha_r - model.M_q * q_r - model.M_0) / model.M_delta
    w, z = model.short_period()
    return Demand(
        float(np.max(np.abs(yd))),
        float(np.max(np.abs(ydd))),
        (float(alpha_r.min()), float(alpha_r.max())),
        (float(q_r.min()), float(q_r.max())),
        (float(u_r.min()), float(u_r.max())),
        w,
        z,
    )


def reference_samples(scenario: Scenario, offset: float = 0.0) -> np.ndarray:
    """The scenario's reference over its trial ((N, 3), its offset replaced by ``offset`` rad)."""
    t = np.arange(scenario.n_samples) * scenario.dt
    return scenario.reference.with_offset(offset).sample(t)


def _scenario_demand(scenario: Scenario, facts: PlantFacts, model: ModelParams | None) -> Demand | None:
    """The :class:`Demand` of the scenario's reference on ``model`` (None: no usable model)."""
    if model is None or not model.Lbar_a > 0 or not model.M_delta > 0:
        return None
    offset = facts.x0[0] if scenario.reference_offset_initial else scenario.reference.offset
    return demand(reference_samples(scenario, offset), scenario.dt, model)


def reference_limits(scenario: Scenario, facts: PlantFacts, model: ModelParams | None) -> list[str]:
    """Why the scenario's reference is beyond the plant (:func:`demand` against the plant's
    envelope alpha and elevator range, else the scenario's divergence bounds), each reason a
    clause ("its peak rate ... needs ..."); empty: within."""
    d = _scenario_demand(scenario, facts, model)
    if d is None:
        return []
    assert model is not None  # (a demand is on a model)
    out = []
    a_lo, a_hi = facts.alpha_range or (-scenario.max_abs_x[1], scenario.max_abs_x[1])
    a_what = "the envelope leaves" if facts.alpha_range else "divergence.max_abs_state allows alpha"
    if d.alpha[0] < a_lo or d.alpha[1] > a_hi:
        out.append(
            f"its peak rate {d.rate:.4g} rad/s needs alpha (x2) from "
            f"{d.alpha[0]:.4g} to {d.alpha[1]:.4g} rad (alpha_r, Lbar_a = {model.Lbar_a:.4g} "
            f"1/s), more than {a_what} [{a_lo:.4g}, {a_hi:.4g}] rad"
        )
    u_lo, u_hi = facts.u_range or (-scenario.max_abs_u, scenario.max_abs_u)
    u_what = "the elevator's range" if facts.u_range else "divergence.max_abs_u"
    if d.u[0] < u_lo or d.u[1] > u_hi:
        period = (
            f"short period ({d.omega_sp:.3g} rad/s, damping {d.zeta_sp:.2f}; "
            if d.omega_sp
            else "model (no short-period oscillation: statically unstable; "
        )
        out.append(
            f"flying it through the identified {period}M_delta {model.M_delta:.4g} 1/s^2) needs u "
            "from "
            f"{d.u[0]:.4g} to {d.u[1]:.4g} rad (peak rate {d.rate:.4g} rad/s, acceleration "
            f"{d.accel:.4g} rad/s^2), beyond {u_what} [{u_lo:.4g}, {u_hi:.4g}] rad"
        )
    return out


def actuator_limits(scenario: Scenario, facts: PlantFacts, model: ModelParams | None) -> list[str]:
    """Why the plant's actuator may not follow what the reference asks: the rule is that the
    span of u_r (:func:`demand`) must be at least the actuator's hysteresis width
    (``facts.u_hysteresis``), else the surface sits inside its hysteresis while u moves and the
    loop is likely to limit-cycle. Each reason a clause; empty: none."""
    d = None if not facts.u_hysteresis else _scenario_demand(scenario, facts, model)
    span = None if d is None else d.u[1] - d.u[0]
    if span is None or span >= facts.u_hysteresis:
        return []
    assert d is not None  # (span is d's)
    return [
        f"the reference asks u to move over {span:.3g} rad (from {d.u[0]:.4g} to {d.u[1]:.4g} rad "
        "through the identified short period), less than the elevator's hysteresis "
        f"({facts.u_hysteresis:.3g} rad wide): the surface stays put while u moves inside it, and the "
        "loop is likely to limit-cycle; a larger reference, or an actuator without hysteresis, avoids it"
    ]


def assumption3_at_condition(scenario: Scenario, facts: PlantFacts) -> list[str]:
    """Assumption 3 at the scenario's own condition: the plant's reduced model (its linearisation at
    this trim, on JSBSim) against the bounds in force (the controller's, else the plant's)."""
    bounds = scenario.assumption3(facts)
    if facts.model is None or not bounds:
        return []
    bad = bounds.check(facts.model)
    if not bad:
        return []
    where = (
        "controller.bounds"
        if getattr(scenario.controller, "bounds", None)
        else "the aircraft profile's bounds"
    )
    return [
        f"assumption 3: at this condition the plant's reduced model has {'; '.join(bad)} ({where}): the "
        "bounds the controller's projection is built on do not hold here (widen them, e.g. from ailc "
        "envelope)"
    ]


def advice(scenario: Scenario, plant) -> list[str]:
    """The warnings on ``scenario`` flown on ``plant`` (built, reset: its initial gamma is the
    reference's offset when ``reference.offset: initial``)."""
    if scenario.reference_offset_initial:
        samples = reference_samples(scenario, float(plant.reset()[0]))
    else:
        samples = scenario.reference.sample(np.arange(scenario.n_samples) * scenario.dt)
    yr_range = (float(samples[:, 0].min()), float(samples[:, 0].max()))
    facts = plant.facts(linearise=True)
    sensor = scenario.disturbances.sensor
    context = FlightContext(
        scenario.T,
        scenario.dt,
        yr_range,
        facts.u_range,
        cast("tuple[float, float, float]", tuple(float(v) for v in sensor.noise))
        if sensor
        else (0.0, 0.0, 0.0),
        scenario.assumption3(facts),
    )
    return (
        controller_class(scenario.controller_type).advice(scenario.controller, context)
        + plant.companion.advice(facts, samples)
        + assumption3_at_condition(scenario, facts)
        + [
            f"reference: {why}: trials will likely stop because of the reference"
            for why in reference_limits(scenario, facts, facts.model)
        ]
        + [f"actuator: {why}" for why in actuator_limits(scenario, facts, facts.model)]
        + unevaluated(scenario.requirements, scenario.trials)
    )
