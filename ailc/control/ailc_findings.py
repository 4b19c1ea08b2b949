"""What the report says of the AILC: its settings (the choices the paper leaves open) and
its own verdicts (the estimates, what P_hat learned, the robust gain 1/Delta_k)."""

from __future__ import annotations

import math

import numpy as np

from ..findings import THRESHOLDS, Finding, complete_rows, first_diverged, growth, tail, yes_no
from ..plants.facts import Assumption3, ModelParams
from ..units import fmt
from .ailc_config import AILCConfig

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
    projection = ", ".join(x for x in (
        f"P1 in {c.P1_bounds}" if c.P1_bounds else "", f"P2 in {c.P2_bounds}" if c.P2_bounds else "",
        f"S_hat <= {c.S_max}" if c.S_max else "") if x)
    return [
        ("Delta_k = a/k^l (paper: a, l not given)",
         f"a = {c.delta_a:g}, l = {c.delta_l}, floor = {c.delta_floor:g}"
         + (" (no floor: the robust gain 1/Delta_k grows like k^l)" if c.delta_floor == 0 else
            f" (1/Delta_k never exceeds {1 / c.delta_floor:g})")),
        ("P-law sign (paper: eq. 24/26 print +)", P_SIGN_TEXT[c.p_sign]),
        ("alpha1_dot, alpha2_dot (paper: not said)",
         f"first-order command filter, tau = {c.tau:g} s" if c.derivative == "filter"
         else "backward difference over dt"),
        ("RBF basis (paper: not spelled out)",
         f"{c.nodes} Gaussian nodes, xi_j = exp(-sum (z_m - c_jm)^2 / (2 b_m^2)), "
         "centres evenly spaced per input: " + ranges + ("; time t is an extra input of every network"
                                                         if c.time_input else "")),
        ("projection",
         ("P1, P2 on [1/a_iM, 1/a_im] from the bounds of Assumption 3; " if c.P_from_assumption3 else "")
         + (projection or "none (as in the paper)")),
    ]


def findings(rows: list[dict], config: AILCConfig, model: ModelParams | None,
             bounds: Assumption3) -> list[Finding]:
    """The AILC's own verdicts on a campaign's trial rows."""
    out = [_estimates(rows[-1]), _estimates_bounded(rows, config.resolved(bounds) if bounds else config)]
    if model is not None and model.Lbar_a and model.M_delta:
        out.append(_p_estimates(rows[-1], model))
    out.append(_robust_gain(rows))
    return out


def _estimates(r: dict) -> Finding:
    """The estimates at the end of the last trial (S_hat only grows: its law is z^2/Delta_k >= 0)."""
    num = {f"final_{k}": r[k] for k in _ESTIMATES}
    num["final_inv_delta"] = 1.0 / r["delta_k"]
    finite = all(math.isfinite(r[k]) for k in _ESTIMATES)
    return Finding("estimates", yes_no(finite),
                   f"At the end of trial {r['trial']}: |w1| {fmt(r['w1_norm'])}, |w2| {fmt(r['w2_norm'])}, "
                   f"|w3| {fmt(r['w3_norm'])}, S = ({fmt(r['S1'])}, {fmt(r['S2'])}, {fmt(r['S3'])}), "
                   f"P = ({fmt(r['P1'])}, {fmt(r['P2'])}); robust gain 1/Delta_k = {1 / r['delta_k']:.4g}.",
                   num)


def _at_bounds(last: dict, config: AILCConfig) -> list[str]:
    """Estimates that end the campaign on a projection bound (their boundedness is the
    projection's, not the adaptive law's)."""
    limits = {name: box for name, box in (("P1", config.P1_bounds), ("P2", config.P2_bounds)) if box}
    if config.S_max:
        limits.update({f"S{i + 1}": (b,) for i, b in enumerate(config.S_max)})
    return [f"{name} = {b:.4g}" for name, box in limits.items() for b in box
            if math.isclose(last[name], b, rel_tol=1e-9, abs_tol=1e-12)]


