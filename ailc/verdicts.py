"""The one verdict engine: small checks on a campaign, each returning a
:class:`~ailc.findings.Finding`, and :func:`diagnose`, which puts them together.

The run report, ``ailc compare``, the baseline and sweep reports all read the same findings,
judged by one table of thresholds (:data:`ailc.findings.THRESHOLDS`). Checks that any campaign
has (stability, learning, control effort, Assumption 3, the actuator's range) live here; a
controller adds its own (:meth:`ailc.control.base.Controller.findings`: the AILC's estimates
and robust gain) and so does a plant, through its companion (:mod:`ailc.companion`: JSBSim's
Assumption 1), which also names the :class:`~ailc.findings.LearningBar` a campaign on it must
meet. :func:`diagnose` gives a :class:`~ailc.findings.Diagnosis`, saved in ``summary.json`` so
that every number a report shows can be read back. This module sits above the scenario and the
results; the vocabulary it judges in sits below everything (:mod:`ailc.findings`).
"""

from __future__ import annotations

import math

import numpy as np

from .advice import reference_limits
from .findings import (THRESHOLDS, Diagnosis, Finding, complete_rows, first_diverged, growth, tail,
                       yes_no)
from .plants.facts import Assumption3, ModelParams
from .registry import controller_class, plant_class
from .results import CampaignResult
from .scenario import Scenario
from .units import fmt

__all__ = ["diagnose", "check_stability", "check_learning", "check_error_to_zero", "check_u_settles",
           "check_u_physical", "check_assumption3", "check_u_in_range", "check_assumption5",
           "check_reference", "check_repetition", "twin_quality"]


# --- the checks every campaign has ---------------------------------------------------------

def check_stability(rows: list[dict]) -> Finding:
    """No trial diverged (the paper: all closed-loop signals stay bounded)."""
    div = first_diverged(rows)
    if div:
        return Finding("stability", "no", f"The campaign stopped: trial {div['trial']} diverged at t = "
                       f"{div['stop_time']:.4f} s ({div['reason']}).",
                       {"diverged_trial": div["trial"], "stop_time_s": div["stop_time"],
                        "reason": div["reason"], "trials_run": len(rows)})
    return Finding("stability", "yes", f"All {len(rows)} trials ran without diverging.",
                   {"diverged_trial": None, "trials_run": len(rows)})


def _first_last(complete: list[dict]) -> dict:
    first, last = complete[0], complete[-1]
    ratio = last["max_abs_z1"] / first["max_abs_z1"] if first["max_abs_z1"] > 0 else math.nan
    rms_ratio = last["rms_z1"] / first["rms_z1"] if first["rms_z1"] > 0 else math.nan
    return dict(first_max_abs_z1=first["max_abs_z1"], last_max_abs_z1=last["max_abs_z1"], z1_ratio=ratio,
                first_rms_z1=first["rms_z1"], last_rms_z1=last["rms_z1"], rms_ratio=rms_ratio,
                last_complete_trial=last["trial"])


def check_learning(rows: list[dict]) -> Finding:
    """Last complete trial's max|z1| against the first's: learns (<= 20%), partly (<= 50%), not."""
    complete = complete_rows(rows)
    if not complete:
        return Finding("learning", "n/a", "No complete trial: nothing to say about learning.")
    num = _first_last(complete)
    z1 = np.array([r["max_abs_z1"] for r in rows])
    best = int(np.argmin(z1))
    num.update(best_trial=int(rows[best]["trial"]), best_max_abs_z1=float(z1[best]))
    first, last, ratio = complete[0], complete[-1], num["z1_ratio"]
    if len(complete) < 2:
        return Finding("learning", "n/a", f"Only one complete trial: nothing to say about learning "
                       f"(max|z1| = {fmt(first['max_abs_z1'])} rad).", num)
    verdict = "yes" if ratio <= THRESHOLDS["learns"] else "partly" if ratio <= THRESHOLDS["partly"] else "no"
    words = {"yes": "learns", "partly": "learns only partly", "no": "does not learn"}[verdict]
    return Finding("learning", verdict,
                   f"max|z1| went from {fmt(first['max_abs_z1'])} rad (trial {first['trial']}) to "
                   f"{fmt(last['max_abs_z1'])} rad (trial {last['trial']}), {100 * ratio:.3g}% of the first; "
                   f"rms z1 from {fmt(first['rms_z1'])} to {fmt(last['rms_z1'])} rad "
                   f"({100 * num['rms_ratio']:.3g}%): the controller {words}.", num)


