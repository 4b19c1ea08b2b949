"""What the report says of the AILC: its settings (the choices the paper leaves open) and
its own verdicts (the estimates, what P_hat learned, the robust gain 1/Delta_k)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ailc.controllers.ailc_config import AILCConfig
from ailc.core.errors import AILCError
from ailc.core.findings import THRESHOLDS, Finding, complete_rows, first_diverged, growth, rule, tail
from ailc.core.units import fmt
from ailc.plants.facts import Assumption3, ModelParams

__all__ = ["choices", "findings", "P_SIGN_TEXT"]

_ESTIMATES = ("w1_norm", "w2_norm", "w3_norm", "S1", "S2", "S3", "P1", "P2")

P_SIGN_TEXT = {
    "lyapunov": "Lyapunov-consistent: P1_hat_dot = -G3 yr_dot z1, P2_hat_dot = -G8 alpha2_dot z3. With "
    "alpha1 = ... + P1_hat yr_dot the z1 equation leaves a1 z1 yr_dot (P1_hat - P1); only the "
    "minus sign cancels it against a1 G3^-1 P1~ P1_hat_dot in V_dot (likewise for P2 with a3 "
    "and alpha2_dot).",
    "as_printed": "as printed in eq. 24 and 26 (P_hat_dot = +G ... z); this sign does not cancel the "
    "P-terms in V_dot (see docs/DESIGN.md), so the paper's stability proof does not cover it.",
}


def choices(c: AILCConfig) -> list[tuple[str, str]]:
    """(setting, value) rows for the report; what the paper leaves open is marked."""
    ranges = ", ".join(f"{k} {tuple(round(v, 4) for v in c.ranges[k])} b = {c.widths[k]:g}" for k in c.ranges)
    projection = ", ".join(
        x
        for x in (
            f"P1 in {c.P1_bounds}" if c.P1_bounds else "",
            f"P2 in {c.P2_bounds}" if c.P2_bounds else "",
            f"S_hat <= {c.S_max}" if c.S_max else "",
        )
        if x
    )
    return [
        (
            "Delta_k = a/k^l (paper: a, l not given)",
            f"a = {c.delta_a:g}, l = {c.delta_l}, floor = {c.delta_floor:g}"
            + (
                " (no floor: the robust gain 1/Delta_k grows like k^l)"
                if c.delta_floor == 0
                else f" (1/Delta_k never exceeds {1 / c.delta_floor:g})"
            ),
        ),
        ("P-law sign (paper: eq. 24/26 print +)", P_SIGN_TEXT[c.p_sign]),
        (
            "alpha1_dot, alpha2_dot (paper: not said)",
            f"first-order command filter, tau = {c.tau:g} s"
            if c.derivative == "filter"
            else "backward difference over dt",
        ),
        (
            "RBF basis (paper: not spelled out)",
            f"{c.nodes} Gaussian nodes, xi_j = exp(-sum (z_m - c_jm)^2 / (2 b_m^2)), "
            "centres evenly spaced per input: "
            + ranges
            + ("; time t is an extra input of every network" if c.time_input else ""),
        ),
        (
            "projection",
            ("P1, P2 on [1/a_iM, 1/a_im] from the bounds of Assumption 3; " if c.P_from_assumption3 else "")
            + (projection or "none (as in the paper)"),
        ),
    ]


def findings(
    rows: list[dict], config: AILCConfig, model: ModelParams | None, bounds: Assumption3
) -> list[Finding]:
    """The AILC's own verdicts on a campaign's trial rows."""
    resolved = config.resolved(bounds) if bounds else config
    out = [_estimates(rows[-1]), _estimates_bounded(rows, resolved)]
    if model is not None and model.Lbar_a and model.M_delta:
        out.append(_p_estimates(rows, model, resolved))
    out.append(_robust_gain(rows))
    return out


@rule("estimates", "yes when every estimate at the end of the last trial is finite, else no")
def _estimates_rule(n: dict) -> str:
    return "yes" if n["finite_at_end"] else "no"


def _estimates(r: dict) -> Finding:
    """The estimates at the end of the last trial (S_hat only grows: its law is z^2/Delta_k >= 0)."""
    num = {f"final_{k}": r[k] for k in _ESTIMATES}
    num["final_inv_delta"] = 1.0 / r["delta_k"]
    num["finite_at_end"] = all(math.isfinite(r[k]) for k in _ESTIMATES)
    return _estimates_rule.judge(
        num,
        lambda v: (
            f"At the end of trial {r['trial']}: |w1| {fmt(r['w1_norm'])}, |w2| {fmt(r['w2_norm'])}, "
            f"|w3| {fmt(r['w3_norm'])}, S = ({fmt(r['S1'])}, {fmt(r['S2'])}, {fmt(r['S3'])}), "
            f"P = ({fmt(r['P1'])}, {fmt(r['P2'])}); robust gain 1/Delta_k = {1 / r['delta_k']:.4g}."
        ),
    )


def _at_bounds(last: dict, config: AILCConfig) -> list[str]:
    """Estimates that end the campaign on a projection bound (their boundedness is the
    projection's, not the adaptive law's)."""
    limits = {name: box for name, box in (("P1", config.P1_bounds), ("P2", config.P2_bounds)) if box}
    if config.S_max:
        limits.update({f"S{i + 1}": (b,) for i, b in enumerate(config.S_max)})
    return [
        f"{name} = {b:.4g}"
        for name, box in limits.items()
        for b in box
        if math.isclose(last[name], b, rel_tol=1e-9, abs_tol=1e-12)
    ]


@rule(
    "estimates_bounded",
    "no when an estimate became non-finite; n/a with fewer than 2 complete trials; "
    "partly when an estimate ends held at its projection bound (bounded by the projection, not by its law) "
    "or the norm of all estimates grows more than x1.05 over the last 20% of the trials; else yes",
)
def _estimates_bounded_rule(n: dict) -> str:
    if not n["finite"]:
        return "no"
    if n["norm_growth"] is None:
        return "n/a"
    if n["at_projection_bound"] or n["norm_growth"] > THRESHOLDS["estimates_growth"]:
        return "partly"
    return "yes"


def _estimates_bounded(rows: list[dict], config: AILCConfig) -> Finding:
    """Every estimate finite in every trial, and the norm of (|w1|, |w2|, |w3|, S1..S3, P1, P2)
    over the last 20% of the complete trials (:func:`_estimates_bounded_rule`)."""
    complete = complete_rows(rows)
    est = np.array([[r[k] for k in _ESTIMATES] for r in rows], dtype=float)
    finite = bool(np.all(np.isfinite(est)))
    num: dict[str, Any] = {  # (a finding's numbers: JSON values of several kinds)
        "finite": finite,
        "norm_growth": None,
        "growth": {},
        "at_projection_bound": [],
        "final": {k: float(rows[-1][k]) for k in _ESTIMATES},
    }
    if len(complete) >= 2 and finite:
        t = tail(np.array([[r[k] for k in _ESTIMATES] for r in complete], dtype=float))
        num["tail_trials"] = [int(complete[-len(t)]["trial"]), int(complete[-1]["trial"])]
        num["norm_growth"] = growth(np.linalg.norm(t, axis=1))
        num["growth"] = {k: growth(np.abs(t[:, i])) for i, k in enumerate(_ESTIMATES)}
        num["at_projection_bound"] = _at_bounds(complete[-1], config)

    def words(v: str) -> str:
        if v == "no":
            return "An estimate became non-finite."
        if v == "n/a":
            return "Too few complete trials to say."
        g: dict[str, float] = {k: x for k, x in num["growth"].items() if x is not None}
        fastest = max(g, key=g.__getitem__) if g else None
        text = (
            f"All finite; the norm of all estimates changed x{num['norm_growth']:.3g} over trials "
            f"{num['tail_trials'][0]}-{num['tail_trials'][1]}"
            + (f" (fastest: {fastest} x{g[fastest]:.3g})" if fastest else "")
        )
        if num["at_projection_bound"]:
            text += (
                f"; held by the projection: {', '.join(num['at_projection_bound'])} (bounded by the "
                "projection, not by its adaptive law)"
            )
        elif v == "partly":
            text += f"; still growing (more than x{THRESHOLDS['estimates_growth']:g})"
        return text + "."

    return _estimates_bounded_rule.judge(num, words)


@rule(
    "p_estimates",
    "n/a without a complete trial; no when an estimate has the wrong sign or ends more than "
    "a factor 10 from the value it estimates (P1 = 1/Lbar_a, P2 = 1/M_delta); partly when it ends held at "
    "its projection bound or more than 50% from it; else yes",
)
def _p_estimates_rule(n: dict) -> str:
    if n["trial"] is None:
        return "n/a"
    worst = "yes"
    for name in ("P1", "P2"):
        est, true = n[f"final_{name}"], n[f"true_{name}"]
        factor = THRESHOLDS["estimate_factor"]
        if est is None or est * true <= 0 or not 1 / factor <= est / true <= factor:  # (None: NaN)
            return "no"
        if name in n["pinned"] or abs(est / true - 1.0) > THRESHOLDS["estimate_near"]:
            worst = "partly"
    return worst


def _p_estimates(rows: list[dict], model: ModelParams, config: AILCConfig) -> Finding:
    """What P_hat learned by the last complete trial, against the values it estimates (P1 = 1/a1,
    P2 = 1/a3), and whether a projection held it (:func:`_p_estimates_rule`)."""
    complete = complete_rows(rows)
    r = complete[-1] if complete else None
    num: dict[str, Any] = {  # (a finding's numbers: JSON values of several kinds)
        "trial": r["trial"] if r else None,
        "true_P1": 1.0 / model.Lbar_a,
        "true_P2": 1.0 / model.M_delta,
        "final_P1": r["P1"] if r else None,
        "final_P2": r["P2"] if r else None,
        "pinned": [b.split(" ")[0] for b in _at_bounds(r, config) if b.startswith("P")] if r else [],
    }

    def words(v: str) -> str:
        if v == "n/a":
            return "No complete trial: nothing to say about what P_hat learned."
        parts = []
        for name, what in (("P1", "1/Lbar_a"), ("P2", "1/M_delta")):
            est, true = num[f"final_{name}"], num[f"true_{name}"]
            held = " (held at its projection bound)" if name in num["pinned"] else ""
            parts.append(f"{name}_hat = {fmt(est)} against {what} = {true:.3g}, x{est / true:.3g}{held}")
        tail_words = {
            "yes": "both estimate their values (within 50%)",
            "partly": ("at least one is held by its projection or ends more than 50% from its value"),
            "no": "one went to the wrong sign or ended more than a factor 10 from its value",
        }[v]
        return f"At the end of trial {num['trial']}: " + "; ".join(parts) + f": {tail_words}."

    return _p_estimates_rule.judge(num, words)


@rule(
    "robust_gain",
    "yes when no trial diverged (the growing robust gain 1/Delta_k did not destabilise the "
    "loop "
    "within the trials run); undetermined when one diverged: only a re-flight with 1/Delta_k held at the "
    "previous trial's value (ailc explain) can tell whether its growth is the cause",
)
def _robust_gain_rule(n: dict) -> str:
    return "yes" if n["diverged_trial"] is None else "undetermined"


def _robust_gain(rows: list[dict]) -> Finding:
    """The robust term's gain 1/Delta_k: the trials it grew over, and its value in a failing trial
    and the one before (:func:`_robust_gain_rule`)."""
    inv = np.array([1.0 / r["delta_k"] for r in rows])
    div = first_diverged(rows)
    k = div["trial"] if div else None
    num: dict[str, Any] = {  # (a finding's numbers: JSON values of several kinds)
        "inv_delta_last": float(inv[-1]),
        "diverged_trial": k,
        "inv_delta_failed": float(inv[k - 1]) if k else None,
        "inv_delta_before": float(inv[k - 2]) if k and k >= 2 else None,
    }

    def words(v: str) -> str:
        if v == "yes":
            capped = len(inv) > 1 and inv[-1] == inv[-2]
            cap = int(np.argmax(inv == inv[-1])) + 1
            return (
                f"1/Delta_k grew to {inv[-1]:.4g}"
                + (f" (held there by the floor from trial {cap} on)" if capped else "")
                + f" without destabilising the loop within the {len(rows)} trials run."
            )
        assert k is not None  # (undetermined: trial k diverged)
        text = f"Trial {k} diverged with 1/Delta_k = {num['inv_delta_failed']:.4g}"
        before = num["inv_delta_before"]
        if before is None:
            return text + (
                " (the first trial: the gain had not grown); from these numbers alone whether "
                "it is the cause is undetermined (the re-flights of the cause finding, or ailc "
                "explain, say)."
            )
        if before == num["inv_delta_failed"]:
            return (
                text + f", unchanged from trial {k - 1}, which ran to its end: its growth into trial {k} "
                "is not the cause (it did not grow); whether its level is, from these numbers alone, is "
                "undetermined (the re-flights of the cause finding, or ailc explain, say)."
            )
        return (
            text + f", against {before:.4g} in trial {k - 1}, which ran to its end; from these numbers "
            "alone whether its growth is the cause is undetermined (a re-flight with it held says: the "
            "cause finding, or ailc explain)."
        )

    return _robust_gain_rule.judge(num, words)


def advice(c: AILCConfig, context) -> list[str]:
    """Warnings before flying (``context``: a :class:`ailc.controllers.base.FlightContext`): a time
    network that does not span the trial [0, T] (s), a gamma network whose centres the reference
    leaves (issue 11 reports a 60 s reference with the time network left on [0, 20] s at 81% of
    trial 1's error after 15 trials, and nothing said so), and a sensor noise that the laws'
    derivative chain amplifies beyond the actuator's travel (:func:`noise_gains`)."""
    out = []
    T = context.T
    if c.time_input:
        lo, hi = c.ranges["time"]
        if lo > 0.0 or hi < T:
            out.append(
                f"controller.rbf.time.range [{lo:g}, {hi:g}] s does not span the trial [0, {T:g}] s: "
                "the time network cannot tell the instants outside it apart (learning stalls there)"
            )
    glo, ghi = c.ranges["gamma"]
    ylo, yhi = context.yr_range
    if ylo < glo or yhi > ghi:
        out.append(
            f"controller.rbf.gamma.range [{glo:g}, {ghi:g}] rad does not contain the reference's "
            f"[{ylo:.4g}, {yhi:.4g}] rad: gamma near the reference lies beyond the network's last "
            "centre"
        )
    return out + _noise_advice(c, context)


def noise_gains(c: AILCConfig, dt: float) -> tuple[float, float, float]:
    """How far a one-sample step in the measured gamma, alpha, q moves u at once (rad of u per rad,
    rad, rad/s), through laws (21)-(23) and the command filters' derivatives (1/tau for a step),
    at the first trial's estimates (the networks' own slopes left out): g_i = c_i + S_i/Delta_1
    (the error gains), P2 = P2_hat's initial value put in its projection box; then
    du/dgamma = g1 (g3/tau + |P2|/tau^2 + g2 g3 + 1) + g3,
    du/dalpha = g2 (g3 + |P2|/tau) + 1, du/dq = g3 (the backstepping differentiates gamma twice).
    With the backward difference, 1/tau is 1/dt."""
    inv_delta = 1.0 / max(c.delta_a, c.delta_floor)
    g1, g2, g3 = (ci + si * inv_delta for ci, si in zip((c.c1, c.c2, c.c3), c.S_0))
    p2 = abs(min(max(c.P_0[1], c.P2_bounds[0]), c.P2_bounds[1]) if c.P2_bounds else c.P_0[1])
    rate = 1.0 / (c.tau if c.derivative == "filter" else dt)
    return (g1 * (g3 * rate + p2 * rate * rate + g2 * g3 + 1.0) + g3, g2 * (g3 + p2 * rate) + 1.0, g3)


#: a sensor noise whose one-sample effect on u is this fraction of the actuator's travel is warned of
NOISE_SHARE = 0.1


def _noise_advice(c: AILCConfig, context) -> list[str]:
    """The sensor noise's effect on u (:func:`noise_gains` x sigma per channel) against the actuator's
    travel: warned when it is more than :data:`NOISE_SHARE` of it."""
    if not any(context.sensor_noise) or context.u_range is None:
        return []
    try:
        c = c.resolved(context.bounds)  # (the P boxes from Assumption 3, as the controller flies them)
    except AILCError:
        pass  # (reported by the checks that build the controller)
    travel = context.u_range[1] - context.u_range[0]
    gains = noise_gains(c, context.dt)
    effect = [g * s for g, s in zip(gains, context.sensor_noise)]
    worst = max(range(3), key=lambda i: effect[i])
    if effect[worst] <= NOISE_SHARE * travel:
        return []
    names = ("gamma", "alpha", "q")
    return [
        f"disturbances.sensor.noise: a noise of {context.sensor_noise[worst]:g} on the measured "
        f"{names[worst]} moves u by about {effect[worst]:.3g} rad in one sample (x{gains[worst]:.3g}: "
        "the "
        "laws 21-23 differentiate the measured state through the command filters), more than "
        f"{100 * NOISE_SHARE:g}% of the elevator's travel ({travel:.3g} rad): the loop is likely to "
        "saturate or diverge at once; a smaller noise, slower command filters (a larger "
        "controller.derivative.tau) or smaller gains c1-c3 lower it"
    ]