def _estimates_bounded(rows: list[dict], config: AILCConfig) -> Finding:
    """Every estimate finite in every trial, and the norm of (|w1|, |w2|, |w3|, S1..S3, P1, P2)
    growing at most x1.05 over the last 20% of the trials: yes; finite but growing: partly."""
    complete = complete_rows(rows)
    est = np.array([[r[k] for k in _ESTIMATES] for r in rows], dtype=float)
    finite = bool(np.all(np.isfinite(est)))
    num = {"finite": finite, "norm_growth": None, "growth": {}, "at_projection_bound": [],
           "final": {k: float(rows[-1][k]) for k in _ESTIMATES}}
    if len(complete) >= 2 and finite:
        t = tail(np.array([[r[k] for k in _ESTIMATES] for r in complete], dtype=float))
        num["tail_trials"] = [int(complete[-len(t)]["trial"]), int(complete[-1]["trial"])]
        num["norm_growth"] = growth(np.linalg.norm(t, axis=1))
        num["growth"] = {k: growth(np.abs(t[:, i])) for i, k in enumerate(_ESTIMATES)}
        num["at_projection_bound"] = _at_bounds(complete[-1], config)
    if not finite:
        return Finding("estimates_bounded", "no", "An estimate became non-finite.", num)
    if num["norm_growth"] is None:
        return Finding("estimates_bounded", "n/a", "Too few complete trials to say.", num)
    g = {k: x for k, x in num["growth"].items() if x is not None}
    fastest = max(g, key=g.get) if g else None
    text = (f"All finite; the norm of all estimates changed x{num['norm_growth']:.3g} over trials "
            f"{num['tail_trials'][0]}-{num['tail_trials'][1]}" + (f" (fastest: {fastest} x{g[fastest]:.3g})"
                                                                  if fastest else ""))
    if num["at_projection_bound"]:
        text += f"; held by the projection: {', '.join(num['at_projection_bound'])}"
    return Finding("estimates_bounded",
                   "yes" if num["norm_growth"] <= THRESHOLDS["estimates_growth"] else "partly",
                   text + ".", num)


def _p_estimates(r: dict, model: ModelParams) -> Finding:
    """What P_hat learned, against the values it estimates (P1 = 1/a1, P2 = 1/a3)."""
    p1, p2 = 1.0 / model.Lbar_a, 1.0 / model.M_delta
    pairs = (("P1", r["P1"], p1), ("P2", r["P2"], p2))
    factor = THRESHOLDS["estimate_factor"]
    wrong = [name for name, est, true in pairs if est * true <= 0]
    far = [name for name, est, true in pairs if name not in wrong and not 1 / factor <= est / true <= factor]
    return Finding("p_estimates", yes_no(not wrong and not far),
                   f"P_hat estimates 1/a: P1_hat = {fmt(r['P1'])} (1/Lbar_a = {p1:.3g}), "
                   f"P2_hat = {fmt(r['P2'])} (1/M_delta = {p2:.3g})"
                   + (f"; {' and '.join(wrong)} went to the wrong sign" if wrong else "")
                   + (f"; {' and '.join(far)} ended more than a factor {factor:g} from it" if far else "")
                   + ".",
                   {"true_P1": p1, "true_P2": p2})


def _robust_gain(rows: list[dict]) -> Finding:
    """The robust term's gain 1/Delta_k: did it destabilise the sampled loop?"""
    inv = np.array([1.0 / r["delta_k"] for r in rows])
    div = first_diverged(rows)
    num = {"inv_delta_last": float(inv[-1]), "robust_limit_trial": None}
    if div and div["trial"] == 1:
        return Finding("robust_gain", "no", f"The loop failed in trial 1 already (1/Delta_1 = {inv[0]:.4g}): "
                       "not the growth of the robust gain, but the design itself at this sample rate.", num)
    if div:
        k = div["trial"]
        num["robust_limit_trial"] = k - 1
        return Finding("robust_gain", "no", f"The sampled loop lost stability in trial {k} with 1/Delta_k = "
                       f"{inv[k - 1]:.4g}: the highest trial before it is {k - 1} "
                       f"(1/Delta_k = {inv[k - 2]:.4g}).", num)
    capped = len(inv) > 1 and inv[-1] == inv[-2]
    cap = int(np.argmax(inv == inv[-1])) + 1
    return Finding("robust_gain", "yes", f"1/Delta_k grew to {inv[-1]:.4g}"
                   + (f" (held there by the floor from trial {cap} on)" if capped else "")
                   + f" without destabilising the sampled loop within the {len(rows)} trials run.", num)


def advice(c: AILCConfig, T: float, yr_range: tuple[float, float]) -> list[str]:
    """Warnings before flying: a time network that does not span the trial [0, T] (s), and a
    gamma network whose centres the reference (``yr_range``, rad) leaves (issue 11 reports a
    60 s reference with the time network left on [0, 20] s at 81% of trial 1's error after
    15 trials, and nothing said so)."""
    out = []
    if c.time_input:
        lo, hi = c.ranges["time"]
        if lo > 0.0 or hi < T:
            out.append(f"controller.rbf.time.range [{lo:g}, {hi:g}] s does not span the trial [0, {T:g}] s: "
                       "the time network cannot tell the instants outside it apart (learning stalls there)")
    glo, ghi = c.ranges["gamma"]
    ylo, yhi = yr_range
    if ylo < glo or yhi > ghi:
        out.append(f"controller.rbf.gamma.range [{glo:g}, {ghi:g}] rad does not contain the reference's "
                   f"[{ylo:.4g}, {yhi:.4g}] rad: gamma near the reference lies beyond the network's last "
                   "centre")
    return out
