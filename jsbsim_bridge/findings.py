"""The JSBSim plant's companion (:mod:`ailc.plants.companion`): what only a JSBSim campaign can be
judged on (Assumption 1: the autothrottle holds V_T), the learning bar of a JSBSim scenario,
the run report's table of Assumptions 1 and 5, and its air-data figure (as data: the report
toolkit draws it)."""

from __future__ import annotations

import math

import numpy as np

from ailc.core.findings import Finding, LearningBar, rule
from ailc.plants.companion import Panel, PlantCompanion, Section, TracePanels, sample_rows

__all__ = ["JSBSIM_BAR", "MAX_ABS_DV", "findings", "sections", "figures", "JSBSimCompanion", "COMPANION"]

#: Assumption 1 holds in a trial when |V_T - V_T trim| stays within this (m/s)
MAX_ABS_DV = 1.0

#: over 50 or more trials, rms z1 of the last trial <= 10% of the first's and max|z1| <= 20%,
#: V_T within 1 m/s of trim in every trial, nothing diverged
JSBSIM_BAR = LearningBar(
    "rms z1 of the last trial <= 10% of the first's, max|z1| <= 20%, V_T within 1 m/s of trim in every "
    "trial, at least 50 trials, nothing diverged",
    z1_ratio=0.20,
    rms_ratio=0.10,
    max_abs_dV=MAX_ABS_DV,
    min_trials=50,
)


@rule(
    "assumption1",
    "n/a when no sample was flown; yes when |V_T - V_T trim| stayed within 1 m/s in every trial, else no",
)
def _assumption1(n: dict) -> str:
    dv = n["max_abs_dV"]
    return "n/a" if dv is None or not math.isfinite(dv) else "yes" if dv <= MAX_ABS_DV else "no"


def findings(rows: list[dict]) -> list[Finding]:
    """Assumption 1: the largest |V_T - V_T trim| of any trial (column ``max_abs_dV``, m/s)."""
    dv = np.array([r["max_abs_dV"] for r in rows])
    flown = np.isfinite(dv)
    num = {"max_abs_dV": math.nan, "worst_dV_trial": None}
    if flown.any():
        worst = int(np.argmax(np.where(flown, dv, -np.inf)))
        limited = [int(r.get("thr_limited", 0) or 0) for r in rows]
        num = {
            "max_abs_dV": float(dv[worst]),
            "worst_dV_trial": int(rows[worst]["trial"]),
            "thr_limited_total": sum(limited),
            "thr_limited_trials": sum(1 for x in limited if x),
        }

    def words(v: str) -> str:
        if v == "n/a":
            return "Assumption 1 (V_T held): no sample was flown, nothing to say."
        limit_text = (
            ""
            if not num["thr_limited_total"]
            else f" The throttle sat at its limit (0 or 1) on {num['thr_limited_total']} samples in "
            f"{num['thr_limited_trials']} trials: there the autothrottle could not hold V_T."
        )
        return (
            "Assumption 1 (V_T held): the largest |V_T - V_T trim| in any trial is "
            f"{num['max_abs_dV']:.3g} m/s (trial {num['worst_dV_trial']}); "
            f"the bar allows {MAX_ABS_DV:g} m/s." + limit_text
        )

    return [_assumption1.judge(num, words)]


def sections(result) -> list[Section]:
    """The run report's table of Assumptions 1 and 5, trial by trial."""
    rows = [
        (
            r["trial"],
            r["max_abs_dV"],
            "yes" if r["max_abs_dV"] <= MAX_ABS_DV else "**no**",
            r["reset_error"],
            "yes" if r["reset_error"] == 0 else "**no**",
            r["sat_steps"],
        )
        for r in result.rows
    ]
    bad = [r for r in rows if r[2] != "yes" or r[4] != "yes"]
    shown = rows if len(rows) <= 100 else [rows[i] for i in sample_rows(len(rows))] + bad
    text = (
        f"Assumption 1: V_T within {MAX_ABS_DV:g} m/s of trim (max |V_T - V_T trim| over the trial). "
        "Assumption 5: the trial starts from the identical trimmed state "
        "(largest difference from trial 1's initial state). "
        f"{len(bad)} of {len(rows)} trials violate either."
        + ("" if len(rows) <= 100 else " Excerpt; all trials in trials.csv.")
    )
    return [
        Section(
            "Assumptions 1 and 5, trial by trial",
            text,
            ("trial", "max_abs_dV (m/s)", "A1 held", "reset_error", "A5 held", "sat_steps"),
            tuple(sorted(shown, key=lambda r: r[0])),
        )
    ]


def figures(result) -> list[TracePanels]:
    """Figure 10 of a run folder: V_T, the applied elevator and the throttle over the first and
    the last completed trial."""
    first, last_k = result.traces.get(1), result.last_complete_trace()
    if first is None or last_k is None:
        return []
    vt_trim = result.facts.trim.get("VT_trim")
    caption = "Figure 10: V_T, elevator and throttle over time, first and last trials"
    return [
        TracePanels(
            "fig10_airdata.png",
            caption,
            (1, last_k),
            (
                Panel("VT", "V_T (m/s)", vt_trim, "V_T trim"),
                Panel("elevator", "elevator u (rad, nose-up)"),
                Panel("throttle", "throttle (0-1)"),
            ),
        )
    ]


class JSBSimCompanion(PlantCompanion):
    """The JSBSim plant's learning bar, findings, report section and figure."""

    def __init__(self):
        super().__init__(JSBSIM_BAR)

    def findings(self, rows: list[dict]) -> list[Finding]:
        return findings(rows)

    def sections(self, result) -> list[Section]:
        return sections(result)

    def figures(self, result) -> list[TracePanels]:
        return figures(result)


#: the companion of :class:`jsbsim_bridge.plant.JSBSimPlant`
COMPANION = JSBSimCompanion()
