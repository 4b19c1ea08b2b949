"""The falsification report: the worst case found, which requirement it violates and where, the
command that reproduces it, robustness against evaluations for the optimiser and random
sampling, and the failure boundary over the most influential keys.

Influence (a stated rule): a key's influence is |Spearman's rank correlation| between its value
and the robustness over the evaluations that have one (random sampling's when there are at
least 5 of them: uniform over the box, so not biased by where the optimiser went; else every
evaluation); a choice of non-numeric values has none. The boundary figure draws the
evaluations over the one or two most influential keys and the robustness-0 contour of their
linear interpolation (matplotlib's tricontour), where both signs occur.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ailc.commands.falsify.search import WORST, Search, summary
from ailc.core.catalog import display
from ailc.core.fileio import write_text
from ailc.core.units import fmt
from ailc.reports.figures import Figure, grid, subplots, write_figures
from ailc.reports.markdown import figure_lines, markdown_table

__all__ = ["write_falsify_report", "falsify_figures", "influence", "corners_line"]


def _rob(r) -> float:
    v = r.get("robustness")
    return float(v) if isinstance(v, (int, float)) and math.isfinite(v) else math.nan


def _numeric(values) -> bool:
    return all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values)


def influence(result: Search) -> list[tuple[str, float]]:
    """(key, |Spearman rho| of key and robustness), most influential first (module docstring)."""
    import scipy.stats  # deferred (scipy): a report only

    rows = [r for r in result.of("random") if math.isfinite(_rob(r))]
    if len(rows) < 5:
        rows = [r for r in result.rows if math.isfinite(_rob(r))]
    out = []
    for key in result.spec.keys:
        vals = [r[key] for r in rows]
        if len(rows) < 3 or not _numeric(vals) or len(set(vals)) < 2 or len({_rob(r) for r in rows}) < 2:
            continue
        rho = scipy.stats.spearmanr(vals, [_rob(r) for r in rows]).statistic
        if math.isfinite(rho):
            out.append((key, abs(float(rho))))
    return sorted(out, key=lambda kv: -kv[1])


def _progress_figure(result: Search):
    fig, ax = subplots(figsize=(6.4, 3.6))
    for method, colour in (("corners", "C2"), ("optimizer", "C0"), ("random", "C1")):
        rows = result.of(method)
        if not rows:
            continue
        y = np.array([_rob(r) for r in rows])
        # the optimiser's evaluations counted after the corner stage's: the search as flown
        n = np.arange(1, len(y) + 1) + (len(result.of("corners")) if method == "optimizer" else 0)
        ax.plot(n, y, ".", c=colour, ms=4, alpha=0.6)
        best = np.fmin.accumulate(np.where(np.isfinite(y), y, np.inf))
        ax.step(n, best, where="post", c=colour, label=f"{method}: lowest so far")
    ax.axhline(0.0, c="k", lw=0.8)
    ax.set_xlabel("evaluations (campaigns)")
    ax.set_ylabel("robustness")
    ax.set_title(f"{result.spec.name}: robustness against evaluations (< 0: a violation)", fontsize=10)
    grid(ax)
    ax.legend(fontsize=7)
    return fig


def _boundary_figure(result: Search, keys: list[str]):
    rows = [r for r in result.rows if math.isfinite(_rob(r))]
    y = np.array([_rob(r) for r in rows])
    fig, ax = subplots(figsize=(6.4, 4.2))
    if len(keys) == 1:
        x = np.array([r[keys[0]] for r in rows], dtype=float)
        ax.scatter(x[y >= 0], y[y >= 0], s=14, label="holds")
        ax.scatter(x[y < 0], y[y < 0], s=22, marker="x", c="C3", label="violated")
        ax.axhline(0.0, c="k", lw=0.8)
        ax.set_xlabel(keys[0])
        ax.set_ylabel("robustness")
    else:
        x1 = np.array([r[keys[0]] for r in rows], dtype=float)
        x2 = np.array([r[keys[1]] for r in rows], dtype=float)
        lim = max(float(np.nanmax(np.abs(y))), 1e-12)
        sc = ax.scatter(x1, x2, c=y, cmap="RdBu", vmin=-lim, vmax=lim, s=18, edgecolors="k", linewidths=0.3)
        fig.colorbar(sc, ax=ax, label="robustness")
        if (y < 0).any() and (y >= 0).any() and len(set(zip(x1, x2))) >= 4:
            try:
                ax.tricontour(x1, x2, y, levels=[0.0], colors="k", linewidths=1.2)
            except (ValueError, RuntimeError):  # collinear points: no triangulation
                pass
        ax.set_xlabel(keys[0])
        ax.set_ylabel(keys[1])
    ax.set_title(
        f"{result.spec.name}: the failure boundary (robustness 0) over the most influential keys", fontsize=9
    )
    grid(ax)
    return fig


def _figures(result: Search, top: list[str]) -> list[Figure]:
    figs = [
        Figure(
            "falsify_progress.png",
            "Robustness against evaluations, for the optimiser and for random "
            "sampling (dots: each campaign; line: the lowest so far; below 0: a violation)",
            lambda: _progress_figure(result),
        )
    ]
    if top:
        figs.append(
            Figure(
                "falsify_boundary.png",
                "The evaluations over the most influential key(s) "
                f"({', '.join(top)}): robustness, and its 0 contour (the failure boundary)",
                lambda: _boundary_figure(result, top),
            )
        )
    return figs


def falsify_figures(result: Search) -> list[Figure]:
    """The report's figures: robustness against evaluations, and the failure boundary over the
    most influential keys (when one has an influence)."""
    return _figures(result, [k for k, _ in influence(result)[:2]])


def _worst_lines(result: Search, folder: str, worst_run: dict | None) -> list[str]:
    w = result.worst
    if w is None:
        return [
            "No evaluation has a robustness (every case failed to run or no requirement had a value).",
            "",
        ]
    rob = _rob(w)
    found = rob < 0
    req = next((o for o in (worst_run or {}).get("requirements", []) if o["name"] == w["violated"]), None)
    where = ""
    if req is not None and req.get("trial") is not None:
        where = f", decided in trial {req['trial']}" + (
            f" at t = {fmt(req['time_s'], 4)} s" if req.get("time_s") is not None else ""
        )
    lines = [
        (
            "**A violation was found.**"
            if found
            else f"**No violation was found in {len(result.rows)} campaigns** (the tool cannot tell whether "
            "one exists: undetermined); the lowest robustness is reported below with the search's evidence."
        ),
        "",
        f"The worst case is evaluation `{w['eval']}` ({w['method']}): robustness **{fmt(rob, 6)}**"
        + (f", requirement `{w['violated']}` fails{where}" if found else f"{where}")
        + ".",
        "",
        markdown_table(["key", "value"], [[k, w[k]] for k in result.spec.keys]),
        "",
        f"Reproduce it: `ailc run {folder}/{WORST}` (its summary.json and report.md state the same "
        "robustness).",
        "",
    ]
    if worst_run is not None:
        again = worst_run.get("robustness")
        same = again is not None and abs(again - rob) <= 1e-12
        lines += [
            f"Flown again into `{folder}/worst/` (a full run folder): robustness {fmt(again, 6)}, "
            + ("the same to 1e-12." if same else "**not the same** (the case is not reproducible)."),
            "",
        ]
        if worst_run.get("requirements"):
            lines += [
                markdown_table(
                    ["requirement", "robustness", "holds", "trial", "t (s)"],
                    [
                        [o["name"], o["robustness"], fmt(o["holds"]), fmt(o["trial"]), fmt(o["time_s"], 4)]
                        for o in worst_run["requirements"]
                    ],
                ),
                "",
            ]
    return lines


def corners_line(result: Search) -> str | None:
    """The corner stage in one line ("corners: 16 flown, 1 violates"); None when it was not flown."""
    rows = result.of("corners")
    if not rows:
        return None
    bad = sum(1 for r in rows if _rob(r) < 0)
    return f"corners: {len(rows)} flown, {bad} violate{'s' if bad == 1 else ''}"


def _corner_lines(result: Search) -> list[str]:
    """The corner stage apart from the search proper: what each found first."""
    line = corners_line(result)
    if line is None:
        return []
    s = summary(result)
    n = s["corners"]["evaluations"]
    c = s["corners"]["first_violation"]
    o = s.get("optimizer", {}).get("first_violation")
    return [
        f"**{line}** (a stage of its own, flown before the optimiser and counted in the budget; "
        "not the optimiser's success)."
        + (f" The first violating corner is evaluation {c} of the search." if c is not None else ""),
        "",
        (
            f"The search proper (the optimiser) found its first violation at its evaluation {o} "
            f"(evaluation {o + n} of the search, counting the {n} corners)."
            if o is not None
            else "The search proper (the optimiser) found no violation."
        ),
        "",
    ]


def _comparison_lines(result: Search) -> list[str]:
    s = summary(result)
    rows = []
    for m in ("corners", "optimizer", "random"):
        if m in s:
            v = s[m]
            rows.append(
                [
                    m,
                    v["evaluations"],
                    fmt(v["first_violation"]),
                    v["violations"],
                    fmt(v["lowest_robustness"], 6),
                ]
            )
    lines = [
        "## Optimiser against random sampling",
        "",
        *_corner_lines(result),
        markdown_table(
            ["method", "evaluations", "first violation at", "violations", "lowest robustness"], rows
        ),
        "",
    ]
    if "random" in s:
        a, b = s["optimizer"]["first_violation"], s["random"]["first_violation"]
        if a is not None and b is not None:
            lines += [
                f"The optimiser reached a violation in {a} evaluations, random sampling in {b} "
                f"({fmt(a / b, 3)} of random's).",
                "",
            ]
        elif a is not None:
            lines += [
                f"The optimiser reached a violation in {a} evaluations; random sampling found none in "
                f"{s['random']['evaluations']}.",
                "",
            ]
        elif b is not None:
            lines += [
                f"Random sampling reached a violation in {b} evaluations; the optimiser found none.",
                "",
            ]
    else:
        lines += [
            "(No random-sampling comparison: run with `--compare random` to spend the same budget on "
            "uniform random samples too.)",
            "",
        ]
    return lines


def write_falsify_figures(result: Search, out: Path) -> dict[str, str]:
    """Draw the report's figures (:func:`falsify_figures`) into ``out``: {file name: caption}."""
    return write_figures(out, falsify_figures(result))


