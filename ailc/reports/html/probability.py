"""The probability folder's page (probability.json, probability.csv, cases/): the statement in
words and the estimate's numbers (p_f, its c.o.v. and upper bound, the 95% interval, the campaigns,
the violations, the method), the inputs, subset simulation's levels (each level's threshold and
conditional probability, and the estimate so far, on a log scale) or FORM's reliability index
and design point, the most probable failure point flown with a link to ``cases/worst.yaml``, each
input's importance, the samples of each stage (subset level, FORM, importance sampling) over the
two most important inputs coloured by stage, the failing ones marked and a hover naming the case,
and the failing cases in a sortable table.

Its numbers are probability.md's (the same files: tests/reports/test_html.py parses both); the two
most important inputs are the report's (probability.json's ``importance``, largest share first,
ties in the keys' order: probability.csv's columns)."""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path

from ailc.core.errors import AILCError
from ailc.core.fileio import MAX_RESULT_BYTES, read_capped
from ailc.core.units import fmt
from ailc.reports.html.folder import figures_section, links_section, pngs, read_json
from ailc.reports.html.page import PALETTE, Link, Page, Plot, Section, Table, Text, axis

__all__ = ["probability_view", "read_campaigns", "top_inputs", "ESTIMATE_HEADER", "LEVEL_HEADER"]

#: the estimate table's columns
ESTIMATE_HEADER = (
    "p_f",
    "c.o.v.",
    "c.o.v. upper",
    "95% low",
    "95% high",
    "campaigns",
    "failures",
    "method",
)
#: the levels table's columns (probability.md's)
LEVEL_HEADER = ("level", "threshold", "P(level | previous)", "gamma", "P so far", "c.o.v. so far")
#: the most failing cases the table lists (probability.csv holds every campaign)
MOST_ROWS = 1000
#: probability.csv's columns that are not inputs
_NOT_INPUTS = ("eval", "stage", "robustness", "violated", "error")


def _num(v) -> float | None:
    """A finite number, else None (a figure's gap, a table's "-")."""
    if isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v):
        return float(v)
    return None


def _shown(v) -> float | None:
    """A value for a figure: 6 significant digits (the page's display only)."""
    v = _num(v)
    return None if v is None else float(f"{v:.6g}")


def _float(text: str) -> float | None:
    try:
        return _num(float(text)) if text != "" else None
    except ValueError:
        return None


def read_campaigns(folder: Path) -> tuple[list[str], list[dict]]:
    """probability.csv: (the input keys, in the file's order; every campaign as a mapping, the
    inputs and robustness as floats, None where empty); ([], []) without the file."""
    path = folder / "probability.csv"
    if not path.is_file():
        return [], []
    try:
        text = read_capped(path, "probability table", MAX_RESULT_BYTES).decode("utf-8")
        reader = csv.DictReader(io.StringIO(text, newline=""))
        columns = list(reader.fieldnames or [])
        keys = [c for c in columns if c not in _NOT_INPUTS]
        rows = []
        for rec in reader:
            row: dict = dict(rec)
            for c in (*keys, "robustness"):
                row[c] = _float(rec.get(c) or "")
            rows.append(row)
    except (csv.Error, UnicodeDecodeError) as err:
        raise AILCError(f"{path}: not a CSV file the report can read ({err})") from None
    return keys, rows


def _fails(row: dict) -> bool:
    """A campaign violates: robustness < 0, or none (it failed to run: counted as a violation)."""
    r = row.get("robustness")
    return r is None or r < 0


def top_inputs(keys: list[str], importance: dict) -> list[str]:
    """The two most important inputs (largest share first, ties in ``keys``' order; then the others
    in order)."""
    ranked = sorted((k for k in keys if k in importance), key=lambda k: -float(importance[k]))
    return (ranked + [k for k in keys if k not in ranked])[:2]


def _estimate_section(pj: dict) -> Section:
    lo, hi = (list(pj.get("ci95") or []) + [None, None])[:2]
    row = (
        pj.get("p_f"),
        pj.get("cov"),
        pj.get("cov_upper"),
        lo,
        hi,
        pj.get("campaigns"),
        pj.get("failures"),
        pj.get("method"),
    )
    inputs = tuple((k, v) for k, v in (pj.get("inputs") or {}).items())
    corr = pj.get("correlation")
    return Section(
        "The estimate",
        (
            Text(f"{pj.get('statement', '?')}.", strong=True),
            Table(ESTIMATE_HEADER, (row,), caption="probability.json's estimate", id="estimate"),
            Table(("key", "distribution"), inputs, caption="the inputs", id="inputs"),
            Text(
                "Independent."
                if corr is None
                else "Correlated by a Gaussian copula of the normal scores' correlation "
                + "; ".join("[" + ", ".join(f"{v:g}" for v in r) + "]" for r in corr)
                + "."
            ),
        ),
    )


