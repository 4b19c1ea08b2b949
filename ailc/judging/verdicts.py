"""The one verdict engine: small checks on a campaign, each returning a
:class:`~ailc.core.findings.Finding`, and :func:`diagnose`, which puts them together.

The run report, ``ailc compare``, the baseline and sweep reports all read the same findings,
judged by one table of thresholds (:data:`ailc.core.findings.THRESHOLDS`). Checks that any campaign
has (stability, learning, control effort, Assumption 3, the actuator's range) live here; a
controller adds its own (:meth:`ailc.controllers.base.Controller.findings`: the AILC's estimates
and robust gain) and so does a plant, through its companion (:mod:`ailc.plants.companion`: JSBSim's
Assumption 1), which also names the :class:`~ailc.core.findings.LearningBar` a campaign on it must
meet. :func:`diagnose` gives a :class:`~ailc.core.findings.Diagnosis`, saved in ``summary.json`` so
that every number a report shows can be read back. This module sits above the scenario and the
results; the vocabulary it judges in sits below everything (:mod:`ailc.core.findings`).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ailc.core.findings import (
    THRESHOLDS,
    Diagnosis,
    Finding,
    complete_rows,
    first_diverged,
    growth,
    le,
    rule,
    tail,
)
from ailc.core.registry import controller_class, plant_class
from ailc.core.units import fmt
from ailc.flying.results import CampaignResult
from ailc.judging.advice import reference_limits
from ailc.plants.facts import Assumption3, ModelParams
from ailc.scenario.file import Scenario

__all__ = [
    "diagnose",
    "check_stability",
    "check_learning",
    "check_error_to_zero",
    "check_u_settles",
    "check_u_physical",
    "check_assumption3",
    "check_u_in_range",
    "check_assumption5",
    "check_reference",
    "check_repetition",
    "check_u_smooth",
    "twin_band_words",
    "twin_quality",
    "twin_verdict",
    "within_twin_band",
]


# --- the checks every campaign has ---------------------------------------------------------
# Each check computes its numbers from the rows (or traces), its rule (findings.rule) gives the
# verdict word from those numbers alone, and its words are written for that verdict.


def _count(rows: list[dict]) -> dict:
    """What every check's premise reads: trials run, complete, the diverged one (None)."""
    div = first_diverged(rows)
    return {
        "trials_run": len(rows),
        "complete_trials": len(complete_rows(rows)),
        "diverged_trial": div["trial"] if div else None,
    }


@rule("stability", "yes when no trial diverged, else no")
def _stability(n: dict) -> str:
    return "yes" if n["diverged_trial"] is None else "no"


def check_stability(rows: list[dict]) -> Finding:
    """No trial diverged (the paper: all closed-loop signals stay bounded)."""
    div = first_diverged(rows)
    num = {"diverged_trial": div["trial"] if div else None, "trials_run": len(rows)}
    if div:
        num.update(stop_time_s=div["stop_time"], reason=div["reason"])

    def words(v: str) -> str:
        if v == "yes":
            return f"All {len(rows)} trials ran without diverging."
        assert div is not None  # (no: a trial diverged)
        return (
            f"The campaign stopped: trial {div['trial']} diverged at t = {div['stop_time']:.4f} s "
            f"({div['reason']})."
        )

    return _stability.judge(num, words)


def _first_last(complete: list[dict]) -> dict:
    if not complete:
        return {}
    first, last = complete[0], complete[-1]
    ratio = last["max_abs_z1"] / first["max_abs_z1"] if first["max_abs_z1"] > 0 else math.nan
    rms_ratio = last["rms_z1"] / first["rms_z1"] if first["rms_z1"] > 0 else math.nan
    return dict(
        first_max_abs_z1=first["max_abs_z1"],
        last_max_abs_z1=last["max_abs_z1"],
        z1_ratio=ratio,
        first_rms_z1=first["rms_z1"],
        last_rms_z1=last["rms_z1"],
        rms_ratio=rms_ratio,
        first_complete_trial=first["trial"],
        last_complete_trial=last["trial"],
    )


