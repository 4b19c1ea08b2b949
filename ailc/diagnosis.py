"""Plain-words verdicts on a campaign: does it learn, does u settle, is u physical, did it
diverge, what did the growing robust gain 1/Delta_k do. Used by the report and saved in
summary.json (so a regression test can read every number)."""

from __future__ import annotations

import math

import numpy as np

from .results import CampaignResult

__all__ = ["diagnose", "LEARNING_BAR", "JSBSIM_BAR", "PHYSICAL_ELEVATOR_RAD", "bar_text"]

#: the learning bar of a working reduced-model scenario: last max|z1| <= 5% of the first,
#: max|u| not growing over the last 100 trials, nothing diverged
LEARNING_BAR = {"z1_ratio": 0.05, "u_window": 100, "u_growth_tolerance": 1.01}
#: the learning bar on JSBSim: over 50 or more trials, rms z1 of the last trial <= 10% of the
#: first's and max|z1| <= 20%, V_T within 1 m/s of trim in every trial, nothing diverged
JSBSIM_BAR = {"rms_ratio": 0.10, "z1_ratio": 0.20, "max_abs_dV": 1.0, "min_trials": 50}


def bar_text(plant: str) -> str:
    """The learning bar that applies to ``plant``, in words."""
    if plant == "jsbsim":
        return ("rms z1 of the last trial <= 10% of the first's, max|z1| <= 20%, V_T within 1 m/s of trim in "
                "every trial, at least 50 trials, nothing diverged")
    return ("last max|z1| <= 5% of the first, max|u| not growing over the last 100 trials, nothing diverged, "
            "every planned trial run")
#: a generous physical bound on a pitch-control deflection (real elevators: 0.3-0.6 rad)
PHYSICAL_ELEVATOR_RAD = 0.6


def _fmt(x: float) -> str:
    return f"{x:.3g}" if math.isfinite(x) else str(x)