def _levels_plot(levels: list[dict], png: str) -> Plot:
    n = [f"level {i + 1}" for i in range(len(levels))]
    thr = [_num(lv.get("threshold")) for lv in levels]
    data = [
        {
            "type": "bar",
            "name": "P(level | previous)",
            "x": n,
            "y": [_num(lv.get("probability")) for lv in levels],
            "customdata": thr,
            "marker": {"color": PALETTE[0]},
            "hovertemplate": "%{x}: robustness below %{customdata:.4g}<br>P(level | previous) %{y:.3g}"
            "<extra></extra>",
        },
        {
            "type": "scatter",
            "mode": "lines+markers",
            "name": "P so far",
            "x": n,
            "y": [_num(lv.get("p_f")) for lv in levels],
            "customdata": [_num(lv.get("cov")) for lv in levels],
            "marker": {"color": PALETTE[3], "symbol": "diamond", "size": 9},
            "line": {"color": PALETTE[3]},
            "hovertemplate": "%{x}: P so far %{y:.3g} (c.o.v. %{customdata:.3g})<extra></extra>",
        },
        {
            "type": "scatter",
            "mode": "lines+markers",
            "name": "threshold (right axis)",
            "x": n,
            "y": thr,
            "yaxis": "y2",
            "marker": {"color": PALETTE[2], "symbol": "square", "size": 8},
            "line": {"color": PALETTE[2], "dash": "dot"},
            "hovertemplate": "%{x}: robustness below %{y:.4g}<extra></extra>",
        },
    ]
    layout = {
        "xaxis": axis("subset level"),
        "yaxis": axis("probability (log scale)", log=True),
        "yaxis2": axis(
            "threshold on the robustness (the last: 0)",
            overlaying="y",
            side="right",
            tickmode="auto",
            showgrid=False,
        ),
        "legend": {"x": 1.08},
        "showlegend": True,
    }
    return Plot("probability-levels", "Subset simulation: each level's probability", data, layout, png)


def _levels_section(pj: dict, png: str) -> Section | None:
    levels = pj.get("levels") or []
    if not levels:
        return None
    rows = tuple(
        (i + 1, lv.get("threshold"), lv.get("probability"), lv.get("gamma"), lv.get("p_f"), lv.get("cov"))
        for i, lv in enumerate(levels)
    )
    return Section(
        "The levels",
        (
            Text(
                "Each level keeps the campaigns of robustness below its threshold (the last: 0); gamma is "
                "the correlation factor of its Markov chains (Au & Beck 2001), counted in the c.o.v."
            ),
            _levels_plot(levels, png),
            Table(LEVEL_HEADER, rows, caption="probability.json's levels", id="levels"),
        ),
    )


def _form_section(pj: dict, keys: list[str]) -> Section | None:
    point = pj.get("design_point")
    if not point:
        return None
    u = list(pj.get("design_point_u") or [])
    rows = tuple((k, point.get(k), u[i] if i < len(u) else None) for i, k in enumerate(keys))
    return Section(
        "FORM's design point",
        (
            Text(
                f"Reliability index beta = {fmt(pj.get('beta'), 4)} (FORM alone: P = Phi(-beta) = "
                f"{fmt(pj.get('form_p_f'), 2)}); the importance sampling is centred there (a unit normal in "
                "standard space)."
            ),
            Table(
                ("key", "design point", "standard space"), rows, caption="FORM's design point", id="design"
            ),
        ),
    )


def _worst_section(folder: Path, pj: dict, keys: list[str]) -> Section:
    w = pj.get("worst")
    if not w:
        return Section("The most probable failure point", (Text("No campaign violates a requirement."),))
    violated = f", requirement {w['violated']} fails" if w.get("violated") else ""
    blocks: list = [
        Text(
            f"The most probable failure point flown (the violating campaign of the highest input "
            f"density) is {w.get('eval')}: robustness {fmt(w.get('robustness'), 6)}{violated}."
        ),
        Table(("key", "value"), tuple((k, w.get(k)) for k in keys), caption="its inputs", id="worst"),
    ]
    if (folder / "cases" / "worst.yaml").is_file():
        blocks.append(
            Link(
                "cases/worst.yaml: its scenario (ailc run flies it to the same robustness)",
                "cases/worst.yaml",
            )
        )
    importance = pj.get("importance") or {}
    if importance:
        ranked = sorted(keys, key=lambda k: -float(importance.get(k, 0.0)))
        blocks.append(
            Table(
                ("key", "share"),
                tuple((k, importance.get(k)) for k in ranked if k in importance),
                caption="each input's share of the squared distance of the most probable failure point "
                "from the mean in standard normal space (FORM's importance factors alpha^2)",
                id="importance",
            )
        )
    return Section("The most probable failure point", tuple(blocks))


