"""The diff document (``ailc diff``): both folders' provenance, the learning curves overlaid (run
folders) or the learning ratio of each case against each (sweep folders), the numbers, and the
verdicts that changed; diff.json holds every number."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ailc.core.fileio import write_json, write_text
from ailc.core.version import provenance
from ailc.flying.results import CampaignResult
from ailc.reports.figures import DEG, Figure, grid, integer_trials, legend, subplots, write_figures
from ailc.reports.markdown import figure_lines, made_with, markdown_table

__all__ = ["write_diff", "render_diff", "diff_figures"]

_PROVENANCE_KEYS = ("ailc", "jsbsim", "numba", "numpy", "python", "date")


def _learning(summary: dict, results: dict[str, CampaignResult]):
    fig, axes = subplots(2, 1, figsize=(6.4, 5.6), sharex=True)
    for side, style in (("a", "-"), ("b", "--")):
        r = results[side]
        k = r.column("trial")
        for ax, col, label in zip(axes, ("max_abs_z1", "rms_z1"), ("max|z1,k| (deg)", "rms z1,k (deg)")):
            ax.plot(
                k,
                DEG * np.abs(r.column(col)),
                style,
                marker="." if len(k) < 60 else None,
                label=f"{side.upper()}: {summary['names'][side]}",
            )
            ax.set_ylabel(label)
    for ax in axes:
        values = np.concatenate(
            [np.abs(results[s].column(c)) for s in "ab" for c in ("max_abs_z1", "rms_z1")]
        )
        if np.all(np.isfinite(values)) and np.all(values > 0):
            ax.set_yscale("log")
        legend(ax, fontsize=7)
    axes[1].set_xlabel("trial k")
    integer_trials(axes[1])
    grid(axes)
    axes[0].set_title("learning curves, A solid and B dashed", fontsize=10)
    return fig


def _finite(v) -> bool:
    return isinstance(v, (int, float)) and math.isfinite(v) and v > 0


def _ratios(summary: dict):
    fig, ax = subplots(figsize=(6.4, 4.4))
    pts = [
        (r["ratio_a"], r["ratio_b"])
        for r in summary["per_case"]
        if _finite(r["ratio_a"]) and _finite(r["ratio_b"])
    ]
    if pts:
        x, y = np.array(pts).T
        ax.scatter(x, y, s=16, label="a case flown to the end in both")
        lo, hi = min(x.min(), y.min()) / 1.5, max(x.max(), y.max()) * 1.5
        ax.plot([lo, hi], [lo, hi], "k:", lw=1, label="the same in both")
        ax.set_xscale("log")
        ax.set_yscale("log")
    ax.set_xlabel("A: last rms z1 / trial 1's")
    ax.set_ylabel("B: last rms z1 / trial 1's")
    ax.set_title("the learning ratio of each case, A against B", fontsize=10)
    grid(ax)
    legend(ax, fontsize=7)
    return fig


def diff_figures(summary: dict, results: dict[str, CampaignResult]) -> list[Figure]:
    """The document's figures."""
    if summary["kind"] == "run":
        return [
            Figure(
                "diff_learning.png",
                "Learning curves of A (solid) and B (dashed): max|z1,k| and rms z1,k against trial k",
                lambda: _learning(summary, results),
            )
        ]
    return [
        Figure(
            "diff_ratios.png",
            "The learning ratio (last rms z1 / trial 1's) of every case both "
            "sweeps flew to the end, A against B; on the dotted line they agree",
            lambda: _ratios(summary),
        )
    ]


def _versions(summary: dict) -> list[str]:
    pa, pb = summary["provenance"]["a"] or {}, summary["provenance"]["b"] or {}
    keys = [k for k in _PROVENANCE_KEYS if k in pa or k in pb]
    keys += sorted((set(pa) | set(pb)) - set(_PROVENANCE_KEYS))
    if not keys:
        return ["Neither folder records its versions (written before ailc recorded them).", ""]
    rows = [
        [
            k,
            pa.get(k, "not recorded"),
            pb.get(k, "not recorded"),
            "same" if pa.get(k) == pb.get(k) else "**differs**",
        ]
        for k in keys
    ]
    return [markdown_table(["", "A", "B", ""], rows), ""]


