"""The requirements' section of a run's report and summary.json (:mod:`ailc.scenario.requirements`):
each requirement's robustness, where it is decided, and the campaign's robustness."""

from __future__ import annotations

from ailc.core.units import fmt
from ailc.flying.results import CampaignResult
from ailc.reports.markdown import markdown_table
from ailc.scenario.file import Scenario
from ailc.scenario.requirements import Verdict, evaluate

__all__ = ["run_requirements", "requirement_lines", "where"]


def run_requirements(result: CampaignResult, scenario: Scenario) -> tuple[dict, str]:
    """(what summary.json adds, the report's section) for a campaign; nothing without requirements."""
    if not scenario.requirements:
        return {}, ""
    verdict = evaluate(scenario.requirements, result.rows, result.trials_planned)
    return {"requirements": verdict.to_json()}, "\n".join(requirement_lines(scenario, verdict))


def where(o) -> str:
    """Where an outcome is decided: the trial, and the time in it for a trace requirement."""
    if o.trial is None:
        return "-"
    return f"trial {o.trial}" + (f", t = {fmt(o.time, 4)} s" if o.time is not None else "")


def requirement_lines(scenario: Scenario, verdict: Verdict) -> list[str]:
    """The Markdown lines of the requirements' section."""
    by_name = {r.name: r for r in scenario.requirements}
    rob = verdict.robustness
    head = (
        "**undetermined** (no requirement has a value)"
        if rob != rob
        else f"**{fmt(rob, 6)}**: "
        + ("every requirement holds" if rob >= 0 else f"`{verdict.violated}` fails")
    )
    rows = []
    for o in verdict.outcomes:
        r = by_name[o.name]
        state = {True: "holds", False: "**FAILS**", None: "undetermined"}[o.holds]
        rows.append([o.name, r.text(), fmt(o.robustness, 6), f"{r.scale:g}", state, where(o)])
    return [
        "## Requirements",
        "",
        "The campaign's robustness (the smallest of the requirements' below, "
        "each "
        f"divided by its scale; >= 0: every requirement holds): {head}.",
        "",
        markdown_table(["requirement", "what", "robustness", "scale", "verdict", "decided at"], rows),
        "",
    ]
