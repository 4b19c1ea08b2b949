"""The ``ailc baselines --sweep`` document: per controller the pass rate over the same cases
with its confidence bound, per baseline the cases the scenario's own controller wins and loses,
from ``baselines_sweep.json``'s summary and each controller's rows."""

from __future__ import annotations

import math

import numpy as np

from ailc.core.units import fmt
from ailc.reports.figures import DEG, Figure, grid, legend, subplots, write_figures
from ailc.reports.markdown import figure_lines, made_with, markdown_table

__all__ = ["render_baseline_sweep", "baseline_sweep_figures", "write_baseline_sweep_figures"]

#: the figure's file name
FIGURE = "bls_last_rms.png"

#: at most this many lost cases listed per baseline
MOST = 20


def _pct(x) -> str:
    return "-" if x is None or not math.isfinite(x) else f"{100 * x:.3g}%"


def _median_last(rows: list[dict]) -> str:
    v = [
        r["rms_last"]
        for r in rows
        if not r["diverged"]
        and not r["error"]
        and isinstance(r["rms_last"], (int, float))
        and math.isfinite(r["rms_last"])
    ]
    return fmt(float(np.median(v)), 3) if v else "-"


def _learns(rows: list[dict]) -> bool:
    """Whether a controller lowered its rms z1 below trial 1's by more than 1e-9 in some case."""
    return any(isinstance(r["rms_ratio"], (int, float)) and r["rms_ratio"] < 1.0 - 1e-9 for r in rows)


def _last(row: dict) -> float:
    """A row's last rms z1 (rad), NaN for a campaign that diverged or raised."""
    v = row["rms_last"]
    ok = not row["error"] and not row["diverged"] and isinstance(v, (int, float)) and math.isfinite(v)
    return float(v) if ok else math.nan


