"""The probability report: the statement in words that follow from the numbers (the estimate, its
95% interval, the method, the campaigns), the inputs, the subset levels or FORM's design point,
the most probable failure point and the command that reproduces it, and the samples over the two
most important inputs (FORM's importance factors: each input's share of the squared distance of
the most probable failure point from the origin of standard normal space)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ailc.batch.reliability import Estimate
from ailc.core.catalog import display
from ailc.core.fileio import write_text
from ailc.core.units import fmt
from ailc.reports.figures import Figure, grid, subplots, write_figures
from ailc.reports.markdown import figure_lines, markdown_table

if TYPE_CHECKING:
    from ailc.commands.probability import ProbabilityResult

__all__ = ["statement", "probability_figures", "write_probability_report", "METHOD_NAMES"]

#: each method as a sentence names it
METHOD_NAMES = {
    "subset": "subset simulation",
    "form_is": "importance sampling around FORM's design point",
    "monte_carlo": "crude Monte Carlo",
}


def _p(x: float) -> str:
    return "0" if x == 0 else ("inf" if not math.isfinite(x) else f"{x:.2g}" if x >= 0.01 else f"{x:.1e}")


def statement(e: Estimate) -> str:
    """``P(violation) = 1.2e-04 (95%: 6.1e-05 to 2.3e-04), subset simulation, 3,400 campaigns``."""
    lo, hi = e.ci95
    cov = f", c.o.v. {e.cov:.2f}" if math.isfinite(e.cov) else ""
    if e.p_f == 0:
        head = f"no violation in {e.campaigns:,} campaigns: P(violation) <= {_p(hi)} at 95%"
    else:
        head = f"P(violation) = {_p(e.p_f)} (95%: {_p(lo)} to {_p(hi)}{cov})"
    return f"{head}, {METHOD_NAMES[e.method]}, {e.campaigns:,} campaigns"


def _samples_figure(result: ProbabilityResult, keys: list[str]):
    e = result.estimate
    idx = [result.spec.keys.index(k) for k in keys]
    fig, ax = subplots(figsize=(6.4, 4.6))
    x = np.array([[r["x"][i] for i in idx] for r in result.rows], dtype=float).reshape(len(result.rows), -1)
    fail = np.array([_g(r) < 0 for r in result.rows], dtype=bool)
    for n, s in enumerate(e.stages):
        sl = slice(s.start, s.stop)
        xs, fs = x[sl], fail[sl]
        y = xs[:, 1] if len(keys) > 1 else np.array([_g(r) for r in result.rows[sl]])
        ax.scatter(xs[~fs, 0], y[~fs], s=6, c=f"C{n % 10}", alpha=0.5, label=f"{s.name} ({s.stop - s.start})")
        ax.scatter(xs[fs, 0], y[fs], s=16, marker="x", c=f"C{n % 10}")
    if e.design_point is not None and len(keys) > 1:
        ax.plot(
            *[e.design_point[i] for i in idx], "k*", ms=14, label=f"FORM's design point (beta {e.beta:.3g})"
        )
    w = result.worst
    if w is not None and len(keys) > 1:
        ax.plot(*[w["x"][i] for i in idx], "kD", ms=7, mfc="none", label="most probable failure flown")
    ax.set_xlabel(keys[0])
    ax.set_ylabel(keys[1] if len(keys) > 1 else "robustness")
    ax.set_title(f"{result.spec.name}: the samples (x: violates)", fontsize=10)
    grid(ax)
    ax.legend(fontsize=7)
    return fig


def _g(row: dict) -> float:
    v = row.get("robustness")
    return float(v) if isinstance(v, (int, float)) and math.isfinite(v) else -math.inf


def _top(result: ProbabilityResult) -> list[str]:
    imp = [k for k, _ in result.importance()]
    return (imp + [k for k in result.spec.keys if k not in imp])[:2]


def probability_figures(result: ProbabilityResult) -> list[Figure]:
    """The samples of each stage (subset level, FORM, importance sampling) over the two most
    important inputs, the failing ones marked."""
    top = _top(result)
    if not result.rows:
        return []
    return [
        Figure(
            "probability_samples.png",
            f"The campaigns of each stage over the most important inputs ({', '.join(top)}); "
            "crosses violate a requirement",
            lambda: _samples_figure(result, top),
        )
    ]


def _level_lines(e: Estimate) -> list[str]:
    if not e.levels:
        return []
    rows = [
        [i + 1, fmt(lv.threshold, 4), fmt(lv.probability, 3), fmt(lv.gamma, 3), _p(lv.p_f), fmt(lv.cov, 3)]
        for i, lv in enumerate(e.levels)
    ]
    return [
        "## The levels",
        "",
        "Each level keeps the campaigns of robustness below its threshold (the last: 0); gamma is the "
        "correlation factor of its Markov chains (Au & Beck 2001), counted in the c.o.v.",
        "",
        markdown_table(
            ["level", "threshold", "P(level | previous)", "gamma", "P so far", "c.o.v. so far"], rows
        ),
        "",
        f"The c.o.v. {fmt(e.cov, 3)} takes the levels as uncorrelated (Au & Beck's estimate); fully "
        f"correlated levels give {fmt(e.cov_upper, 3)}, which the 95% interval is drawn with.",
        "",
    ]


def _form_lines(result: ProbabilityResult) -> list[str]:
    e = result.estimate
    if e.design_point is None:
        return []
    u = e.design_point_u or ()
    return [
        "## FORM's design point",
        "",
        f"Reliability index beta = {fmt(e.beta, 4)} (FORM alone: P = Phi(-beta) = {_p(e.form_p_f or 0.0)}); "
        f"the importance sampling is centred there (a unit normal in standard space).",
        "",
        markdown_table(
            ["key", "design point", "standard space"],
            [[k, fmt(v, 6), fmt(s, 4)] for k, v, s in zip(result.spec.keys, e.design_point, u)],
        ),
        "",
    ]


def _worst_lines(result: ProbabilityResult, folder: str) -> list[str]:
    w = result.worst
    if w is None:
        return ["No campaign violates a requirement.", ""]
    return [
        f"The most probable failure point flown (the violating campaign of the highest input density) is "
        f"`{w['eval']}`: robustness **{fmt(_g(w), 6)}**"
        + (f", requirement `{w['violated']}` fails" if w.get("violated") else "")
        + ".",
        "",
        markdown_table(["key", "value"], [[k, fmt(w[k], 6)] for k in result.spec.keys]),
        "",
        f"Reproduce it: `ailc run {folder}/cases/worst.yaml` (the same robustness).",
        "",
    ]


def write_probability_report(result: ProbabilityResult, out: Path, folder: str) -> None:
    """Write probability.md and its figure into ``out`` (``folder``: the folder's name as the report
    names it)."""
    spec, e = result.spec, result.estimate
    figures = write_figures(out, probability_figures(result))
    failed = sum(1 for r in result.rows if r.get("error"))
    lines = [
        f"# Probability of violation: {spec.name}",
        "",
        *([spec.description.strip(), ""] if spec.description.strip() else []),
        f"**{result.statement}.**",
        "",
        f"- base scenario: `{display(Path(spec.base.source).resolve())}` ({spec.base.plant_type} plant, "
        f"{spec.base.trials} trials of {spec.base.T:g} s each)",
        f"- probability file: `{spec.source}`",
        f"- method: {METHOD_NAMES[e.method]} (OpenTURNS), seed {spec.settings.seed}, budget "
        f"{spec.settings.budget:,} campaigns, {spec.settings.batch} flown together",
        f"- violations among the campaigns flown: {e.failures:,}"
        + (f" ({failed} failed to run, counted as violations)" if failed else ""),
        "",
        "## The inputs",
        "",
        markdown_table(["key", "distribution"], [[i.key, i.text()] for i in spec.inputs]),
        "",
        "Independent."
        if spec.correlation is None
        else "Correlated by a Gaussian copula of the normal scores' correlation "
        + "; ".join("[" + ", ".join(f"{v:g}" for v in r) + "]" for r in spec.correlation)
        + ".",
        "",
        "## Requirements",
        "",
        "A campaign violates them when its robustness (the smallest of the requirements', each divided by "
        "its scale) is below 0: the limit state g = robustness.",
        "",
        *[
            f"- `{r.name}`: {r.text()}" + (f" (scale {r.scale:g})" if r.scale != 1 else "")
            for r in spec.base.requirements
        ],
        "",
        *_level_lines(e),
        *_form_lines(result),
        "## The most probable failure point",
        "",
        *_worst_lines(result, folder),
        "## Which input matters",
        "",
        "Each input's share of the squared distance of the most probable failure point from the mean in "
        "standard normal space (FORM's importance factors alpha^2):",
        "",
        markdown_table(["key", "share"], [[k, fmt(v, 3)] for k, v in result.importance()])
        if result.importance()
        else "(no campaign violates)",
        "",
        "## Figures",
        "",
    ]
    for name in figures:
        lines += figure_lines(name, figures)
    lines += [
        f"Every campaign in `probability.csv`; each one's scenario and record in `{folder}/cases/`; the "
        "violating ones are listed in `probability.json` (`failing`).",
        "",
    ]
    write_text(out / "probability.md", "\n".join(lines))
