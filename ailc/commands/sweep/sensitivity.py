"""The Sobol' section of a sweep report (``sensitivity: sobol``, :mod:`ailc.batch.sensitivity`): the
first-order and total indices (SALib), with their 95% bootstrap intervals, of the learning ratio, the
robustness (when the base scenario has requirements) and the pass/fail outcome; ``sobol.json``
holds the numbers and ``sweep_sobol.png`` draws them."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ailc.batch.sensitivity import Indices, sobol
from ailc.batch.sweep import SweepOutcome, ratio_of
from ailc.core.fileio import write_json
from ailc.core.units import fmt
from ailc.flying.results import finite_json
from ailc.reports.figures import Figure, grid, subplots, write_figures
from ailc.reports.markdown import figure_lines, markdown_table

__all__ = ["sensitivity_lines", "outcomes", "sobol_indices", "sobol_figures"]


def outcomes(result: SweepOutcome) -> dict[str, list[float]]:
    """Each outcome's value per case: the learning ratio (last rms z1 / trial 1's; none for a case
    that diverged or failed), the robustness (with requirements), pass (1) or not (0)."""
    rows = result.rows
    out = {"learning ratio": [ratio_of(r) if math.isfinite(ratio_of(r)) else math.nan for r in rows]}
    if rows and "robustness" in rows[0]:
        out["robustness"] = [
            float(r["robustness"]) if isinstance(r["robustness"], (int, float)) else math.nan for r in rows
        ]
    out["pass"] = [float(r["pass"] or 0) for r in rows]
    return out


def _figure(found: list[Indices]):
    ok = [i for i in found if not i.undetermined]
    fig, axes = subplots(len(ok), 1, figsize=(6.4, 2.4 * len(ok)))
    for ax, ind in zip(np.atleast_1d(axes), ok):
        x = np.arange(len(ind.keys))
        for off, vals, conf, label in (
            (-0.18, ind.first, ind.first_conf, "first order"),
            (0.18, ind.total, ind.total_conf, "total"),
        ):
            err = [c if math.isfinite(c) else 0.0 for c in conf]
            ax.bar(x + off, vals, 0.36, yerr=err, capsize=2, label=label)
        ax.set_xticks(x, [k.split(".")[-1] for k in ind.keys], fontsize=7)
        ax.set_ylabel("index")
        ax.set_title(f"Sobol' indices of the {ind.outcome} (95% bootstrap intervals)", fontsize=9)
        grid(ax)
        ax.legend(fontsize=7)
    return fig


def sobol_indices(result: SweepOutcome) -> tuple[Indices, ...]:
    """Each outcome's indices (:func:`outcomes`; none unless the sweep asks for ``sensitivity:
    sobol``)."""
    spec = result.spec
    if not spec.sensitivity:
        return ()
    keys = list(spec.draws)
    return tuple(sobol(name, vals, keys, spec.samples, spec.seed) for name, vals in outcomes(result).items())


def sobol_figures(found: tuple[Indices, ...]) -> list[Figure]:
    """The section's figure (none when no outcome has indices)."""
    if not any(not i.undetermined for i in found):
        return []
    return [Figure("sweep_sobol.png", "Sobol' indices of each outcome", lambda: _figure(list(found)))]


def sensitivity_lines(result: SweepOutcome, out: Path, found: tuple[Indices, ...] | None = None) -> list[str]:
    """The section's Markdown, its sobol.json and figure written into ``out`` (none unless the
    sweep asks for ``sensitivity: sobol``); ``found``: the indices (default :func:`sobol_indices`)."""
    spec = result.spec
    if not spec.sensitivity:
        return []
    keys = list(spec.draws)
    found = sobol_indices(result) if found is None else found
    write_json(
        out / "sobol.json",
        finite_json(
            {
                "samples": spec.samples,
                "seed": spec.seed,
                "keys": keys,
                "outcomes": [i.to_json() for i in found],
            }
        ),
    )
    lines = [
        "## Which uncertainty matters (Sobol' indices)",
        "",
        f"Saltelli's design: N = {spec.samples} samples x ({len(keys)} keys + 2) = {len(result.rows)} "
        "cases; first-order index: the share of the outcome's variance a key explains alone; total: "
        "with all its interactions (+- the half-width of the 95% bootstrap interval; SALib). Numbers in "
        "`sobol.json`.",
        "",
    ]
    for ind in found:
        if ind.undetermined:
            lines += [f"- {ind.outcome}: undetermined ({ind.undetermined}).", ""]
            continue
        rows = [
            [k, f"{fmt(f, 3)} +- {fmt(fc, 2)}", f"{fmt(t, 3)} +- {fmt(tc, 2)}"]
            for k, f, fc, t, tc in sorted(
                zip(ind.keys, ind.first, ind.first_conf, ind.total, ind.total_conf), key=lambda z: -z[3]
            )
        ]
        lines += [f"**{ind.outcome}**:", "", markdown_table(["key", "first order", "total"], rows), ""]
    figures = sobol_figures(found)
    if figures:
        lines += figure_lines("sweep_sobol.png", write_figures(out, figures))
    return lines
