"""The run folder's report: verdicts in plain words, the paper's figures 2-9, the choices
made. :func:`finish_run` writes everything a run folder holds besides its checkpoint."""

from __future__ import annotations

import functools
from pathlib import Path

import numpy as np

from ailc.core.fileio import write_text
from ailc.core.findings import Diagnosis
from ailc.core.registry import controller_class, plant_class, plant_simulators
from ailc.core.version import provenance
from ailc.flying.results import TRIAL_HEAD, TRIAL_TAIL, CampaignResult, register_figures
from ailc.judging.verdicts import diagnose
from ailc.plants.companion import Section, sample_rows
from ailc.reports.figures import (
    DEG,
    Figure,
    disturbance_figure,
    per_trial,
    trace_panels,
    trajectory,
    write_figures,
)
from ailc.reports.html import finish_page
from ailc.reports.markdown import figure_lines, made_with, markdown_table
from ailc.reports.requirements import run_requirements
from ailc.scenario.file import Scenario

__all__ = [
    "finish_run",
    "judge_run",
    "run_summary",
    "write_run_report",
    "render_report",
    "choices_table",
    "run_figures",
]

_MARK = {
    "yes": "OK",
    "no": "**NO**",
    "partly": "**PARTLY**",
    "n/a": "n/a",
    "undetermined": "**UNDETERMINED**",
}


def choices_table(s: Scenario, result: CampaignResult) -> list[tuple[str, str]]:
    """(setting, value and why) rows for the report; what the paper leaves open is marked."""
    ref = s.reference
    return [
        *result.facts.rows,
        ("trial length T (paper: not given)", f"{s.T:g} s"),
        (
            (
                "time (paper: continuous time)",
                f"continuous: the plant, the laws and the estimates integrated together ({s.solver.text()}), "
                f"outputs on a {s.dt:g} s grid; the plant's RK4 setting is unused",
            )
            if s.time_mode == "continuous"
            else (
                "sample period dt (paper: continuous time)",
                f"{s.dt:g} s ({1 / s.dt:g} Hz); the controller is sampled, u held over dt",
            )
        ),
        *controller_class(s.controller_type).choices(s.controller),
        (
            "reference",
            ref.text()
            + (" (offset = the plant's undisturbed initial gamma)" if s.reference_offset_initial else ""),
        ),
        ("divergence bounds", f"|u| <= {s.max_abs_u:g} rad, |gamma|, |alpha|, |q| <= {s.max_abs_x}"),
    ]


def run_figures(result: CampaignResult) -> list[Figure]:
    """The paper's figures 2-9 (same numbering), a diverged trial, and the plant's own figures."""
    if not result.rows:
        return []
    r = result

    def series(cols, ylabel, title, log=False, scale=1.0):
        return lambda: per_trial(r, cols, ylabel, title, log, scale)

    figs = [
        Figure(
            "fig02_max_abs_z1.png",
            "Figure 2: max|z1,k| (and rms z1,k) against trial k, in deg",
            series(
                [("max_abs_z1", "max|z1,k|"), ("rms_z1", "rms z1,k")],
                "deg",
                f"{r.scenario_name}: tracking error per trial",
                log=True,
                scale=DEG,
            ),
        ),
    ]
    ctl_cols = set(r.columns)
    for name, caption, cols, ylabel, title, log in _ESTIMATE_FIGURES:
        if all(c in ctl_cols for c, _ in cols):
            figs.append(Figure(name, caption, series(cols, ylabel, title, log)))
    figs.append(
        Figure(
            "fig07_u_norm.png",
            "Figure 7: ||u_k|| (L2 norm over [0, T]) and max|u_k|, in deg",
            series(
                [("norm_u", "||u_k|| (L2)"), ("max_abs_u", "max|u_k|")],
                "deg (L2: deg s^0.5)",
                "control effort",
                log=True,
                scale=DEG,
            ),
        )
    )
    first, last_k = r.traces.get(1), r.last_complete_trace()
    if first is not None:
        figs.append(
            Figure(
                "fig08_first_trial.png",
                "Figure 8: the first trial (no learning yet): reference and output",
                lambda: trajectory(first, "trial 1 (before any learning)"),
            )
        )
    if last_k is not None:
        figs.append(
            Figure(
                "fig09_last_trial.png",
                "Figure 9: the last completed trial: reference and output",
                lambda: trajectory(r.traces[last_k], f"trial {last_k} (last completed)"),
            )
        )
    complete = set(r.complete_trials())
    div = [k for k in sorted(r.traces) if k not in complete]
    if div:
        figs.append(
            Figure(
                f"fig09b_diverged_trial_{div[0]:04d}.png",
                f"The diverged trial {div[0]}, up to the sample where it was stopped",
                lambda: trajectory(r.traces[div[0]], f"trial {div[0]} (diverged)"),
            )
        )
    if first is not None and any(c in r.telemetry_labels for c in ("gust", "u_applied", "gamma_true")):
        kept = [k for k in (1, last_k) if k is not None and k in r.traces]
        figs.append(
            Figure(
                "fig11_disturbances.png",
                "The disturbances' realisation in the first and last "
                "completed trials (gust; applied against commanded u; true against sensed gamma)",
                lambda: disturbance_figure(r, sorted(set(kept))),
            )
        )
    return figs + [
        Figure(spec.name, spec.caption, functools.partial(trace_panels, r, spec))
        for spec in plant_class(r.facts.kind).companion.figures(r)
    ]


