"""Run folders side by side: the comparison's page (compare.json and its two run folders,
``reduced/`` and ``jsbsim/``: the two plants) and the baselines' (baselines.json and one run
folder per controller): their verdicts in one table, every side's learning curve and control
effort on one figure each, what the summary says (a comparison: how far the two agree), links to
each side's own page."""

from __future__ import annotations

from pathlib import Path

from ailc.core.findings import Diagnosis
from ailc.flying.results import CampaignResult
from ailc.reports.html.folder import figures_section, links_section, made_line, pngs, read_json
from ailc.reports.html.generic import summary_sections
from ailc.reports.html.page import PALETTE, Page, Plot, Section, Table, Text, axis, series
from ailc.reports.html.run import trial_axis

__all__ = ["compare_view", "baselines_view", "SIDES"]

#: the comparison's two run folders, in the order of its report
SIDES = ("reduced", "jsbsim")


def _side(folder: Path, side: str) -> tuple[CampaignResult, Diagnosis] | None:
    run = folder / side
    if not (run / "summary.json").is_file():
        return None
    summary = read_json(run / "summary.json")
    return CampaignResult.load(run), Diagnosis.from_json(summary["diagnosis"])


def _both(sides: dict, pid: str, title: str, cols, ytitle: str) -> Plot:
    data = []
    for i, (side, (result, _)) in enumerate(sides.items()):
        for j, (c, name) in enumerate(cols):
            if c not in result.columns:
                continue
            data.append(
                {
                    "type": "scatter",
                    "mode": "lines+markers",
                    "name": f"{side}: {name}",
                    "x": series(result.column("trial")),
                    "y": series(result.column(c)),
                    "line": {"color": PALETTE[i], "dash": "solid" if j == 0 else "dot"},
                    "hovertemplate": f"trial %{{x}}<br>{name} %{{y:.4g}}<extra>{side}</extra>",
                }
            )
    n = max((len(r.rows) for r, _ in sides.values()), default=0)
    return Plot(pid, title, data, {"xaxis": trial_axis(n), "yaxis": axis(ytitle, log=True)})


def _sides_sections(folder: Path, sides: dict, labels: dict[str, str], headline: str, what: str) -> list:
    """The verdicts of every side in one table, their learning curves and efforts on one figure."""
    keys: list[str] = []
    for _, diag in sides.values():
        keys += [f.key for f in diag.findings if f.key not in keys]
    verdicts = tuple(
        (k, *(next((f.verdict for f in d.findings if f.key == k), "-") for _, d in sides.values()))
        for k in keys
    )
    header = ("finding", *(f"{s} ({labels[s]})" if labels.get(s, s) != s else s for s in sides))
    return [
        Section(
            "Verdicts side by side",
            (
                Text(headline, strong=True),
                Table(header, verdicts, caption="each side's findings (its summary.json)", id="verdicts"),
                *(Text(f"{s}: learning bar {d.bar_words()}") for s, (_, d) in sides.items()),
            ),
        ),
        Section(
            "Learning side by side",
            (
                _both(
                    sides,
                    f"{what}-learning",
                    "Tracking error per trial, side by side",
                    [("max_abs_z1", "max|z1,k|"), ("rms_z1", "rms z1,k")],
                    "z1 (rad)",
                ),
                _both(
                    sides,
                    f"{what}-effort",
                    "Control effort per trial, side by side",
                    [("max_abs_u", "max|u_k|")],
                    "u (rad)",
                ),
            ),
        ),
    ]


def _closing(folder: Path, document: str, provenance) -> list:
    static = figures_section(pngs(folder))
    return [
        *([static] if static is not None else []),
        links_section(folder, document),
        Section("Provenance", tuple(made_line(provenance))),
    ]


def compare_view(folder: Path) -> Page:
    """The comparison's page (module docstring)."""
    cj = read_json(folder / "compare.json")
    sides = {s: v for s in SIDES if (v := _side(folder, s)) is not None}
    labels = {s: (cj.get("plants", {}).get(s) or {}).get("label", s) for s in SIDES}
    sections = _sides_sections(folder, sides, labels, cj.get("headline", ""), "compare")
    agreement = dict(cj.get("agreement", {}))
    if agreement:
        sections += [
            Section("How far they agree", s.blocks) for s in summary_sections(agreement, "agreement")
        ]
    sections += _closing(folder, "compare.md", cj.get("provenance"))
    lines = tuple(
        f"{s}: {labels[s]}, {r.trials_run} of {r.trials_planned} trials, {r.status}"
        for s, (r, _) in sides.items()
    )
    return Page(f"Comparison: {cj.get('scenario', '?')}", lines, tuple(sections))


def baselines_view(folder: Path) -> Page:
    """The baselines' page: one side per controller (module docstring)."""
    bj = read_json(folder / "baselines.json")
    names = [c for c in bj.get("controllers", []) if (folder / c / "summary.json").is_file()]
    sides = {c: v for c in names if (v := _side(folder, c)) is not None}
    sections = _sides_sections(folder, sides, {}, bj.get("headline", ""), "baselines")
    sections += _closing(folder, "baselines.md", bj.get("provenance"))
    lines = tuple(
        f"{c}: {r.trials_run} of {r.trials_planned} trials, {r.status}" for c, (r, _) in sides.items()
    )
    scenario = bj.get("scenario")
    name = scenario.get("name", "?") if isinstance(scenario, dict) else scenario
    return Page(f"Baselines: {name}", lines, tuple(sections))