@rule(
    "learning",
    "n/a with fewer than 2 complete trials; else by last max|z1| / trial 1's over the complete "
    "trials: <= 20% yes (partly when a later trial diverged), <= 50% partly, else no",
)
def _learning(n: dict) -> str:
    if n["complete_trials"] < 2:
        return "n/a"
    r = n["z1_ratio"]
    if le(r, THRESHOLDS["learns"]):
        return "partly" if n["diverged_trial"] is not None else "yes"
    return "partly" if le(r, THRESHOLDS["partly"]) else "no"


def check_learning(rows: list[dict]) -> Finding:
    """Last complete trial's max|z1| against the first's (:func:`_learning`)."""
    complete = complete_rows(rows)
    num = {**_count(rows), **_first_last(complete)}
    if rows:
        z1 = np.array([r["max_abs_z1"] for r in rows])
        best = int(np.nanargmin(z1)) if np.any(np.isfinite(z1)) else 0
        num.update(best_trial=int(rows[best]["trial"]), best_max_abs_z1=float(z1[best]))

    def words(v: str) -> str:
        if v == "n/a":
            return (
                "No complete trial: nothing to say about learning."
                if not complete
                else f"Only one complete trial: nothing to say about learning (max|z1| = "
                f"{fmt(complete[0]['max_abs_z1'])} rad)."
            )
        text = (
            f"max|z1| went from {fmt(num['first_max_abs_z1'])} rad (trial {num['first_complete_trial']}) "
            f"to {fmt(num['last_max_abs_z1'])} rad (trial {num['last_complete_trial']}), "
            f"{100 * num['z1_ratio']:.3g}% of the first; rms z1 from {fmt(num['first_rms_z1'])} to "
            f"{fmt(num['last_rms_z1'])} rad ({100 * num['rms_ratio']:.3g}%): "
        )
        if v == "partly" and num["diverged_trial"] is not None and num["z1_ratio"] <= THRESHOLDS["learns"]:
            return text + f"it learned over the complete trials, then trial {num['diverged_trial']} diverged."
        return (
            text
            + {
                "yes": "the controller learns.",
                "partly": "the controller learns only partly.",
                "no": "the controller does not learn.",
            }[v]
        )

    return _learning.judge(num, words)


@rule(
    "error_to_zero",
    "n/a with fewer than 2 complete trials; no when a trial diverged; else by last "
    "max|z1| / trial 1's: <= 5% yes, <= 50% partly, else no",
)
def _error_to_zero(n: dict) -> str:
    if n["complete_trials"] < 2:
        return "n/a"
    if n["diverged_trial"] is not None:
        return "no"
    r = n["z1_ratio"]
    return "yes" if le(r, THRESHOLDS["error_to_zero"]) else "partly" if le(r, THRESHOLDS["partly"]) else "no"


def check_error_to_zero(rows: list[dict]) -> Finding:
    """The paper's claim: the tracking error tends to zero (:func:`_error_to_zero`)."""
    complete = complete_rows(rows)
    num = {**_count(rows), **_first_last(complete)}
    num["tail_ratio"] = growth(tail(np.array([r["max_abs_z1"] for r in complete]))) if complete else None

    def words(v: str) -> str:
        if v == "n/a":
            return "Too few complete trials to say."
        tail_text = "-" if num["tail_ratio"] is None else f"x{num['tail_ratio']:.3g}"
        text = (
            f"max|z1| {fmt(num['first_max_abs_z1'])} -> {fmt(num['last_max_abs_z1'])} rad "
            f"({100 * num['z1_ratio']:.3g}% of trial 1), rms {100 * num['rms_ratio']:.3g}%; "
            f"over the last 20% of trials max|z1| changed {tail_text}"
        )
        div = num["diverged_trial"]
        return text + (f"; trial {div} diverged." if div is not None else ".")

    return _error_to_zero.judge(num, words)