register_figures(run_figures)

#: figures 3-6 of the paper: the estimates at the end of each trial (drawn when the columns exist)
_ESTIMATE_FIGURES = (
    (
        "fig03_w_norms.png",
        "Figure 3: ||w_hat_i,k|| at the end of each trial",
        [("w1_norm", "||w1||"), ("w2_norm", "||w2||"), ("w3_norm", "||w3||")],
        "norm",
        "weight estimates",
        False,
    ),
    (
        "fig04_S_norms.png",
        "Figure 4: ||S_hat_i,k|| at the end of each trial",
        [("S1", "||S1||"), ("S2", "||S2||"), ("S3", "||S3||")],
        "value",
        "S estimates",
        True,
    ),
    (
        "fig05_P1.png",
        "Figure 5: ||P_hat_1,k|| at the end of each trial",
        [("P1", "||P1||")],
        "value",
        "P1 estimate (1/a1 = 1/Lbar_a)",
        False,
    ),
    (
        "fig06_P2.png",
        "Figure 6: ||P_hat_2,k|| at the end of each trial",
        [("P2", "||P2||")],
        "value",
        "P2 estimate (1/a3 = 1/M_delta)",
        False,
    ),
)


def _trial_table(result: CampaignResult, scenario: Scenario) -> list[str]:
    """The per-trial excerpt: the common columns, the controller's summary ones, the plant's."""
    ctl = controller_class(scenario.controller_type)
    plant_cols = result.columns[len(TRIAL_HEAD) + len(ctl.trial_columns) + len(TRIAL_TAIL) :]
    cols = TRIAL_HEAD + list(ctl.summary_columns) + ["diverged"] + plant_cols + ["reset_error"]
    return [
        "## Per-trial summary (excerpt; all trials in trials.csv)",
        "",
        markdown_table(cols, [[result.rows[i][c] for c in cols] for i in sample_rows(len(result.rows))]),
        "",
    ]


def _disturbance_lines(result: CampaignResult) -> list[str]:
    """The report's "Disturbances" section: what was on, and the size of what was drawn."""
    facts = result.facts
    if not facts.disturbances:
        return []
    lines = [
        "## Disturbances",
        "",
        "Departures from the perfectly repeated world of iterative learning "
        "(scenario key `disturbances`; "
        + ("realisations drawn anew every trial" if facts.varied else "the same realisation every trial")
        + "):",
        "",
        markdown_table(["part", "what"], [list(r) for r in facts.disturbances]),
        "",
    ]
    sizes = []
    for col, what, unit in (
        ("rms_gust", "rms vertical gust", "m/s"),
        ("init_dgamma", "initial gamma offset", "rad"),
        ("init_dalpha", "initial alpha offset", "rad"),
        ("init_dq", "initial q offset", "rad/s"),
        ("init_dVT", "initial V_T offset", "m/s"),
        ("rms_z1_sensed", "rms z1 as sensed", "rad"),
    ):
        if col in result.columns and result.rows:
            v = np.abs(result.column(col))
            sizes.append([what, f"{v[0]:.4g}", f"{v[-1]:.4g}", f"{np.nanmax(v):.4g}", unit])
    if sizes:
        lines += [
            "Realised, per trial (first, last, largest |value|); `rms_z1` in trials.csv is the true "
            "tracking error, `rms_z1_sensed` the one the controller saw:",
            "",
            markdown_table(["quantity", "trial 1", "last trial", "largest", "unit"], sizes),
            "",
        ]
    return lines


