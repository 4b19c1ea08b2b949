"""The report of ``ailc explain``: the cause finding first, then every experiment in a table (what
it removes, its rank, how the trial came out, whether it saves it), those flown from the learned
start state and those flown from the start under their own headings, the rule, and explain.json
with every number."""

from __future__ import annotations

from pathlib import Path

from ailc.commands.explain.reflights import CAUSE, FROM_START, FROM_STATE, Explanation
from ailc.core.fileio import write_json, write_text
from ailc.flying.results import finite_json
from ailc.reports.markdown import markdown_table

__all__ = ["write_explain_report", "explain_json", "headline"]


def _saves(v: bool | None) -> str:
    return "-" if v is None else "yes" if v else "no"


def explain_json(e: Explanation, run_dir: str | None, scenario: str) -> dict:
    """explain.json's content: the run folder (None: a campaign in memory), the scenario's name and
    the explanation (strict JSON: NaN as None)."""
    return finite_json({"run": run_dir, "scenario": scenario, **e.to_json()})


def write_explain_report(e: Explanation, out: Path, run_dir: str | None, scenario: str) -> str:
    """Write ``explain.md`` and ``explain.json`` into ``out`` (``run_dir``: the run folder explained,
    None for a campaign in memory); returns the finding's first sentence (the command's one line)."""
    f = e.finding
    lines = [
        f"# Why trial {e.k} failed" if e.k else "# Nothing to explain",
        "",
        f"Run folder `{run_dir}` (scenario `{scenario}`)."
        if run_dir is not None
        else f"A campaign in memory (scenario `{scenario}`).",
        "",
        f"**{f.verdict.upper()}**: {f.text}",
        "",
    ]
    if e.outcomes:
        lines += [f"{e.flights} trials flown again.", ""]
        for flown, title in (
            (FROM_STATE, f"## Flown again from trial {e.k}'s learned start state"),
            (FROM_START, f"## Flown from the start (trials 1..{e.k} with the change)"),
        ):
            rows = [
                [
                    o.name,
                    o.removes or "-",
                    "broad" if o.broad else "narrow" if o.name != "as it was" else "-",
                    o.words,
                    _saves(o.saves),
                ]
                for o in e.outcomes
                if o.flown == flown
            ]
            if rows:
                head = ["experiment", "removes", "rank", f"trial {e.k} flown again", "saves it"]
                lines += [title, "", markdown_table(head, rows), ""]
    lines += ["## The rule", "", CAUSE.statement + ".", ""]
    write_text(Path(out) / "explain.md", "\n".join(lines))
    write_json(Path(out) / "explain.json", explain_json(e, run_dir, scenario))
    return headline(e)


def headline(e: Explanation) -> str:
    """The explanation in one line."""
    n, v = e.finding.numbers, e.finding.verdict
    if v == "n/a":
        return f"nothing to explain: {e.failed}"
    if v == "yes":
        name = (n["saved_by"] or n["saved_by_broad"])[0]
        removes = {o.name: o.removes for o in e.outcomes}
        cause = "the elevator's limits" if name not in removes else removes[name] or name
        return f"trial {e.k} {e.failed}; its cause: {cause} (removed by: {name})"
    return f"trial {e.k} {e.failed}; its cause is undetermined"