@rule(
    "u_settles",
    "n/a with fewer than 2 complete trials or no finite growth; no when a trial diverged; "
    "else yes when max|u| grows at most x1.01 over the last min(100, K-1) complete trials, partly when "
    "only over the last 20% of them, else no",
)
def _u_settles(n: dict) -> str:
    g, t = n.get("u_growth"), n.get("tail_growth")
    if n["complete_trials"] < 2 or g is None or not math.isfinite(g):
        return "n/a"
    if n["diverged_trial"] is not None:
        return "no"
    tol = THRESHOLDS["u_growth"]
    return "yes" if le(g, tol) else "partly" if le(t, tol) else "no"


def check_u_settles(rows: list[dict]) -> Finding:
    """max|u| over the last complete trials (:func:`_u_settles`). Trial 1 is left out when there
    are 3 or more: it flies the initial estimates, and its u is naturally smaller (a short campaign
    would be judged against it)."""
    complete = complete_rows(rows)
    num = _count(rows)
    if len(complete) >= 2:
        umax = np.array([r["max_abs_u"] for r in complete], dtype=float)
        if len(umax) >= 3:
            umax = umax[1:]
        w = min(THRESHOLDS["u_window"], len(umax))
        window = umax[-w:]
        num.update(
            u_window=w,
            u_growth=window[-1] / window[0] if window[0] > 0 else math.nan,
            u_window_start=float(window[0]),
            u_window_end=float(window[-1]),
            tail_growth=growth(tail(umax)),
        )

    def words(v: str) -> str:
        if "u_window" not in num:
            return "Too few complete trials to say whether u settles."
        t = num["tail_growth"]
        text = (
            f"Over the last {num['u_window']} complete trials max|u| went from "
            f"{fmt(num['u_window_start'])} "
            f"to {fmt(num['u_window_end'])} rad (x{num['u_growth']:.3g}; over the last 20% of them "
            f"{'-' if t is None else f'x{t:.3g}'})"
        )
        return (
            text
            + {
                "yes": ": it does not grow.",
                "n/a": ".",
                "partly": ": it grew over the window but not over its last 20%: it settled late.",
                "no": (
                    ": it keeps growing."
                    if num["diverged_trial"] is None
                    else f"; trial {num['diverged_trial']} diverged."
                ),
            }[v]
        )

    return _u_settles.judge(num, words)


@rule("u_physical", "yes when the largest |u| of any trial is at most 0.6 rad (a generous elevator), else no")
def _u_physical(n: dict) -> str:
    return "yes" if le(n["max_abs_u_overall"], THRESHOLDS["physical_elevator_rad"]) else "no"


def check_u_physical(rows: list[dict]) -> Finding:
    """The largest |u| against what an elevator can deflect."""
    umax = np.array([r["max_abs_u"] for r in rows])
    peak = float(np.nanmax(umax)) if np.any(np.isfinite(umax)) else math.inf
    complete = complete_rows(rows)
    limit = THRESHOLDS["physical_elevator_rad"]
    num = {"max_abs_u_overall": peak, "max_abs_u_last": complete[-1]["max_abs_u"] if complete else math.nan}
    return _u_physical.judge(
        num,
        lambda v: (
            f"The largest control demand is {fmt(peak)} rad ({fmt(math.degrees(peak))} deg)"
            + (
                "."
                if v == "yes"
                else f": far beyond any elevator (real ones deflect {limit} rad at most); "
                "the design is only meaningful here as mathematics, not as a flyable control law."
            )
        ),
    )


@rule(
    "assumption3",
    "yes when a1 = Lbar_a and a3 = M_delta of the plant's reduced model lie within the "
    "bounds "
    "in force, else no",
)
def _assumption3(n: dict) -> str:
    return "no" if n["assumption3_violations"] else "yes"