def _run_lines(s: dict) -> list[str]:
    n = s["common_trials"]
    lines = [
        "## The numbers",
        "",
        f"Trials flown: A {s['trials']['a']} ({s['status']['a']}), B {s['trials']['b']} "
        f"({s['status']['b']}); of the {n} both flew, **{s['identical_rows']} rows of trials.csv are "
        "identical** in every column.",
        "",
    ]
    rows = [
        [
            c["column"],
            c["first_a"],
            c["first_b"],
            c["last_a"],
            c["last_b"],
            c["largest_relative"],
            c["at_trial"],
        ]
        for c in s["columns"]
    ]
    lines += [
        markdown_table(
            [
                "column",
                "A trial 1",
                "B trial 1",
                f"A trial {n}",
                f"B trial {n}",
                "largest |B - A| / max(|A|, |B|)",
                "at trial",
            ],
            rows,
        ),
        "",
    ]
    return lines


#: the most cases the sweep diff's table shows (those whose ratios differ most)
SHOWN_CASES = 20


def _sweep_lines(s: dict) -> list[str]:
    def apart(r):
        a, b = r["ratio_a"], r["ratio_b"]
        return abs(math.log(b / a)) if _finite(a) and _finite(b) else math.inf if a != b else 0.0

    shown = sorted(
        sorted(s["per_case"], key=lambda r: (-apart(r), r["case"]))[:SHOWN_CASES], key=lambda r: r["case"]
    )
    rows = [[r["case"], r["ratio_a"], r["ratio_b"], r["pass_a"], r["pass_b"]] for r in shown]
    return [
        "## The numbers",
        "",
        f"Cases: A {s['cases']['a']}, B {s['cases']['b']}; of the {s['common_cases']} both hold, "
        f"**{s['identical_rows']} rows are identical**; passed: A {s['passed']['a']}, "
        f"B {s['passed']['b']}. The learning ratio (last rms z1 / trial 1's) of the "
        f"{len(shown)} cases that differ most:",
        "",
        markdown_table(["case", "A ratio", "B ratio", "A pass", "B pass"], rows),
        "",
    ]


def _changed(s: dict) -> list[str]:
    changed = s["verdicts_changed"]
    lines = ["## Verdicts that changed", ""]
    if not changed:
        return lines + ["None: every verdict is the same in both.", ""]
    if s["kind"] == "run":
        rows = [[v["key"], v["a"], v["b"], v["text_b"]] for v in changed]
        return lines + [markdown_table(["verdict", "A", "B", "B says"], rows), ""]
    rows = [
        [v[k] for k in ("case", "pass_a", "pass_b", "diverged_a", "diverged_b", "ratio_a", "ratio_b")]
        for v in changed
    ]
    return lines + [
        markdown_table(["case", "A pass", "B pass", "A diverged", "B diverged", "A ratio", "B ratio"], rows),
        "",
    ]


def render_diff(s: dict, figures: dict[str, str]) -> str:
    """The Markdown text of diff.md from the summary (diff.json's content)."""
    lines = [
        f"# Diff: {s['names']['a']} and {s['names']['b']}",
        "",
        f"- A: `{s['a']}`",
        f"- B: `{s['b']}`",
        "",
        "## Made with",
        "",
        *_versions(s),
    ]
    lines += _run_lines(s) if s["kind"] == "run" else _sweep_lines(s)
    lines += _changed(s) + ["## Figures", ""]
    for name in figures:
        lines += figure_lines(name, figures)
    return "\n".join(lines + made_with(s.get("made")))


def write_diff(out: Path, summary: dict, results: dict[str, CampaignResult]) -> dict:
    """Write diff.md, diff.json and the figure into ``out``; return the summary (with ``made``, the
    provenance, added unless it holds one)."""
    summary = summary if "made" in summary else {**summary, "made": provenance()}
    figures = write_figures(out, diff_figures(summary, results))
    write_json(Path(out) / "diff.json", summary)
    write_text(Path(out) / "diff.md", render_diff(summary, figures))
    return summary
