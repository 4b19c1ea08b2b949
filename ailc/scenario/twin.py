"""The reduced twin of a plant, and what a reduced-model parameter set means.

The *twin* is the paper's reduced model (eq. 2) with the parameters identified from a plant
at its trim point (:class:`ailc.commands.identify.fit.Identification`), started at the plant's initial
state, without uncertainty terms, sampled at the scenario's dt; reference, controller,
trials and divergence bounds are the scenario's own (:func:`twin_scenario`).
:func:`model_properties` says what a parameter set means for a control engineer;
:func:`open_loop_errors` compares two flown state histories.
"""

from __future__ import annotations

import math

import numpy as np

from ailc.core.errors import AILCError, ScenarioError
from ailc.plants.facts import Assumption3, ModelParams
from ailc.scenario.file import Scenario

__all__ = [
    "PAPER_PARAMS",
    "PAPER_X0",
    "PAPER_BOUNDS",
    "TWIN_SUBSTEPS",
    "twin_scenario",
    "model_properties",
    "open_loop_errors",
]

#: the paper's section-4 airframe (ModelParams' defaults are exactly these)
PAPER_PARAMS = ModelParams()
#: the paper's initial state x(0) = [0 0 0] (gamma, alpha, q)
PAPER_X0 = (0.0, 0.0, 0.0)
#: the paper's Assumption-3 upper bounds (section 4: a1M = 0.74, a3M = 0.36)
PAPER_BOUNDS = Assumption3(a1_max=0.74, a3_max=0.36)
#: RK4 sub-steps per sample of the twin (identify.replay uses the same)
TWIN_SUBSTEPS = 2


def twin_scenario(
    scenario: Scenario,
    params: ModelParams,
    x0,
    name_suffix: str = "reduced_twin",
    plant_bounds: Assumption3 | None = None,
) -> Scenario:
    """The scenario with its plant replaced by the reduced model ``params`` started at ``x0``.

    No uncertainty terms; RK4 with :data:`TWIN_SUBSTEPS` sub-steps per sample at the
    scenario's dt; everything else (reference, controller, trials, divergence) unchanged.
    Assumption-3 bounds that the full plant supplies (``plant_bounds``, e.g. from its
    aircraft profile) are written into the twin's ``controller.bounds`` when the scenario's
    controller has none, so that both controllers derive the same projection from them. An
    identified parameter outside the schema (e.g. M_delta <= 0) is an AILCError.
    """
    changes = {
        "name": f"{scenario.name}_{name_suffix}",
        "description": (
            f"Reduced-model twin of {scenario.name}: the paper's model (eq. 2) with the "
            f"parameters identified from its plant, no uncertainty terms, started at the "
            f"plant's trim state."
        ),
        "plant": {
            "type": "reduced",
            "params": params.as_dict(),
            "substeps": TWIN_SUBSTEPS,
            "initial_state": [float(v) for v in x0],
        },
    }
    own = getattr(scenario.controller, "bounds", None)
    if own is not None and not own and plant_bounds:
        changes["controller.bounds"] = plant_bounds.as_dict()
    try:
        return scenario.with_overrides(changes, drop=("output",))
    except ScenarioError as err:
        raise AILCError(
            f"{scenario.source}: the identified reduced twin is not a valid model ({err.key}: {err.message})"
        ) from None


def model_properties(params: ModelParams, x0=(0.0, 0.0, 0.0)) -> dict:
    """What a reduced-model parameter set means for a control engineer (computed, not guessed).

    The (alpha, q) subsystem of eq. 2 at constant gamma is x_dot = A x + B u with
    A = [[-Lbar_a, 1], [M_alpha, M_q]], B = [0, M_delta]: its characteristic polynomial is
    s^2 + (Lbar_a - M_q) s + (-M_alpha - Lbar_a M_q). Returned (units in the names):
    eigenvalues, short-period natural frequency ``omega_n`` (rad/s) and damping ratio
    ``zeta`` (None when the roots are real and of opposite sign), ``sqrt_minus_M_alpha``
    (rad/s; None when M_alpha >= 0: statically unstable), unstable root and its time to
    double (s), damped period (s), flight-path lag 1/Lbar_a (s), steady alpha per rad of
    elevator M_delta/omega_n^2, and gamma_dot, q_dot at ``x0`` with u = 0 (rad/s, rad/s^2; 0
    when the model is trimmed there).
    """
    p = params
    A = np.array([[-p.Lbar_a, 1.0], [p.M_alpha, p.M_q]])
    eig = sorted(np.linalg.eigvals(A), key=lambda z: (z.real, z.imag))
    det, tr = float(np.linalg.det(A)), float(np.trace(A))
    wn, zeta = p.short_period()
    unstable = max(z.real for z in eig)
    gx, ax, qx = x0
    return {
        "statically_stable": p.M_alpha < 0,
        "sqrt_minus_M_alpha_radps": math.sqrt(-p.M_alpha) if p.M_alpha < 0 else None,
        "eigenvalues": [[float(z.real), float(z.imag)] for z in eig],
        "stable": det > 0 and tr < 0,
        "omega_n_radps": wn,
        "zeta": zeta,
        "damped_period_s": (
            2 * math.pi / (wn * math.sqrt(1 - zeta**2))
            if wn is not None and zeta is not None and zeta < 1  # (zeta is None when wn is)
            else None
        ),
        "unstable_root_per_s": float(unstable) if unstable > 0 else None,
        "time_to_double_s": math.log(2) / unstable if unstable > 0 else None,
        "path_lag_s": 1.0 / p.Lbar_a,
        "alpha_per_elevator": p.M_delta / det if det > 0 else None,
        "gamma_dot_at_x0_radps": p.Lbar_a * ax - (p.g / p.VT) * math.cos(gx) + p.Lbar_0,
        "q_dot_at_x0_radps2": p.M_alpha * ax + p.M_q * qx + p.M_0,
        "P1_true": 1.0 / p.Lbar_a,
        "P2_true": 1.0 / p.M_delta,
    }


def open_loop_errors(x_full: np.ndarray, x_twin: np.ndarray) -> dict:
    """Per state (gamma, alpha, q): rms and max of (full - twin), rms of the full plant's
    deviation from its initial value (the signal), and rms error / rms signal. Over the
    samples both flew."""
    m = min(len(x_full), len(x_twin))
    err = x_full[:m] - x_twin[:m]
    out: dict[str, int | dict[str, float | None]] = {"samples": int(m)}
    for i, name in enumerate(("gamma", "alpha", "q")):
        rms = float(np.sqrt(np.mean(err[:, i] ** 2)))
        sig = float(np.sqrt(np.mean((x_full[:m, i] - x_full[0, i]) ** 2)))
        out[name] = {
            "rms": rms,
            "max": float(np.max(np.abs(err[:, i]))),
            "rms_signal": sig,
            "relative": rms / sig if sig > 0 else None,
        }
    return out