def check_assumption3(model: ModelParams, bounds: Assumption3) -> Finding:
    """Assumption 3 (a_im <= a_i <= a_iM) for the plant's (linearised) a1 and a3."""
    bad = bounds.check(model)
    num = {"assumption3_violations": bad, "a1": model.Lbar_a, "a3": model.M_delta, "bounds": bounds.as_dict()}
    head = "Assumption 3 (a_im <= a_i <= a_iM, the controller's bounds) "
    return _assumption3.judge(
        num,
        lambda v: (
            head
            + (
                f"holds for the plant's (linearised) a1 = Lbar_a = {model.Lbar_a:.4g} and a3 = M_delta = "
                f"{model.M_delta:.4g}."
                if v == "yes"
                else "is violated by the plant's (linearised) values: " + "; ".join(bad) + "."
            )
        ),
    )


@rule(
    "u_in_range",
    "n/a when the plant has no known actuator range; yes when no sample was beyond it, no "
    "when the last trial had one, partly when only earlier trials did",
)
def _u_in_range(n: dict) -> str:
    if n["sat_steps_total"] is None:
        return "n/a"
    return "yes" if n["sat_steps_total"] == 0 else "no" if n["sat_steps_last"] else "partly"


def check_u_in_range(rows: list[dict], u_range: tuple[float, float] | None) -> Finding:
    """Samples beyond the actuator's range (trials.csv column ``sat_steps``). Not a claim of the
    paper: is u an elevator?"""
    sat = [int(r["sat_steps"]) for r in rows] if rows and "sat_steps" in rows[0] else None
    num: dict[str, Any] = {"u_range": list(u_range) if u_range else None, "sat_steps_total": None}
    if sat:
        num.update(
            max_abs_u=max((r["max_abs_u"] for r in rows), default=math.nan),
            sat_steps_total=sum(sat),
            sat_steps_first=sat[0],
            sat_steps_last=sat[-1],
            sat_trials=sum(1 for x in sat if x),
            samples_per_trial=int(rows[0]["samples"]),
        )
    return _u_in_range.judge(
        num,
        lambda v: (
            "No actuator range is known for this plant."
            if v == "n/a"
            else (
                f"u was beyond the actuator's range on {num['sat_steps_total']} samples in "
                f"{num['sat_trials']} trials "
                f"({num['sat_steps_last']} in the last); largest |u| {fmt(num['max_abs_u'])} rad."
            )
        ),
    )


# --- putting it together -------------------------------------------------------------------


def diagnose(result: CampaignResult, scenario: Scenario, extra: tuple[Finding, ...] = ()) -> Diagnosis:
    """Every finding on ``result`` (flown from ``scenario``), then ``extra`` (found by a caller that
    flew more: the cause of a failing trial, :mod:`ailc.explain`), their numbers and the learning
    bar of the plant's companion (none stated: not met, and the bar says so), with the parts it
    misses."""
    rows, facts = result.rows, result.facts
    companion = plant_class(facts.kind).companion
    bounds = scenario.assumption3(facts)
    findings = []
    if rows:
        findings += [
            check_stability(rows),
            check_learning(rows),
            check_error_to_zero(rows),
            check_u_settles(rows),
            check_u_physical(rows),
        ]
        if div := first_diverged(rows):
            findings.append(check_reference(div, scenario, facts))
        findings += controller_class(scenario.controller_type).findings(
            rows, scenario.controller, facts.model, bounds
        )
        if facts.model is not None and bounds:
            findings.append(check_assumption3(facts.model, bounds))
        findings += [
            check_u_in_range(rows, facts.u_range),
            check_u_smooth(result),
            check_assumption5(rows, facts.disturbances),
        ]
        if facts.disturbances:
            findings.append(check_repetition(rows, facts))
        findings += companion.findings(rows)
    findings += list(extra)
    numbers = {"trials_run": len(rows), "trials_planned": result.trials_planned, "diverged_trial": None}
    for f in findings:
        numbers.update(f.numbers)
    bar = companion.learning_bar
    if bar is None:
        return Diagnosis(findings, numbers, False, f"none: the {facts.kind} plant states no learning bar")
    unmet = bar.unmet(numbers, len(rows), result.trials_planned)
    return Diagnosis(findings, numbers, not unmet, bar.text, bar_unmet=unmet)