def _samples_plot(rows: list[dict], stages: list[str], top: list[str], pj: dict, png: str) -> Plot:
    """Every campaign over the two most important inputs (one input: against its robustness), one
    colour per stage, the failing ones as crosses; FORM's design point and the worst case flown."""
    x0, y0 = top[0], top[1] if len(top) > 1 else "robustness"
    data: list[dict] = []
    for n, stage in enumerate(stages):
        colour = PALETTE[n % len(PALETTE)]
        for fails in (False, True):
            rs = [r for r in rows if r.get("stage", "") == stage and _fails(r) == fails]
            if not rs:
                continue
            data.append(
                {
                    "type": "scatter",
                    "mode": "markers",
                    "name": f"{stage or 'campaigns'}: {'violates' if fails else 'holds'} ({len(rs)})",
                    "legendgroup": stage,
                    "x": [_shown(r.get(x0)) for r in rs],
                    "y": [_shown(r.get(y0)) for r in rs],
                    "customdata": [[r.get("eval", ""), _shown(r.get("robustness"))] for r in rs],
                    "marker": {
                        "color": colour,
                        "symbol": "x" if fails else "circle",
                        "size": 10 if fails else 7,
                        "opacity": 1.0 if fails else 0.6,
                    },
                    "hovertemplate": "case %{customdata[0]}<br>"
                    + x0
                    + " %{x:.4g}<br>"
                    + y0
                    + " %{y:.4g}<br>robustness %{customdata[1]:.4g}<extra>"
                    + (stage or "")
                    + "</extra>",
                }
            )
    marks = []
    design = pj.get("design_point") or {}
    if design and len(top) > 1:
        marks.append(("FORM's design point", design, "star", "#000000", 16))
    worst = pj.get("worst") or {}
    if worst and len(top) > 1:
        marks.append(
            (f"most probable failure flown ({worst.get('eval')})", worst, "diamond-open", "#000000", 12)
        )
    for name, point, symbol, colour, size in marks:
        data.append(
            {
                "type": "scatter",
                "mode": "markers",
                "name": name,
                "x": [_num(point.get(x0))],
                "y": [_num(point.get(y0))],
                "marker": {"symbol": symbol, "color": colour, "size": size},
                "hovertemplate": name + "<br>" + x0 + " %{x:.4g}<br>" + y0 + " %{y:.4g}<extra></extra>",
            }
        )
    layout = {"xaxis": axis(x0), "yaxis": axis(y0), "height": 520, "showlegend": True}
    return Plot(
        "probability-samples",
        "The campaigns of each stage over the most important inputs (x: violates a requirement)",
        data,
        layout,
        png,
        caption="Hover a point for its case; its scenario and record are cases/<case>.yaml and .json.",
    )


def _failing_table(rows: list[dict], keys: list[str]) -> Table:
    fails = sorted(
        (r for r in rows if _fails(r)), key=lambda r: (r["robustness"] is None, r["robustness"] or 0)
    )
    shown = fails[:MOST_ROWS]
    more = f" (the lowest {MOST_ROWS} of {len(fails)})" if len(fails) > MOST_ROWS else ""
    cols = ("case", "stage", *keys, "robustness", "violated", "error")
    body = tuple(
        (Link(r.get("eval", ""), f"cases/{r.get('eval', '')}.yaml"), r.get("stage"))
        + tuple(r.get(c) for c in (*keys, "robustness", "violated", "error"))
        for r in shown
    )
    return Table(
        cols,
        body,
        caption=f"the failing cases, lowest robustness first{more}; click a column to sort; a case links "
        "its scenario",
        sortable=True,
        id="failing",
    )


def probability_view(folder: Path) -> Page:
    """The probability folder's page (module docstring)."""
    pj = read_json(folder / "probability.json")
    keys, rows = read_campaigns(folder)
    keys = keys or list(pj.get("inputs") or {})
    figs = set(pngs(folder))
    settings = pj.get("settings") or {}
    lines = (
        f"probability file: {pj.get('source', '?')}; base scenario: {pj.get('base', '?')} "
        f"({pj.get('trials', '?')} trials per campaign)",
        f"method {pj.get('method', '?')} (OpenTURNS), seed {pj.get('seed', '?')}, budget "
        f"{pj.get('budget', '?')} campaigns, {settings.get('batch', '?')} flown together",
    )
    sections = [_estimate_section(pj)]
    levels = _levels_section(pj, "")
    if levels is not None:
        sections.append(levels)
    form = _form_section(pj, keys)
    if form is not None:
        sections.append(form)
    sections.append(_worst_section(folder, pj, keys))
    if rows and keys:
        stages = [s.get("name", "") for s in pj.get("stages") or []]
        stages += sorted({r.get("stage", "") for r in rows} - set(stages))
        top = top_inputs(keys, pj.get("importance") or {})
        png = "probability_samples.png" if "probability_samples.png" in figs else ""
        sections.append(Section("The samples", (_samples_plot(rows, stages, top, pj, png),)))
        sections.append(Section("The failing cases", (_failing_table(rows, keys),)))
    static = figures_section(sorted(figs))
    if static is not None:
        sections.append(static)
    sections.append(links_section(folder, "probability.md"))
    return Page(f"Probability of violation: {pj.get('name', '?')}", lines, tuple(sections))