def check_error_to_zero(rows: list[dict]) -> Finding:
    """The paper's claim: the tracking error tends to zero (<= 5% of trial 1's; partly <= 50%)."""
    complete = complete_rows(rows)
    if len(complete) < 2:
        return Finding("error_to_zero", "n/a", "Too few complete trials to say.")
    num = _first_last(complete)
    num["tail_ratio"] = growth(tail(np.array([r["max_abs_z1"] for r in complete])))
    r = num["z1_ratio"]
    if first_diverged(rows):
        verdict = "no"
    else:
        verdict = ("yes" if r <= THRESHOLDS["error_to_zero"] else
                   "partly" if r <= THRESHOLDS["partly"] else "no")
    tail_text = "-" if num["tail_ratio"] is None else f"x{num['tail_ratio']:.3g}"
    return Finding("error_to_zero", verdict,
                   f"max|z1| {fmt(num['first_max_abs_z1'])} -> {fmt(num['last_max_abs_z1'])} rad "
                   f"({100 * r:.3g}% of trial 1), rms {100 * num['rms_ratio']:.3g}%; "
                   f"over the last 20% of trials max|z1| changed {tail_text}.", num)


def check_u_settles(rows: list[dict]) -> Finding:
    """max|u| over the last min(100, K - 1) complete trials grows at most x1.01 (partly: only
    over the last 20%). Trial 1 is left out when there are 3 or more: it flies the initial
    estimates, and its u is naturally smaller (a short campaign would be judged against it)."""
    complete = complete_rows(rows)
    if len(complete) < 2:
        return Finding("u_settles", "n/a", "Too few complete trials to say whether u settles.")
    umax = np.array([r["max_abs_u"] for r in complete], dtype=float)
    if len(umax) >= 3:
        umax = umax[1:]
    w = min(THRESHOLDS["u_window"], len(umax))
    window = umax[-w:]
    g = window[-1] / window[0] if window[0] > 0 else math.nan
    num = dict(u_window=w, u_growth=g, u_window_start=float(window[0]), u_window_end=float(window[-1]),
               tail_growth=growth(tail(umax)))
    tol = THRESHOLDS["u_growth"]
    if not math.isfinite(g):
        verdict = "n/a"
    else:
        verdict = ("yes" if g <= tol else
                   "partly" if num["tail_growth"] is not None and num["tail_growth"] <= tol else "no")
    return Finding("u_settles", verdict,
                   f"Over the last {w} complete trials max|u| went from {fmt(window[0])} "
                   f"to {fmt(window[-1])} rad "
                   f"(x{g:.3g}): it {'does not grow' if verdict == 'yes' else 'keeps growing'}"
                   + (" (it settled late: over the last 20% of the trials it does not grow)."
                      if verdict == "partly" else "."), num)


def check_u_physical(rows: list[dict]) -> Finding:
    """The largest |u| against what an elevator can deflect."""
    umax = np.array([r["max_abs_u"] for r in rows])
    peak = float(np.nanmax(umax)) if np.any(np.isfinite(umax)) else math.inf
    complete = complete_rows(rows)
    limit = THRESHOLDS["physical_elevator_rad"]
    ok = peak <= limit
    return Finding("u_physical", yes_no(ok),
                   f"The largest control demand is {fmt(peak)} rad ({fmt(math.degrees(peak))} deg)"
                   + ("." if ok else f": far beyond any elevator (real ones deflect {limit} rad at most); "
                      "the design is only meaningful here as mathematics, not as a flyable control law."),
                   {"max_abs_u_overall": peak,
                    "max_abs_u_last": complete[-1]["max_abs_u"] if complete else math.nan})


def check_assumption3(model: ModelParams, bounds: Assumption3) -> Finding:
    """Assumption 3 (a_im <= a_i <= a_iM) for the plant's (linearised) a1 and a3."""
    bad = bounds.check(model)
    return Finding("assumption3", yes_no(not bad),
                   "Assumption 3 (a_im <= a_i <= a_iM, the controller's bounds) " +
                   (f"holds for the plant's (linearised) a1 = Lbar_a = {model.Lbar_a:.4g} and a3 = M_delta = "
                    f"{model.M_delta:.4g}." if not bad
                    else "is violated by the plant's (linearised) values: " + "; ".join(bad) + "."),
                   {"assumption3_violations": bad})