@rule(
    "reference",
    "n/a without a reduced model of the plant; no when the reference asks more of the plant "
    "than its reduced model, envelope and elevator range deliver (the rule ailc validate warns with), "
    "else yes",
)
def _reference(n: dict) -> str:
    beyond = n["reference_beyond_plant"]
    return "n/a" if beyond is None else "no" if beyond else "yes"


def check_reference(stopped: dict, scenario: Scenario, facts) -> Finding:
    """When a trial stopped (left the envelope or diverged): is the reference within what the plant
    can deliver (:func:`ailc.judging.advice.reference_limits`)? A statement of feasibility, not of cause:
    a cause is named only by a re-flight without it (:mod:`ailc.explain`)."""
    why = reference_limits(scenario, facts, facts.model)
    num = {"reference_beyond_plant": bool(why) if facts.model is not None else None, "reference_limits": why}
    where = f"Trial {stopped['trial']} stopped at t = {stopped['stop_time']:.4f} s ({stopped['reason']})"
    return _reference.judge(
        num,
        lambda v: {
            "n/a": f"{where}; the plant has no reduced model to judge the reference against.",
            "no": f"{where}; the reference asks more than the plant can deliver: " + "; ".join(why) + ".",
            "yes": f"{where}; the reference is within what the plant can deliver (its alpha and elevator "
            "through the identified model).",
        }[v],
    )


@rule(
    "assumption5",
    "yes when every trial started from trial 1's initial state bit for bit (largest difference 0), else no",
)
def _assumption5(n: dict) -> str:
    return "yes" if n["max_reset_error"] == 0.0 else "no"


def check_assumption5(rows: list[dict], disturbances=()) -> Finding:
    """Assumption 5: every trial starts from trial 1's initial state (column ``reset_error``);
    ``disturbances`` (PlantFacts.disturbances) says when it is broken on purpose."""
    worst = float(max(r["reset_error"] for r in rows))
    on_purpose = [text for part, text in disturbances if part == "initial-state error"]
    num = {"max_reset_error": worst, "initial_error_on_purpose": bool(on_purpose)}
    return _assumption5.judge(
        num,
        lambda v: (
            f"Assumption 5 (identical initial state): the largest difference of a trial's initial state from "
            f"trial 1's is {worst:.3g}"
            + (
                f", broken on purpose (initial-state error {on_purpose[0]})."
                if on_purpose
                else " (bit-identical)."
                if v == "yes"
                else "."
            )
        ),
    )


def twin_quality(relative_gamma_error: float | None) -> str:
    """The reduced model as a stand-in for the open-loop response, in words, from its open-loop rms
    gamma error / signal: <= 10% a good stand-in, > 30% not one, between a rough one."""
    e = relative_gamma_error
    if e is None or not math.isfinite(e):
        return "its quality as a stand-in is unknown (no gamma signal to compare)"
    if e <= THRESHOLDS["twin_good"]:
        return (
            f"a good stand-in: its gamma is off by {100 * e:.3g}% of the signal (rms), within "
            f"{100 * THRESHOLDS['twin_good']:g}%"
        )
    if e > THRESHOLDS["twin_poor"]:
        return (
            f"not a stand-in: its gamma is off by {100 * e:.3g}% of the signal (rms), more than "
            f"{100 * THRESHOLDS['twin_poor']:g}%"
        )
    return (
        f"a rough stand-in: its gamma is off by {100 * e:.3g}% of the signal (rms), between "
        f"{100 * THRESHOLDS['twin_good']:g}% and {100 * THRESHOLDS['twin_poor']:g}%"
    )


