"""The run folder's page: the verdicts with their numbers (summary.json's diagnosis), the learning
curve (rms and max|z1| per trial, log scale), the control effort and the estimates per trial
(trials.csv), the kept traces (traces/*.npz: gamma against the reference, u, z1 and the
estimated derivatives) with a trial selector, every trial in a sortable table."""

from __future__ import annotations

import json
from pathlib import Path

from ailc.core.findings import Diagnosis
from ailc.core.units import fmt
from ailc.flying.results import CampaignResult
from ailc.reports.figures import envelope
from ailc.reports.html.folder import figures_section, links_section, made_line, pngs, read_json
from ailc.reports.html.generic import summary_sections
from ailc.reports.html.page import PALETTE, Page, Plot, Section, Table, Text, axis, series

__all__ = ["run_view", "verdict_rows", "VERDICT_HEADER", "trace_panels", "trial_axis"]

#: the verdict table's columns
VERDICT_HEADER = ("finding", "verdict", "what it found", "numbers")
#: samples of a trace a figure keeps per signal: the envelope of 1500 buckets (the folder keeps all)
BUCKETS = 1500
#: the most trials the table lists (every one is in trials.csv)
MOST_TRIALS = 2000

#: the kept traces' panels: (title of the y axis, [(label, name in the legend)])
_PANELS = (
    ("gamma (rad)", [("x1", "gamma"), ("yr", "reference y_r")]),
    ("u (rad)", [("u", "u")]),
    ("z1 (rad)", [("z1", "z1 = gamma - y_r")]),
    ("estimated derivatives", [("alpha1_dot", "alpha1_dot (rad/s)"), ("alpha2_dot", "alpha2_dot (rad/s^2)")]),
)


def _numbers(numbers: dict) -> str:
    """A finding's numbers on one line: each scalar (floats to 4 digits); a list or a mapping by its
    length (summary.json holds it whole)."""

    def one(v) -> str:
        if isinstance(v, float):
            return fmt(v, 4)
        if isinstance(v, (list, dict)):
            return f"({len(v)} entries in summary.json)" if len(str(v)) > 60 else str(v)
        return str(v)

    return "; ".join(f"{k} = {one(v)}" for k, v in numbers.items())


def trial_axis(n: int) -> dict:
    """The x axis of a per-trial figure of ``n`` trials: whole trials only."""
    extra: dict = {"dtick": 1} if n <= 20 else {}
    return axis("trial k", tickformat="d", **extra)


def verdict_rows(diag: Diagnosis) -> tuple[tuple, ...]:
    """The verdict table's rows (:data:`VERDICT_HEADER`): each finding's key, verdict, words and
    numbers, as report.md lists them."""
    return tuple((f.key, f.verdict, f.text, _numbers(f.numbers)) for f in diag.findings)


def _per_trial(result: CampaignResult, pid: str, title: str, cols, ytitle: str, log: bool, png: str) -> Plot:
    k = result.column("trial")
    data = [
        {
            "type": "scatter",
            "mode": "lines+markers",
            "name": name,
            "x": series(k),
            "y": series(result.column(c)),
            "line": {"color": PALETTE[i % len(PALETTE)], "dash": "solid" if i < len(PALETTE) else "dot"},
            "hovertemplate": f"trial %{{x}}<br>{name} %{{y:.4g}}<extra></extra>",
        }
        for i, (c, name) in enumerate(cols)
        if c in result.columns
    ]
    layout = {"xaxis": trial_axis(len(k)), "yaxis": axis(ytitle, log=log)}
    return Plot(pid, title, data, layout, png=png)


def trace_panels(result: CampaignResult) -> tuple[list[dict], dict, list[int], int]:
    """The kept traces as plotly traces on stacked panels (one subplot per :data:`_PANELS` entry
    the traces hold), the layout, the trials in order and the traces per trial."""
    labels = set(result.trace_labels)
    panels = [(t, [c for c in cols if c[0] in labels]) for t, cols in _PANELS]
    panels = [(t, cols) for t, cols in panels if cols]
    trials = sorted(result.traces)
    shown = result.last_complete_trace() or (trials[-1] if trials else None)
    data: list[dict] = []
    for k in trials:
        tr = result.traces[k]
        t = tr["t"]
        for p, (_, cols) in enumerate(panels):
            for i, (label, name) in enumerate(cols):
                x, y = envelope(t, tr[label], BUCKETS)
                data.append(
                    {
                        "type": "scatter",
                        "mode": "lines",
                        "name": f"{name}, trial {k}",
                        "legendgroup": f"p{p}",
                        "x": series(x),
                        "y": series(y),
                        "xaxis": "x",
                        "yaxis": "y" if p == 0 else f"y{p + 1}",
                        "visible": k == shown,
                        "line": {"color": PALETTE[i], "dash": "dash" if label == "yr" else "solid"},
                        "hovertemplate": f"t %{{x:.4g}} s<br>{name} %{{y:.4g}}<extra>trial {k}</extra>",
                    }
                )
    n = len(panels)
    gap = 0.04
    h = (1 - gap * (n - 1)) / max(n, 1)
    layout: dict = {"xaxis": axis("time t (s)", anchor=f"y{n}" if n > 1 else "y"), "height": 260 * n + 140}
    for p, (title, _) in enumerate(panels):
        top = 1 - p * (h + gap)
        layout["yaxis" if p == 0 else f"yaxis{p + 1}"] = axis(title, domain=[top - h, top])
    return data, layout, trials, sum(len(c) for _, c in panels)