def diagnose(result: CampaignResult, *, model_params: dict | None = None, bounds: dict | None = None) -> dict:
    """Return {"findings": [{"key", "ok", "text"}...], "numbers": {...}} for ``result``.

    ``model_params`` (Lbar_a, M_delta...) and ``bounds`` (a1_min, a1_max, a3_min, a3_max)
    enable the Assumption-3 check.
    """
    rows = [r for r in result.rows]
    complete = [r for r in rows if not r["diverged"]]
    z1 = np.array([r["max_abs_z1"] for r in rows])
    umax = np.array([r["max_abs_u"] for r in rows])
    num: dict = {"trials_run": len(rows), "trials_planned": result.trials_planned}
    findings = []

    def add(key, ok, text):
        findings.append({"key": key, "ok": ok, "text": text})

    # Divergence.
    div = [r for r in rows if r["diverged"]]
    num["diverged_trial"] = div[0]["trial"] if div else None
    if div:
        r = div[0]
        add("stability", False, f"The campaign stopped: trial {r['trial']} diverged at t = {r['stop_time']:.4f} s "
            f"({r['reason']}). 1/Delta_k was {1 / r['delta_k']:.4g} in that trial.")
    else:
        add("stability", True, f"All {len(rows)} trials ran without diverging.")

    # Learning.
    if complete:
        first, last = complete[0], complete[-1]
        ratio = last["max_abs_z1"] / first["max_abs_z1"] if first["max_abs_z1"] > 0 else math.nan
        rms_ratio = last["rms_z1"] / first["rms_z1"] if first["rms_z1"] > 0 else math.nan
        num.update(first_max_abs_z1=first["max_abs_z1"], last_max_abs_z1=last["max_abs_z1"], z1_ratio=ratio,
                   first_rms_z1=first["rms_z1"], last_rms_z1=last["rms_z1"], rms_ratio=rms_ratio,
                   last_complete_trial=last["trial"])
        if len(complete) < 2:
            add("learning", False, f"Only one complete trial: nothing to say about learning "
                f"(max|z1| = {_fmt(first['max_abs_z1'])} rad).")
        else:
            verdict = ("learns" if ratio <= 0.2 else "learns only partly" if ratio <= 0.5 else "does not learn")
            add("learning", ratio <= 0.2,
                f"max|z1| went from {_fmt(first['max_abs_z1'])} rad (trial {first['trial']}) to "
                f"{_fmt(last['max_abs_z1'])} rad (trial {last['trial']}), {100 * ratio:.3g}% of the first; rms z1 "
                f"from {_fmt(first['rms_z1'])} to {_fmt(last['rms_z1'])} rad ({100 * rms_ratio:.3g}%): the controller {verdict}.")
        best = int(np.argmin(z1)) if len(z1) else 0
        num["best_trial"], num["best_max_abs_z1"] = int(rows[best]["trial"]), float(z1[best])

    # Control effort settles?
    if len(complete) >= 2:
        w = min(LEARNING_BAR["u_window"], len(complete))
        window = np.array([r["max_abs_u"] for r in complete[-w:]])
        growth = window[-1] / window[0] if window[0] > 0 else math.nan
        num.update(u_window=w, u_growth=growth, u_window_start=float(window[0]), u_window_end=float(window[-1]))
        ok = growth <= LEARNING_BAR["u_growth_tolerance"]
        add("u_settles", ok, f"Over the last {w} complete trials max|u| went from {_fmt(window[0])} to "
            f"{_fmt(window[-1])} rad (x{growth:.3g}): it {'does not grow' if ok else 'keeps growing'}.")

    # Physical control.
    if len(umax):
        peak = float(np.nanmax(umax)) if np.any(np.isfinite(umax)) else math.inf
        num["max_abs_u_overall"] = peak
        num["max_abs_u_last"] = complete[-1]["max_abs_u"] if complete else math.nan
        ok = peak <= PHYSICAL_ELEVATOR_RAD
        add("u_physical", ok, (f"The largest control demand is {_fmt(peak)} rad ({_fmt(math.degrees(peak))} deg)"
            + ("." if ok else f": far beyond any elevator (real ones deflect {PHYSICAL_ELEVATOR_RAD} rad at most); "
               "the design is only meaningful here as mathematics, not as a flyable control law.")))

    # Estimates bounded? (S_hat only grows: its law is z^2/Delta_k >= 0.)
    if rows:
        r = rows[-1]
        num.update({f"final_{k}": r[k] for k in ("w1_norm", "w2_norm", "w3_norm", "S1", "S2", "S3", "P1", "P2")})
        num["final_inv_delta"] = 1.0 / r["delta_k"]
        finite = all(math.isfinite(r[k]) for k in ("w1_norm", "w2_norm", "w3_norm", "S1", "S2", "S3", "P1", "P2"))
        add("estimates", finite, f"At the end of trial {r['trial']}: |w1| {_fmt(r['w1_norm'])}, |w2| {_fmt(r['w2_norm'])}, "
            f"|w3| {_fmt(r['w3_norm'])}, S = ({_fmt(r['S1'])}, {_fmt(r['S2'])}, {_fmt(r['S3'])}), "
            f"P = ({_fmt(r['P1'])}, {_fmt(r['P2'])}); robust gain 1/Delta_k = {1 / r['delta_k']:.4g}.")

    # What P_hat learned, against the values it estimates (P1 = 1/a1, P2 = 1/a3).
    if model_params and rows and model_params.get("Lbar_a") and model_params.get("M_delta"):
        r = rows[-1]
        p1, p2 = 1.0 / model_params["Lbar_a"], 1.0 / model_params["M_delta"]
        num.update(true_P1=p1, true_P2=p2)
        wrong = [name for name, est, true in (("P1", r["P1"], p1), ("P2", r["P2"], p2)) if est * true <= 0]
        far = [name for name, est, true in (("P1", r["P1"], p1), ("P2", r["P2"], p2))
               if name not in wrong and not 0.1 <= est / true <= 10]
        add("p_estimates", not wrong and not far, f"P_hat estimates 1/a: P1_hat = {_fmt(r['P1'])} (1/Lbar_a = {p1:.3g}), "
            f"P2_hat = {_fmt(r['P2'])} (1/M_delta = {p2:.3g})"
            + (f"; {' and '.join(wrong)} went to the wrong sign" if wrong else "")
            + (f"; {' and '.join(far)} ended more than a factor 10 from it" if far else "") + ".")

    # The robust term's gain 1/Delta_k: did it destabilise the sampled loop?
    if rows:
        inv = np.array([1.0 / r["delta_k"] for r in rows])
        capped = len(inv) > 1 and inv[-1] == inv[-2]
        num["inv_delta_last"] = float(inv[-1])
        if div and div[0]["trial"] == 1:
            num["robust_limit_trial"] = None
            add("robust_gain", False, f"The loop failed in trial 1 already (1/Delta_1 = {inv[0]:.4g}): not the growth of "
                "the robust gain, but the design itself at this sample rate.")
        elif div:
            k = div[0]["trial"]
            num["robust_limit_trial"] = k - 1
            add("robust_gain", False, f"The sampled loop lost stability in trial {k} with 1/Delta_k = {inv[k - 1]:.4g}: "
                f"the highest trial before it is {k - 1} (1/Delta_k = {inv[k - 2]:.4g}).")
        else:
            num["robust_limit_trial"] = None
            cap = int(np.argmax(inv == inv[-1])) + 1
            add("robust_gain", True, f"1/Delta_k grew to {inv[-1]:.4g}"
                + (f" (held there by the floor from trial {cap} on)" if capped else "")
                + f" without destabilising the sampled loop within the {len(rows)} trials run.")

    # Assumption 3.
    if model_params and bounds:
        a1, a3 = model_params.get("Lbar_a"), model_params.get("M_delta")
        bad = []
        for name, val in (("a1", a1), ("a3", a3)):
            lo, hi = bounds.get(f"{name}_min"), bounds.get(f"{name}_max")
            if val is None:
                continue
            if lo is not None and val < lo:
                bad.append(f"{name} = {val:g} < {name}_min = {lo:g}")
            if hi is not None and val > hi:
                bad.append(f"{name} = {val:g} > {name}_max = {hi:g}")
        num["assumption3_violations"] = bad
        add("assumption3", not bad, "Assumption 3 (a_im <= a_i <= a_iM, the controller's bounds) " +
            (f"holds for the plant's (linearised) a1 = Lbar_a = {a1:.4g} and a3 = M_delta = {a3:.4g}." if not bad
             else "is violated by the plant's (linearised) values: " + "; ".join(bad) + "."))

    # JSBSim: Assumption 1 (V_T held), Assumption 5 (identical reset), elevator saturation.
    if rows and "max_abs_dV" in rows[0]:
        dv = np.array([r["max_abs_dV"] for r in rows])
        sat = np.array([r["sat_steps"] for r in rows])
        reset = np.array([r["reset_error"] for r in rows])
        flown = np.isfinite(dv)
        worst = int(np.argmax(np.where(flown, dv, -np.inf))) if flown.any() else None
        num.update(max_abs_dV=float(dv[worst]) if worst is not None else math.nan,
                   worst_dV_trial=int(rows[worst]["trial"]) if worst is not None else None,
                   sat_steps_total=int(sat.sum()), sat_trials=int(np.count_nonzero(sat)),
                   sat_steps_last=int(sat[-1]), max_reset_error=float(reset.max()))
        if worst is None:
            add("assumption1", False, "Assumption 1 (V_T held): no sample was flown, nothing to say.")
        else:
            add("assumption1", num["max_abs_dV"] <= JSBSIM_BAR["max_abs_dV"],
                f"Assumption 1 (V_T held): the largest |V_T - V_T trim| in any trial is {num['max_abs_dV']:.3g} m/s "
                f"(trial {num['worst_dV_trial']}); the bar allows {JSBSIM_BAR['max_abs_dV']:g} m/s.")
        add("assumption5", num["max_reset_error"] == 0.0,
            f"Assumption 5 (identical initial state): the largest difference of a trial's initial state from "
            f"trial 1's is {num['max_reset_error']:.3g}" + (" (bit-identical)." if num["max_reset_error"] == 0 else "."))
        add("saturation", num["sat_steps_total"] == 0,
            f"The elevator limiter acted on {num['sat_steps_total']} samples in {num['sat_trials']} trials "
            f"({num['sat_steps_last']} in the last).")

    plant = result.plant.get("plant")
    if plant == "jsbsim":
        met = (num.get("rms_ratio", math.inf) <= JSBSIM_BAR["rms_ratio"] and num.get("z1_ratio", math.inf) <= JSBSIM_BAR["z1_ratio"]
               and num.get("max_abs_dV", math.inf) <= JSBSIM_BAR["max_abs_dV"] and len(rows) >= JSBSIM_BAR["min_trials"]
               and not div)
    else:
        met = (num.get("z1_ratio", math.inf) <= LEARNING_BAR["z1_ratio"]
               and num.get("u_growth", math.inf) <= LEARNING_BAR["u_growth_tolerance"]
               and not div and len(rows) == result.trials_planned)
    return {"findings": findings, "numbers": num, "bar_met": bool(met), "bar": bar_text(plant)}