@rule(
    "twin_learning",
    "yes when both campaigns reach the same verdict on every claim and the aircraft's "
    "last-"
    "trial rms z1 and max|z1| are within a factor 2 of the twin's; partly when the verdicts agree but a "
    "ratio "
    "is outside that band; no when a verdict differs",
)
def _twin_learning(n: dict) -> str:
    if n["different_verdict"]:
        return "no"
    ratios = [n.get("last_rms_z1_jsbsim_over_twin"), n.get("last_max_abs_z1_jsbsim_over_twin")]
    return "yes" if all(within_twin_band(r) for r in ratios) else "partly"


def within_twin_band(ratio: float | None) -> bool:
    """Whether an aircraft / twin ratio is within :data:`THRESHOLDS` ``twin_ratio`` (a factor, 2) of 1
    either way: 1/2 <= ratio <= 2 (None or NaN: not within)."""
    band = THRESHOLDS["twin_ratio"]
    return ratio is not None and 1.0 / band <= ratio <= band


def twin_band_words(rms_ratio: float | None, z1_ratio: float | None) -> str:
    """The last-trial ratios aircraft / twin in words, by :func:`within_twin_band` (the rule of
    ``twin_learning``): "alike" only when both are within the factor; else each that is not, beyond
    it or unknown (None, NaN), and "not alike"."""
    band = THRESHOLDS["twin_ratio"]
    pairs = (("rms z1", rms_ratio), ("max|z1|", z1_ratio))
    off = [
        f"{name} {'unknown' if r is None or math.isnan(r) else f'beyond a factor {band:g}'}"
        for name, r in pairs
        if not within_twin_band(r)
    ]
    return f"within a factor {band:g}: alike" if not off else ", ".join(off) + ": not alike"


def twin_verdict(agreement: dict) -> Finding:
    """The reduced twin as a stand-in for learning (``ailc compare``), from the two campaigns'
    verdicts on the paper's claims and their last-trial ratios (``agreement``: the claims with the
    same and a different verdict, ratios aircraft / twin)."""
    num: dict[str, Any] = {
        k: agreement.get(k)
        for k in (
            "same_verdict",
            "different_verdict",
            "last_rms_z1_jsbsim_over_twin",
            "last_max_abs_z1_jsbsim_over_twin",
        )
    }

    def ratio(k):
        return "-" if num[k] is None else f"{num[k]:.3g}"

    tail = (
        f"; last-trial rms z1 aircraft / twin {ratio('last_rms_z1_jsbsim_over_twin')}, max|z1| "
        f"{ratio('last_max_abs_z1_jsbsim_over_twin')} ("
        + twin_band_words(num["last_rms_z1_jsbsim_over_twin"], num["last_max_abs_z1_jsbsim_over_twin"])
        + ")"
    )
    return _twin_learning.judge(
        num,
        lambda v: {
            "yes": "a stand-in for learning: the same verdict on every claim" + tail + ".",
            "partly": (
                "a stand-in for the verdicts, not for the numbers: the same verdict on every claim"
                + tail
                + "."
            ),
            "no": (
                "not a stand-in for learning: the verdicts differ on "
                + ", ".join(num["different_verdict"])
                + tail
                + "."
            ),
        }[v],
    )