def write_falsify_report(
    result: Search, out: Path, folder: str, worst_run: dict | None, figures: dict[str, str] | None = None
) -> dict:
    """Write falsify.md and its figures into ``out`` (``figures``: drawn already, by
    :func:`write_falsify_figures`); ``worst_run``: the worst case's run folder's requirements (its
    summary.json's), when it was flown again. Returns the summary."""
    spec = result.spec
    infl = influence(result)
    if figures is None:
        figures = write_falsify_figures(result, out)
    lines = [
        f"# Falsification: {spec.name}",
        "",
        spec.description.strip(),
        "",
        f"- base scenario: `{display(Path(spec.base.source).resolve())}` ({spec.base.plant_type} plant, "
        f"{spec.base.trials} trials of {spec.base.T:g} s each)",
        f"- falsification file: `{spec.source}`",
        f"- optimiser: {spec.optimizer.text()}; budget {spec.budget} campaigns; stopped: {result.stop}",
        *([f"- {corners_line(result)}"] if result.of("corners") else []),
        "- comparison: "
        + ("uniform random sampling, the same budget" if spec.compare == "random" else "none"),
        "",
        "## The uncertainty box",
        "",
        markdown_table(["key", "range"], [[b.key, b.text()] for b in spec.boxes]),
        "",
        "## Requirements",
        "",
        "A case violates them when its robustness (the smallest of the "
        "requirements', each divided by its scale) is below 0.",
        "",
    ]
    lines += [
        f"- `{r.name}`: {r.text()}" + (f" (scale {r.scale:g})" if r.scale != 1 else "")
        for r in spec.base.requirements
    ]
    lines += ["", "## The worst case", ""] + _worst_lines(result, folder, worst_run)
    lines += _comparison_lines(result)
    lines += [
        "## Which key matters",
        "",
        "|Spearman's rank correlation| between each key and the robustness "
        f"({'random sampling' if len(result.of('random')) >= 5 else 'every evaluation'}):",
        "",
        markdown_table(["key", "influence"], [[k, v] for k, v in infl]) if infl else "(none numeric)",
        "",
        "## Figures",
        "",
    ]
    for name in figures:
        lines += figure_lines(name, figures)
    low = sorted(result.rows, key=lambda r: (_rob(r) if math.isfinite(_rob(r)) else math.inf, r["eval"]))[:10]
    cols = ["eval", "method", *spec.keys, "robustness", "violated", "diverged"]
    lines += [
        "## The lowest robustness found",
        "",
        markdown_table(cols, [[r[c] for c in cols] for r in low]),
        "",
        f"Every evaluation in `falsify.csv` and `falsify.json`; each one's scenario in `{folder}/cases/`.",
        "",
    ]
    write_text(out / "falsify.md", "\n".join(lines))
    return summary(result)