def _traces_plot(result: CampaignResult, figures: set[str]) -> Plot | None:
    data, layout, trials, per = trace_panels(result)
    if not data:
        return None
    shown = result.last_complete_trace() or trials[-1]
    options = "".join(
        f'<option value="{k}"{" selected" if k == shown else ""}>trial {k}</option>' for k in trials
    )
    controls = f'<label>kept trial <select id="trace-trial">{options}</select></label>'
    script = (
        f"var trials={json.dumps(trials)},per={per};"
        'document.getElementById("trace-trial").addEventListener("change",function(e){'
        "var k=parseInt(e.target.value),v=[];"
        "trials.forEach(function(t){for(var i=0;i<per;i++)v.push(t===k);});"
        "Plotly.restyle(div,{visible:v});});"
    )
    png = next((n for n in ("fig09_last_trial.png", "fig08_first_trial.png") if n in figures), "")
    return Plot(
        "run-traces",
        "Kept traces: gamma against the reference, u, z1 and the estimated derivatives",
        data,
        {**layout, "showlegend": True},
        png=png,
        controls=controls,
        script=script,
        caption=f"Each signal thinned to the envelope of {BUCKETS} buckets (traces/ holds every sample).",
    )


def _trial_table(result: CampaignResult) -> Table:
    rows = result.rows[:MOST_TRIALS]
    more = f" (the first {MOST_TRIALS} of {len(result.rows)})" if len(result.rows) > MOST_TRIALS else ""
    return Table(
        tuple(result.columns),
        tuple(tuple(r[c] for c in result.columns) for r in rows),
        caption=f"every trial of trials.csv{more}; click a column to sort",
        sortable=True,
        id="trials",
    )


def run_view(folder: Path) -> Page:
    """The run folder's page (module docstring)."""
    summary = read_json(folder / "summary.json")
    result = CampaignResult.load(folder)
    figures = set(pngs(folder))
    diag = Diagnosis.from_json(summary["diagnosis"])
    status = "completed" if result.success else "STOPPED (diverged)"
    lines = (
        f"plant: {result.facts.label}; controller: {result.controller_kind}",
        f"trials: {result.trials_run} of {result.trials_planned} planned, status: {status}",
    )
    verdict = Section(
        "Verdict",
        (
            Text(f"Learning bar ({diag.bar}): {diag.bar_words()}.", strong=True),
            Table(
                VERDICT_HEADER,
                verdict_rows(diag),
                caption="the findings, as report.md lists them",
                id="verdicts",
            ),
        ),
    )
    figs = [
        _per_trial(
            result,
            "run-learning",
            "Learning curve: tracking error per trial",
            [("max_abs_z1", "max|z1,k|"), ("rms_z1", "rms z1,k")],
            "z1 (rad)",
            True,
            "fig02_max_abs_z1.png" if "fig02_max_abs_z1.png" in figures else "",
        ),
        _per_trial(
            result,
            "run-effort",
            "Control effort per trial",
            [("max_abs_u", "max|u_k|"), ("norm_u", "||u_k|| (L2 over [0, T])")],
            "u (rad; L2: rad s^0.5)",
            True,
            "fig07_u_norm.png" if "fig07_u_norm.png" in figures else "",
        ),
    ]
    est = [
        (c, c)
        for c in ("w1_norm", "w2_norm", "w3_norm", "S1", "S2", "S3", "P1", "P2", "delta_k")
        if c in result.columns
    ]
    if est:
        figs.append(
            _per_trial(result, "run-estimates", "Estimates at the end of each trial", est, "value", False, "")
        )
    traces = _traces_plot(result, figures)
    sections = [verdict, Section("Per trial", tuple(figs))]
    if traces is not None:
        sections.append(Section("Kept traces", (traces,)))
    if summary.get("requirements"):
        sections += [
            Section("Requirements", s.blocks)
            for s in summary_sections(summary["requirements"], "requirements")
        ]
    if result.message:
        sections.append(Section("Stop", (Text(result.message),)))
    sections.append(Section("Trials", (_trial_table(result),)))
    static = figures_section(pngs(folder))
    if static is not None:
        sections.append(static)
    sections.append(links_section(folder, "report.md"))
    sections.append(Section("Provenance", tuple(made_line(summary.get("provenance")))))
    return Page(f"AILC campaign: {result.scenario_name}", lines, tuple(sections))