@rule(
    "repetition",
    "disturbances repeated every trial: n/a with fewer than 2 trials run (nothing to compare "
    "trial 1 with), no when a trial diverged, yes when the campaign learned them "
    "(last max|z1| <= 20% of trial 1's), else partly; drawn anew every trial: n/a with fewer "
    "than 5 complete trials, no when a trial diverged, partly when the rms z1 over the last 20% of the "
    "trials is below trial 1's and settled (within 10%) or still falling, else no",
)
def _repetition(n: dict) -> str:
    if not n["varied_per_trial"]:
        if n["trials_run"] < 2:
            return "n/a"
        if n["diverged_trial"] is not None:
            return "no"
        return "yes" if le(n.get("z1_ratio"), THRESHOLDS["learns"]) else "partly"
    if n["complete_trials"] < 5:
        return "n/a"
    if n["diverged_trial"] is not None:
        return "no"
    change, ratio, tol = n["rms_tail_change"], n.get("floor_ratio"), THRESHOLDS["floor_settled"]
    below = ratio is not None and ratio < 1.0  # (NaN: not below)
    settled_or_falling = change is not None and (abs(change - 1.0) <= tol or change < 1.0 - tol)
    return "partly" if below and settled_or_falling else "no"


def check_repetition(rows: list[dict], facts) -> Finding:
    """Does the world repeat, and what did the campaign make of it (:func:`_repetition`)? With
    disturbances drawn anew every trial, the part of the error they cause cannot be learned: an
    rms z1 that settles (over the last 20% of the trials the mean of the second half is within
    10% of the first half's: the trials scatter, so not end/start) is a floor set by them."""
    parts = ", ".join(part for part, _ in facts.disturbances)
    complete = complete_rows(rows)
    rms = np.array([r["rms_z1"] for r in complete], dtype=float)
    num = {
        **_count(rows),
        "disturbances": parts,
        "varied_per_trial": bool(facts.varied),
        "rms_tail_change": None,
        "z1_ratio": _first_last(complete).get("z1_ratio"),
    }
    if facts.varied and len(rms) >= 5:
        last = tail(rms)
        h = len(last) // 2
        finite = np.all(np.isfinite(last))
        num["rms_tail_change"] = float(np.mean(last[h:]) / np.mean(last[:h])) if finite else None
        num["floor_rms_z1"] = float(np.median(last))
        num["floor_ratio"] = num["floor_rms_z1"] / rms[0] if rms[0] > 0 else math.nan
    return _repetition.judge(num, lambda v: _repetition_words(num, parts, v))


def _repetition_words(num: dict, parts: str, v: str) -> str:
    div = num["diverged_trial"]
    if not num["varied_per_trial"]:
        head = (
            f"The disturbances on ({parts}) repeat identically every trial, so what they cause is repetitive"
        )
        if v == "n/a":
            return head + f"; with {num['trials_run']} trial run there is no later trial to tell "
            "whether the campaign learned it."
        if v == "no":
            return head + f"; yet trial {div} diverged: the campaign did not learn it."
        r = num["z1_ratio"]
        if v == "yes":
            return head + f"; the campaign learned it (last max|z1| {100 * r:.3g}% of trial 1's)."
        return head + (
            "; the campaign learned it only partly (last max|z1| "
            + ("-" if r is None else f"{100 * r:.3g}%")
            + " of trial 1's)."
        )
    head = f"Disturbances drawn anew every trial ({parts})"
    if v == "n/a":
        return head + "; too few complete trials to tell an error floor from a failure to learn."
    if div is not None:
        return head + f", and trial {div} diverged: no floor was reached."
    change = num["rms_tail_change"]
    where = (
        f"the rms z1 is {100 * num['floor_ratio']:.3g}% of trial 1's over the last 20% of the trials, "
        "and "
        f"changed x{change if change is not None else math.nan:.3g} across them"
    )
    if v == "partly" and abs(change - 1.0) <= THRESHOLDS["floor_settled"]:
        return (
            f"{head}: {where}. The error has settled on a floor set by the non-repetitive disturbance, "
            "which "
            "no learning from past trials can remove: not a failure to learn."
        )
    if v == "partly":
        return (
            f"{head}: {where}. It is still falling: the controller is still learning and has not reached "
            "the floor the disturbance sets."
        )
    return f"{head}: {where}. It is not falling below trial 1's: the learning does not converge under them."


