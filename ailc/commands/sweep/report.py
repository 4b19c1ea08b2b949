"""The sweep report: what was varied, the pass rate and its confidence bound in words, the
figures, the worst cases with the command that re-runs each."""

from __future__ import annotations

import functools
import math
from pathlib import Path

import numpy as np

from ailc.batch.sensitivity import Indices
from ailc.batch.sweep import SweepOutcome, ratio_of, summary, worst_cases
from ailc.commands.sweep.sensitivity import sensitivity_lines, sobol_figures
from ailc.core.catalog import display
from ailc.core.fileio import write_text
from ailc.core.registry import plant_class, plant_simulators
from ailc.core.version import provenance
from ailc.reports.figures import Figure, grid, subplots, write_figures
from ailc.reports.markdown import figure_lines, made_with, markdown_table

__all__ = ["write_sweep_report", "sweep_figures"]


def _numeric(values) -> bool:
    return all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values)


def _stacked(values: list, top: float) -> list[float]:
    """Heights for markers at the top of a log axis: cases at the same x stacked upwards
    (each x 15% above the one before), so that overlapping diverged cases all show."""
    seen: dict = {}
    out = []
    for v in values:
        seen[v] = seen.get(v, -1) + 1
        out.append(top * 1.15 ** seen[v])
    return out


def _pass_line(result: SweepOutcome) -> float | None:
    """The rms ratio a case must not pass (the sweep's ``pass``, else the plant's learning bar's);
    None when neither asks one (a case then passes on other numbers)."""
    c = result.spec.criteria
    if not c.bar:
        return c.rms_ratio
    bar = plant_class(result.spec.base.plant_type).companion.learning_bar
    return None if bar is None else bar.rms_ratio


def _scatter(result: SweepOutcome, key: str):
    fig, ax = subplots(figsize=(6.4, 3.6))
    ok = [r for r in result.rows if r["pass"]]
    bad = [r for r in result.rows if not r["pass"] and math.isfinite(ratio_of(r))]
    lost = [r for r in result.rows if not math.isfinite(ratio_of(r))]
    top = max([ratio_of(r) for r in ok + bad] + [1.0]) * 1.5
    ax.scatter([r[key] for r in ok], [ratio_of(r) for r in ok], s=14, label="pass")
    ax.scatter([r[key] for r in bad], [ratio_of(r) for r in bad], s=22, marker="x", c="C3", label="fail")
    if lost:
        ax.scatter(
            [r[key] for r in lost],
            _stacked([r[key] for r in lost], top),
            s=30,
            marker="^",
            c="k",
            label=f"diverged / error ({len(lost)}, stacked at the top)",
        )
    line = _pass_line(result)
    if line is not None:
        ax.axhline(line, color="k", ls="--", lw=0.9, label=f"pass line: rms ratio <= {line:g}")
    ax.set_yscale("log")
    ax.set_xlabel(key)
    ax.set_ylabel("last rms z1 / trial 1's")
    ax.set_title(f"{result.spec.name}: learning ratio against {key}", fontsize=10)
    grid(ax)
    ax.legend(fontsize=7)
    return fig


def _heatmap(result: SweepOutcome, kx: str, ky: str):
    xs, ys = result.spec.grid[kx], result.spec.grid[ky]
    z = np.full((len(ys), len(xs)), np.nan)
    for r in result.rows:
        ratio = ratio_of(r)
        z[ys.index(r[ky]), xs.index(r[kx])] = math.log10(ratio) if math.isfinite(ratio) else np.nan
    fig, ax = subplots(figsize=(6.4, 4.2))
    im = ax.imshow(z, origin="lower", aspect="auto", cmap="viridis")
    ax.set_xticks(range(len(xs)), [f"{x:g}" if _numeric([x]) else str(x) for x in xs])
    ax.set_yticks(range(len(ys)), [f"{y:g}" if _numeric([y]) else str(y) for y in ys])
    for r in result.rows:
        i, j = ys.index(r[ky]), xs.index(r[kx])
        ratio = ratio_of(r)
        text = ("error" if r["error"] else "diverged" if r["diverged"] else f"{ratio:.2g}") + (
            "" if r["pass"] else "\nfails"
        )
        ax.text(
            j,
            i,
            text,
            ha="center",
            va="center",
            fontsize=8,
            color="k" if not math.isfinite(ratio) or z[i, j] > np.nanmean(z) else "w",
        )
    ax.set_xlabel(kx)
    ax.set_ylabel(ky)
    fig.colorbar(im, ax=ax, label="log10(last rms z1 / trial 1's)")
    ax.set_title(f"{result.spec.name}: learning ratio over the grid", fontsize=10)
    return fig