def render_report(
    result: CampaignResult,
    scenario: Scenario,
    diagnosis: Diagnosis,
    figures: dict[str, str],
    made: dict | None = None,
    requirements: str = "",
) -> str:
    """The report's Markdown text; ``made``: its provenance (:func:`ailc.core.version.provenance`);
    ``requirements``: the requirements' section (:func:`.requirements.run_requirements`), before it."""
    status = "completed" if result.success else "STOPPED (diverged)"
    lines = [
        f"# AILC campaign: {scenario.name}",
        "",
        scenario.description.strip(),
        "",
        f"- plant: **{result.facts.label}**"
        + (f" (from `{result.facts.source}`)" if result.facts.source else ""),
        f"- controller: **{result.controller_kind}**",
        f"- trials: {result.trials_run} of {result.trials_planned} planned, status: **{status}**",
        f"- scenario file: `{scenario.source}`",
        "",
        "## Verdict",
        "",
        f"**Learning bar** ({diagnosis.bar}): **{diagnosis.bar_words()}**.",
        "",
    ]
    lines += [f"- {_MARK[f.verdict]} ({f.key}): {f.text}" for f in diagnosis.findings]
    lines += ["", "## Figures", ""]
    for name in figures:
        lines += figure_lines(name, figures)
    lines += [
        "## Choices made (what the paper leaves open)",
        "",
        markdown_table(["setting", "value"], [list(r) for r in choices_table(scenario, result)]),
        "",
    ]
    lines += _disturbance_lines(result)
    for section in plant_class(result.facts.kind).companion.sections(result):
        lines += section_lines(section)
    lines += _trial_table(result, scenario)
    if result.message:
        lines += ["## Stop", "", result.message, ""]
    t = result.timing
    if t:
        lines += [
            f"Wall time {t.get('wall_s', float('nan')):.3g} s for {t.get('trials_this_run', 0)} trials "
            "in this run.",
            "",
        ]
    return "\n".join(lines + ([requirements] if requirements else []) + made_with(made))


def section_lines(section: Section) -> list[str]:
    """A plant's report section (:class:`ailc.plants.companion.Section`) in Markdown."""
    lines = [f"## {section.title}", "", section.text, ""]
    if section.header:
        lines += [markdown_table(list(section.header), [list(r) for r in section.rows]), ""]
    return lines


def headline(result: CampaignResult, diag: Diagnosis) -> str:
    """One line: trials, max|z1| first -> last, the bar; or why it stopped."""
    if not result.success:
        return f"stopped: {result.message}"
    n = diag.numbers
    return (
        f"{result.trials_run} trials, max|z1| {n.get('first_max_abs_z1', float('nan')):.3g} -> "
        f"{n.get('last_max_abs_z1', float('nan')):.3g} rad; learning bar {diag.bar_words()}"
    )


def judge_run(result: CampaignResult, scenario: Scenario, extra: tuple = ()) -> Diagnosis:
    """The run report's verdicts on a campaign (:func:`ailc.judging.verdicts.diagnose`, with the
    ``extra`` findings: a cause found by a re-flight) and its headline."""
    diag = diagnose(result, scenario, extra)
    diag.headline = headline(result, diag)
    return diag


def run_summary(
    result: CampaignResult, scenario: Scenario, diag: Diagnosis, made: dict | None = None
) -> dict:
    """summary.json's content: the campaign's summary with the diagnosis, the requirements and the
    provenance (``made``; default: the versions and the date now)."""
    made = made if made is not None else provenance(plant_simulators([result.facts.kind]))
    req_json, _ = run_requirements(result, scenario)  # (none without requirements)
    return result.summary({"diagnosis": diag.to_json(), **req_json, "provenance": made})


def write_run_report(run_dir: Path, result: CampaignResult, scenario: Scenario, diag: Diagnosis) -> None:
    """Write trials.csv (unless the store wrote it there), summary.json (the diagnosis ``diag``, the
    requirements, the provenance), the figures, report.md and report.html into the run folder
    ``run_dir`` (the kept traces are in ``traces/`` already)."""
    run_dir = Path(run_dir)
    made = provenance(plant_simulators([result.facts.kind]))
    req_json, req_text = run_requirements(result, scenario)  # (none without requirements)
    result.save(run_dir, {"diagnosis": diag.to_json(), **req_json, "provenance": made})
    figures = write_figures(run_dir, run_figures(result))
    write_text(run_dir / "report.md", render_report(result, scenario, diag, figures, made, req_text))
    finish_page(run_dir, "run")  # (from the files just written: ailc report FOLDER writes the same)


def finish_run(result: CampaignResult, scenario: Scenario, run_dir: Path, extra: tuple = ()) -> Diagnosis:
    """Judge the campaign (:func:`judge_run`) and write its report into ``run_dir``
    (:func:`write_run_report`); the diagnosis."""
    diag = judge_run(result, scenario, extra)
    write_run_report(run_dir, result, scenario, diag)
    return diag