def _versus(s: dict, rows: dict[str, list[dict]]):
    """Each case's last rms z1: the own controller's against each baseline's (deg, log-log); below the
    diagonal the own controller wins; a diverged campaign at the edge of its axis."""
    own = s["own"]
    fig, ax = subplots(figsize=(6.4, 5.0))
    a = np.array([_last(r) for r in rows[own]]) * DEG
    every = np.concatenate([a, *[np.array([_last(r) for r in rows[k]]) * DEG for k in s["comparisons"]]])
    fin = every[np.isfinite(every) & (every > 0)]
    lo, hi = (fin.min() / 2, fin.max() * 2) if fin.size else (1e-3, 1.0)
    edge = hi * 0.8
    for i, k in enumerate(s["comparisons"]):
        b = np.array([_last(r) for r in rows[k]]) * DEG
        ax.scatter(
            np.where(np.isfinite(b), b, edge),
            np.where(np.isfinite(a), a, edge),
            s=18,
            marker="os^Dv"[i % 5],
            label=k,
            alpha=0.8,
        )
    ax.plot([lo, hi], [lo, hi], "k--", lw=0.8, label=f"equal (below: {own} wins)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlim(lo, hi)
    ax.set_ylim(lo, hi)
    ax.set_xlabel("the baseline's last-trial rms z1 (deg)")
    ax.set_ylabel(f"{own}'s last-trial rms z1 (deg)")
    gone = not np.all(np.isfinite(every))
    ax.set_title(
        f"{s['sweep']['name']}: case by case" + (f" (diverged or failed: at {edge:.2g} deg)" if gone else ""),
        fontsize=10,
    )
    grid(ax)
    legend(ax, fontsize=8)
    return fig


def baseline_sweep_figures(s: dict, rows: dict[str, list[dict]]) -> list[Figure]:
    """The document's figure (when there is a baseline)."""
    if not s["comparisons"]:
        return []
    return [
        Figure(
            FIGURE,
            f"Each case's last-trial rms z1: {s['own']} against each "
            "baseline (log-log; below the diagonal it wins)",
            lambda: _versus(s, rows),
        )
    ]


def write_baseline_sweep_figures(out, s: dict, rows: dict[str, list[dict]]) -> dict[str, str]:
    """The document's figure (when there is a baseline), written into ``out``: {file: caption}."""
    return write_figures(out, baseline_sweep_figures(s, rows))


def _value(v) -> str:
    return fmt(v, 4) if isinstance(v, float) else str(v)


def _why(row: dict) -> str:
    if row["error"]:
        return "raised: " + str(row["error"])[:80]
    if row["diverged"]:
        return f"diverged in trial {row['trials_run']}"
    return fmt(row["rms_last"], 3)


def render_baseline_sweep(s: dict, rows: dict[str, list[dict]], folder: str) -> str:
    """baselines_sweep.md from the summary ``s`` and each controller's rows (``rows``, keyed by
    controller, in case order); ``folder`` names the folder in the re-run commands."""
    lines = _head_lines(s) + _pass_lines(s, rows) + _win_lines(s, rows, folder)
    lines += [
        "Every case of every controller in `baselines_sweep.csv`; every number in `baselines_sweep.json`.",
        "",
    ]
    return "\n".join(lines + made_with(s.get("provenance")))


def _head_lines(s: dict) -> list[str]:
    """What was flown: the scenario, the sweep, what it varied, how each controller flies."""
    own, kinds, sw, sc = s["own"], s["controllers"], s["sweep"], s["scenario"]
    n = sw["cases"]
    lines = [
        f"# Baselines over a sweep: {sw['name']}",
        "",
        sw["description"],
        "",
        f"- scenario: `{sc['source']}` ({sc['plant']} plant, {sc['trials']} trials of {sc['T']:g} s "
        "each), "
        f"its controller `{own}` against {', '.join(f'`{k}`' for k in kinds[1:]) or 'no baseline'}",
        f"- sweep file: `{sw['source']}`"
        + ("" if sw["base"] == sc["source"] else f" (its base `{sw['base']}` replaced by the scenario)"),
        f"- cases: {n} per controller, the same for each (common random numbers: every case's values "
        f"and seeds are the same for every controller), {n * len(kinds)} campaigns in all",
        f"- engine: {s['engine']}",
        "",
        "## What was varied",
        "",
    ]
    lines += [f"- grid `{k}`: {', '.join(map(str, v))}" for k, v in sw["grid"].items()]
    mc = sw["monte_carlo"]
    if mc["keys"]:
        lines.append(
            f"- Monte Carlo, {mc['samples']} samples, seed {mc['seed']}"
            + (" at every grid point" if sw["grid"] else "")
            + ":"
        )
        lines += [f"  - `{k}`: {d}" for k, d in mc["keys"].items()]
    r = s["rules"]
    return lines + [
        "",
        "## How each controller flies",
        "",
        f"- designs: {r['design']}; each controller's section is in `baselines_sweep.json` (designs).",
        f"- sweep keys under `controller.`: {r['controller_keys']}.",
        "",
    ]


def _pass_lines(s: dict, rows: dict[str, list[dict]]) -> list[str]:
    """The pass rate of each controller with its bound, and what a ratio pass means for a fixed law."""
    kinds, sw, per = s["controllers"], s["sweep"], s["controllers_summary"]
    lines = [
        "## Pass rate",
        "",
        f"A case passes when: {sw['pass']}.",
        "",
        markdown_table(
            [
                "controller",
                "passed",
                "pass rate",
                ">= at 95% confidence",
                "diverged",
                "errors",
                "median last rms z1 (rad)",
            ],
            [
                [
                    k,
                    f"{per[k]['passed']} of {per[k]['cases']}",
                    _pct(per[k]["pass_rate"]),
                    _pct(per[k]["pass_rate_lower_95"]),
                    per[k]["diverged"],
                    per[k]["errors"],
                    _median_last(rows[k]),
                ]
                for k in kinds
            ],
        ),
        "",
        "The bound is the exact one-sided Clopper-Pearson lower bound of each controller's pass rate"
        + (
            "; it treats the cases as independent draws, which a grid's are not: read it as a "
            "statement about these cases."
            if sw["grid"]
            else "; the cases are independent draws from the distributions above."
        ),
        "",
    ]
    flat = ", ".join(f"`{k}`" for k in kinds if not _learns(rows[k]))
    if flat and sw["pass_is_ratio"]:
        lines += [
            "A pass asked as a ratio to trial 1 (the learning bar, `rms_ratio`, `max_ratio`) judges "
            f"learning: for {flat} the error fell below trial 1's in no case "
            "(a fixed-gain law flies every trial alike), so it cannot pass however small that error; "
            "the wins and losses below compare the error itself.",
            "",
        ]
    return lines


def _win_lines(s: dict, rows: dict[str, list[dict]], folder: str) -> list[str]:
    """Per baseline the own controller's wins, losses and ties, the figure, the cases lost."""
    own, kinds, comp = s["own"], s["controllers"], s["comparisons"]
    if not comp:
        return []
    lines = [
        "## Wins and losses",
        "",
        f"Case by case: {s['rules']['win']}.",
        "",
        *figure_lines(FIGURE, s.get("figures", {})),
        markdown_table(
            ["baseline", f"{own} wins", f"{own} loses", "ties", "cases lost"],
            [
                [
                    k,
                    len(c["wins"]),
                    len(c["losses"]),
                    len(c["ties"]),
                    ", ".join(c["losses"][:MOST]) + (" ..." if len(c["losses"]) > MOST else "") or "none",
                ]
                for k, c in comp.items()
            ],
        ),
        "",
    ]
    lost = [(k, cid) for k, c in comp.items() for cid in c["losses"][:MOST]]
    if not lost:
        return lines
    index = {k: {row["case"]: row for row in rows[k]} for k in kinds}
    keys = s["keys"]
    return lines + [
        "### The cases lost",
        "",
        "Each re-runs alone: `ailc run " + folder + "/cases/<flown "
        "case>.yaml` (the flown case of each controller is in `baselines_sweep.csv`).",
        "",
        markdown_table(
            ["baseline", "case", *keys, f"{own} last rms z1 (rad)", "baseline's (rad)"],
            [
                [
                    k,
                    cid,
                    *(_value(index[own][cid][key]) for key in keys),
                    _why(index[own][cid]),
                    _why(index[k][cid]),
                ]
                for k, cid in lost
            ],
        ),
        "",
    ]