def check_u_in_range(rows: list[dict], u_range: tuple[float, float] | None) -> Finding:
    """No sample beyond the actuator's range (trials.csv column ``sat_steps``): yes; only in
    earlier trials: partly; in the last trial: no. Not a claim of the paper: is u an elevator?"""
    sat = [int(r["sat_steps"]) for r in rows] if rows and "sat_steps" in rows[0] else None
    if not sat:
        return Finding("u_in_range", "n/a", "No actuator range is known for this plant.",
                       {"u_range": list(u_range) if u_range else None, "sat_steps_total": None})
    peak = max((r["max_abs_u"] for r in rows), default=math.nan)
    num = {"u_range": list(u_range) if u_range else None, "max_abs_u": peak, "sat_steps_total": sum(sat),
           "sat_steps_first": sat[0], "sat_steps_last": sat[-1], "sat_trials": sum(1 for x in sat if x),
           "samples_per_trial": int(rows[0]["samples"])}
    verdict = "yes" if num["sat_steps_total"] == 0 else "no" if sat[-1] else "partly"
    return Finding("u_in_range", verdict,
                   f"u was beyond the actuator's range on {num['sat_steps_total']} samples "
                   f"in {num['sat_trials']} trials ({num['sat_steps_last']} in the last); "
                   f"largest |u| {fmt(peak)} rad.", num)


# --- putting it together -------------------------------------------------------------------

def diagnose(result: CampaignResult, scenario: Scenario) -> Diagnosis:
    """Every finding on ``result`` (flown from ``scenario``), its numbers and the learning bar of
    the plant's companion (none stated: not met, and the bar says so)."""
    rows, facts = result.rows, result.facts
    companion = plant_class(facts.kind).companion
    bounds = scenario.assumption3(facts)
    findings = []
    if rows:
        findings += [check_stability(rows), check_learning(rows), check_error_to_zero(rows),
                     check_u_settles(rows), check_u_physical(rows)]
        if first_diverged(rows):
            findings.append(check_reference(first_diverged(rows), scenario, facts))
        findings += controller_class(scenario.controller_type).findings(rows, scenario.controller,
                                                                        facts.model, bounds)
        if facts.model is not None and bounds:
            findings.append(check_assumption3(facts.model, bounds))
        findings += [check_u_in_range(rows, facts.u_range), check_assumption5(rows, facts.disturbances)]
        if facts.disturbances:
            findings.append(check_repetition(rows, facts))
        findings += companion.findings(rows)
    numbers = {"trials_run": len(rows), "trials_planned": result.trials_planned, "diverged_trial": None}
    for f in findings:
        numbers.update(f.numbers)
    bar = companion.learning_bar
    if bar is None:
        return Diagnosis(findings, numbers, False, f"none: the {facts.kind} plant states no learning bar")
    return Diagnosis(findings, numbers, bar.met(numbers, len(rows), result.trials_planned), bar.text)


def check_reference(stopped: dict, scenario: Scenario, facts) -> Finding:
    """When a trial stopped (left the envelope or diverged): is the reference the cause? It is
    when it asks more than the plant's identified short period and elevator range (or
    envelope alpha) can deliver, by the rule ``ailc validate`` warns with
    (:func:`ailc.advice.reference_limits`)."""
    why = reference_limits(scenario, facts, facts.model)
    num = {"reference_beyond_plant": bool(why) if facts.model is not None else None}
    where = f"Trial {stopped['trial']} stopped at t = {stopped['stop_time']:.4f} s ({stopped['reason']})"
    if facts.model is None:
        return Finding("reference", "n/a", f"{where}; the plant has no reduced model to judge the reference "
                       "against.", num)
    if why:
        return Finding("reference", "no", f"{where} because of the reference, not the design: "
                       + "; ".join(why)
                       + ". Ask less of it (a smaller amplitude or a longer period).", num)
    return Finding("reference", "yes", f"{where}; the reference is within what the plant can deliver (its "
                   "alpha and elevator through the identified model): the reference is not the cause.", num)