@rule(
    "u_smooth",
    "n/a without a kept trace; no when in a kept trial more than 25% of u's power (about its "
    "mean) lies above 10% of the sample rate and that band's rms is at least 1% of the actuator's travel "
    "(u chatters), else yes",
)
def _u_smooth(n: dict) -> str:
    if not n["checked"]:
        return "n/a"
    return "no" if any(t["chatters"] for t in n["checked"]) else "yes"


def _chatter(u: np.ndarray, dt: float, travel: float) -> dict:
    """u's spectrum (numpy's FFT of u about its mean, a periodogram): the frequency of its largest
    peak (Hz), the fraction of its power above :data:`THRESHOLDS` chatter_band x the sample rate,
    that band's rms (rad), whether it chatters by :func:`_u_smooth`'s rule."""
    u = u[np.isfinite(u)]
    if len(u) < 8:
        return {"peak_hz": None, "hf_fraction": 0.0, "hf_rms": 0.0, "chatters": False}
    p = np.abs(np.fft.rfft(u - np.mean(u))) ** 2
    f = np.fft.rfftfreq(len(u), dt)
    total = float(np.sum(p[1:]))
    hf = f > THRESHOLDS["chatter_band"] / dt
    fraction = float(np.sum(p[hf]) / total) if total > 0 else 0.0
    # Parseval: the band's share of the variance, as an rms
    hf_rms = float(np.sqrt(fraction * np.var(u)))
    return {
        "peak_hz": float(f[1 + int(np.argmax(p[1:]))]),
        "hf_fraction": fraction,
        "hf_rms": hf_rms,
        "chatters": bool(
            fraction > THRESHOLDS["chatter_power"] and hf_rms >= THRESHOLDS["chatter_size"] * travel
        ),
    }


def check_u_smooth(result: CampaignResult) -> Finding:
    """Does u chatter (:func:`_u_smooth`)? Each kept trace's u (the commanded input), against the
    actuator's travel (its range, else the trial's largest |u|), with its saturated samples where
    the plant counts them."""
    span = result.facts.u_range
    checked = []
    for k in sorted(result.traces):
        tr = result.traces[k]
        u = np.asarray(tr["u"], dtype=float)
        peak = float(np.nanmax(np.abs(u))) if np.any(np.isfinite(u)) else 0.0
        travel = (span[1] - span[0]) if span else peak
        c = {
            "trial": int(k),
            **_chatter(u, result.facts.dt, travel),
            "travel": travel,
            "samples": int(len(u)),
        }
        if "saturated" in tr.telemetry_labels:
            c["saturated_samples"] = int(np.count_nonzero(tr["saturated"]))
        checked.append(c)
    num = {"checked": checked, "chatter_trials": [c["trial"] for c in checked if c["chatters"]]}

    def words(v: str) -> str:
        if v == "n/a":
            return "No trace was kept: nothing to say about the shape of u."
        bad = [c for c in checked if c["chatters"]]
        if not bad:
            return (
                f"u is smooth in the kept trials ({', '.join(str(c['trial']) for c in checked)}): at "
                "most "
                f"{100 * max(c['hf_fraction'] for c in checked):.3g}% of its power above "
                f"{THRESHOLDS['chatter_band'] / result.facts.dt:.3g} Hz."
            )
        return (
            "u chatters: "
            + "; ".join(
                f"in trial {c['trial']} {100 * c['hf_fraction']:.3g}% of its power lies above "
                f"{THRESHOLDS['chatter_band'] / result.facts.dt:.3g} Hz (peak at {c['peak_hz']:.3g} Hz, rms "
                f"{fmt(c['hf_rms'])} rad)"
                + (
                    f", {c['saturated_samples']} of {c['samples']} samples saturated"
                    if "saturated_samples" in c
                    else ""
                )
                for c in bad
            )
            + "."
        )

    return _u_smooth.judge(num, words)