def _histogram(result: SweepOutcome):
    vals = np.array([ratio_of(r) for r in result.rows])
    finite = vals[np.isfinite(vals) & (vals > 0)]
    fig, ax = subplots(figsize=(6.4, 3.4))
    if len(finite):
        lo, hi = np.log10(finite.min()), np.log10(finite.max())
        bins = np.logspace(lo - 0.05, hi + 0.05, min(30, max(5, len(finite) // 3)))
        ax.hist(finite, bins=bins)
        ax.set_xscale("log")
    ax.set_xlabel("last rms z1 / trial 1's")
    ax.set_ylabel("cases")
    ax.set_title(
        f"{result.spec.name}: {len(finite)} cases flown to the end, "
        f"{int((~np.isfinite(vals)).sum())} diverged or failed",
        fontsize=10,
    )
    grid(ax)
    return fig


def sweep_figures(result: SweepOutcome, sobol: tuple[Indices, ...] = ()) -> list[Figure]:
    """The report's figures: the learning ratio against each numeric key, over a two-key grid, its
    histogram, and the Sobol' indices (``sobol``: :func:`~ailc.commands.sweep.sensitivity.sobol_indices`)."""
    return _figures(result) + sobol_figures(sobol)


def _figures(result: SweepOutcome) -> list[Figure]:
    r = result
    figs = []
    for i, key in enumerate(r.spec.keys):
        if _numeric([row[key] for row in r.rows]):
            figs.append(
                Figure(
                    f"sweep_{i + 1:02d}_ratio_vs_{key.replace('.', '_')}.png",
                    f"The learning ratio against {key} (failures marked)",
                    functools.partial(_scatter, r, key),
                )
            )
    if len(r.spec.grid) == 2 and not r.spec.draws:
        kx, ky = list(r.spec.grid)
        figs.append(
            Figure(
                "sweep_heatmap.png",
                "The learning ratio (last rms z1 / trial 1's) over the "
                f"{kx} x {ky} grid; blank cells diverged or failed",
                lambda: _heatmap(r, kx, ky),
            )
        )
    figs.append(Figure("sweep_histogram.png", "Histogram of the learning ratio", lambda: _histogram(r)))
    return figs


def _why(row: dict) -> str:
    if row["error"]:
        return row["error"][:100]
    if row["diverged"]:
        return f"trial {row['trials_run']} diverged: {row['reason'][:80]}"
    return ""


def _confidence_words(s: dict, has_grid: bool, saltelli: bool = False) -> str:
    n, k = s["cases"], s["passed"]
    if not n:
        return "No case ran."
    low = s["pass_rate_lower_95"]
    caveat = (
        "; it treats the cases as independent draws, which a grid's are not: read it as a statement "
        "about these cases"
        if has_grid
        else "; it treats the cases as independent draws, which Saltelli's are not (each of the N samples "
        "gives keys + 2 cases sharing coordinates): read it as a statement about these cases"
        if saltelli
        else "; the cases are independent draws from the distributions above, and the bound is about them"
    )
    return (
        f"{n - k} of {n} cases failed to pass: success rate {100 * s['pass_rate']:.3g}%, and "
        f">= {100 * low:.3g}% at 95% confidence (exact one-sided Clopper-Pearson bound{caveat})."
    )


def write_sweep_report(
    result: SweepOutcome, out: Path, folder_name: str, sobol: tuple[Indices, ...] | None = None
) -> dict:
    """Write sweep.md and its figures into ``out`` (the folder ``folder_name``, as the worst cases'
    commands name it); return the summary. ``sobol``: the Sobol' indices, when worked out already."""
    s, spec = summary(result), result.spec
    figures = write_figures(out, _figures(result))
    lines = [
        f"# Sweep: {spec.name}",
        "",
        spec.description.strip(),
        "",
        f"- base scenario: `{display(Path(spec.base.source).resolve())}` ({spec.base.plant_type} plant, "
        f"{spec.base.trials} trials of {spec.base.T:g} s each)",
        f"- sweep file: `{spec.source}`",
        f"- cases: {s['cases']} ({s['errors']} raised an error, {s['diverged']} diverged)",
        f"- engine: {result.engine}",
        "",
        "## What was varied",
        "",
    ]
    for key, values in spec.grid.items():
        lines.append(f"- grid `{key}`: {', '.join(map(str, values))}")
    if spec.draws:
        lines.append(
            f"- Monte Carlo, {spec.samples} samples, seed {spec.seed}"
            + (" at every grid point" if spec.grid else "")
            + ":"
        )
        lines += [f"  - `{k}`: {d.text()}" for k, d in spec.draws.items()]
    lines += [
        "",
        "## Pass rate",
        "",
        f"A case passes when: {spec.criteria.text()}.",
        "",
        f"**{s['passed']} of {s['cases']} cases pass.** "
        + _confidence_words(s, bool(spec.grid), bool(spec.sensitivity)),
        "",
        "## Figures",
        "",
    ]
    for name in figures:
        lines += figure_lines(name, figures)
    lines += sensitivity_lines(result, out, sobol)  # (sensitivity: sobol only)
    worst = worst_cases(result, min(10, len(result.rows)))
    lines += [
        "## Worst cases",
        "",
        "Each re-runs alone: `ailc run " + folder_name + "/cases/<case>.yaml` reproduces its row.",
        "",
    ]
    cols = ["case", *spec.keys, "rms_ratio", "max_ratio", "max_abs_u", "diverged", "pass"]
    lines += [markdown_table(cols + ["why"], [[r[c] for c in cols] + [_why(r)] for r in worst]), ""]
    t = result.timing
    lines += [
        "Every case in `sweep.csv`; every number, the settings and the timings in `sweep.json` "
        f"(wall {t.get('wall_s', math.nan):.3g} s for {t.get('cases_this_run', 0)} cases in this "
        "run).",
        "",
    ]
    lines += made_with(provenance(plant_simulators([spec.base.plant_type])))
    write_text(out / "sweep.md", "\n".join(lines))
    return s
