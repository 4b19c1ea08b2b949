"""The report of ``ailc explain``: the cause finding first, then every experiment in a table (what
it removes, its rank, how the trial came out, whether it saves it), the rule, and explain.json
with every number."""

from __future__ import annotations

from pathlib import Path

from ailc.commands.explain.reflights import CAUSE, Explanation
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
        rows = [
            [
                o.name,
                o.removes or "-",
                "broad" if o.broad else "narrow" if o.name != "as it was" else "-",
                o.words,
                _saves(o.saves),
            ]
            for o in e.outcomes
        ]
        lines += [
            "## The re-flights",
            "",
            f"{e.flights} trials flown again.",
            "",
            markdown_table(["experiment", "removes", "rank", "trial flown again", "saves it"], rows),
            "",
        ]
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