def check_assumption5(rows: list[dict], disturbances=()) -> Finding:
    """Assumption 5: every trial starts from trial 1's initial state (column ``reset_error``);
    ``disturbances`` (PlantFacts.disturbances) says when it is broken on purpose."""
    worst = float(max(r["reset_error"] for r in rows))
    on_purpose = [text for part, text in disturbances if part == "initial-state error"]
    return Finding("assumption5", yes_no(worst == 0.0),
                   f"Assumption 5 (identical initial state): the largest difference of a trial's initial "
                   f"state from trial 1's is {worst:.3g}"
                   + (f", broken on purpose (initial-state error {on_purpose[0]})." if on_purpose else
                      " (bit-identical)." if worst == 0 else "."),
                   {"max_reset_error": worst, "initial_error_on_purpose": bool(on_purpose)})


def twin_quality(relative_gamma_error: float | None) -> str:
    """The reduced model as a stand-in, in words, from its open-loop rms gamma error / signal:
    <= 10% a good stand-in, > 30% not one, between a rough one."""
    e = relative_gamma_error
    if e is None or not math.isfinite(e):
        return "its quality as a stand-in is unknown (no gamma signal to compare)"
    if e <= THRESHOLDS["twin_good"]:
        return (f"a good stand-in: its gamma is off by {100 * e:.3g}% of the signal (rms), within "
                f"{100 * THRESHOLDS['twin_good']:g}%")
    if e > THRESHOLDS["twin_poor"]:
        return (f"not a stand-in: its gamma is off by {100 * e:.3g}% of the signal (rms), more than "
                f"{100 * THRESHOLDS['twin_poor']:g}%")
    return (f"a rough stand-in: its gamma is off by {100 * e:.3g}% of the signal (rms), between "
            f"{100 * THRESHOLDS['twin_good']:g}% and {100 * THRESHOLDS['twin_poor']:g}%")


def check_repetition(rows: list[dict], facts) -> Finding:
    """Does the world repeat? With disturbances drawn anew every trial, the part of the error
    they cause cannot be learned: an rms z1 that settles (over the last 20% of the trials the
    mean of the second half is within 10% of the first half's: the trials scatter, so not
    end/start) is a floor set by them, not a failure to learn."""
    parts = ", ".join(part for part, _ in facts.disturbances)
    complete = complete_rows(rows)
    rms = np.array([r["rms_z1"] for r in complete], dtype=float)
    num = {"disturbances": parts, "varied_per_trial": bool(facts.varied), "rms_tail_change": None}
    if not facts.varied:
        return Finding("repetition", "yes", f"The disturbances on ({parts}) repeat identically every trial: "
                       "what they cause is repetitive and a learning controller may learn it.", num)
    if len(rms) < 5:
        return Finding("repetition", "n/a", f"Disturbances drawn anew every trial ({parts}); too few "
                       "complete trials to tell an error floor from a failure to learn.", num)
    last = tail(rms)
    h = len(last) // 2
    change = float(np.mean(last[h:]) / np.mean(last[:h])) if np.all(np.isfinite(last)) else None
    num["rms_tail_change"] = change
    num["floor_rms_z1"] = float(np.median(tail(rms)))
    num["floor_ratio"] = num["floor_rms_z1"] / rms[0] if rms[0] > 0 else math.nan
    tol = THRESHOLDS["floor_settled"]
    where = (f"the rms z1 is {100 * num['floor_ratio']:.3g}% of trial 1's over the last 20% of the trials, "
             f"and changed x{change if change is not None else math.nan:.3g} across them")
    if first_diverged(rows):
        return Finding("repetition", "no", f"Disturbances drawn anew every trial ({parts}), and trial "
                       f"{first_diverged(rows)['trial']} diverged: no floor was reached.", num)
    if change is not None and num["floor_ratio"] < 1.0 and abs(change - 1.0) <= tol:
        return Finding("repetition", "partly",
                       f"Disturbances drawn anew every trial ({parts}): {where}. The error has settled on a "
                       "floor set by the non-repetitive disturbance, which no learning from past trials can "
                       "remove: not a failure to learn.", num)
    if change is not None and num["floor_ratio"] < 1.0 and change < 1.0 - tol:
        return Finding("repetition", "partly",
                       f"Disturbances drawn anew every trial ({parts}): {where}. It is still falling: the "
                       "controller is still learning and has not reached the floor the disturbance sets.",
                       num)
    return Finding("repetition", "no", f"Disturbances drawn anew every trial ({parts}): {where}. It is not "
                   "falling below trial 1's: the learning does not converge under them.", num)
