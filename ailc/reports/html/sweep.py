"""The sweep folder's page (sweep.json, sobol.json): the pass rate, every case as a scatter over
any two of its keys and outcomes (two selectors) coloured by outcome, a hover naming the case and
a click opening its run folder's page where the sweep kept one, the learning ratio's histogram,
the Sobol' indices with their 95% intervals, and the cases, worst first, in a sortable table."""

from __future__ import annotations

import math
from pathlib import Path

from ailc.reports.html.folder import figures_section, links_section, pngs, read_json
from ailc.reports.html.page import OUTCOME_COLOURS, Link, Page, Plot, Section, Table, Text, axis

__all__ = ["sweep_view", "outcome_of", "worst_first", "METRICS"]

#: the outcomes a scatter offers beside the keys, with their axis titles
METRICS = {
    "rms_ratio": "learning ratio: last rms z1 / trial 1's",
    "max_ratio": "last max|z1| / trial 1's",
    "max_abs_u": "max|u| over the campaign (rad)",
    "rms_last": "last trial's rms z1 (rad)",
    "max_last": "last trial's max|z1| (rad)",
}
#: the most cases the table lists (sweep.csv holds every one)
MOST_ROWS = 1000


def outcome_of(row: dict) -> str:
    """A case's outcome: error (it raised), diverged, pass or fail (its pass criteria)."""
    if row.get("error"):
        return "error"
    if row.get("diverged"):
        return "diverged"
    return "pass" if row.get("pass") else "fail"


def _ratio(row: dict) -> float:
    r = row.get("rms_ratio")
    if row.get("error") or row.get("diverged") or not isinstance(r, (int, float)) or not math.isfinite(r):
        return math.inf
    return float(r)


def worst_first(rows: list[dict]) -> list[dict]:
    """The cases in sweep.md's order of its worst cases: raised first, then diverged, then by
    learning ratio, largest first (then case id): :func:`ailc.batch.sweep.worst_cases`' order
    (tests/reports/test_html.py holds the two to the same rows)."""
    return sorted(rows, key=lambda r: (not r.get("error"), not r.get("diverged"), -_ratio(r), r["case"]))


def _num(v) -> float | None:
    """A value for a figure: 6 significant digits (the page's display only), None when not a finite
    number."""
    if isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v):
        return float(f"{v:.6g}")
    return None


def _scatter(rows: list[dict], options: list[str], kept: set[str]) -> Plot:
    """Every case over two of ``options`` (keys and outcomes), one trace per outcome."""
    x0 = options[0]
    y0 = options[1] if len(options) > 1 else options[0]
    data = []
    groups: dict[str, list[int]] = {}
    for i, r in enumerate(rows):
        groups.setdefault(outcome_of(r), []).append(i)
    for outcome, (colour, symbol) in OUTCOME_COLOURS.items():
        idx = groups.get(outcome)
        if not idx:
            continue
        data.append(
            {
                "type": "scatter",
                "mode": "markers",
                "name": f"{outcome} ({len(idx)})",
                "x": [_num(rows[i].get(x0)) for i in idx],
                "y": [_num(rows[i].get(y0)) for i in idx],
                "customdata": [
                    [rows[i]["case"], "click: its run" if rows[i]["case"] in kept else ""] for i in idx
                ],
                "marker": {
                    "color": colour,
                    "symbol": symbol,
                    "size": 8,
                    "line": {"width": 0.5, "color": "#fff"},
                },
                "hovertemplate": "case %{customdata[0]}<br>x %{x:.4g}<br>y %{y:.4g}<br>%{customdata[1]}"
                f"<extra>{outcome}</extra>",
                "meta": idx,
            }
        )
    controls = (
        f'<label>x <select id="sweep-x">{_options(options, x0)}</select></label>'
        f'<label>y <select id="sweep-y">{_options(options, y0)}</select></label>'
    )
    script = (
        "var d=AILC_DATA.sweep;function col(k,idx){return idx.map(function(i){return d.columns[k][i];});}"
        "function redraw(){var xk=document.getElementById('sweep-x').value,"
        "yk=document.getElementById('sweep-y').value;"
        "Plotly.update(div,{x:div.data.map(function(t){return col(xk,t.meta);}),"
        "y:div.data.map(function(t){return col(yk,t.meta);})},"
        "{'xaxis.title.text':d.titles[xk],'yaxis.title.text':d.titles[yk]});}"
        "document.getElementById('sweep-x').addEventListener('change',redraw);"
        "document.getElementById('sweep-y').addEventListener('change',redraw);"
        "div.on('plotly_click',function(e){var c=e.points[0].customdata[0];"
        "if(d.kept.indexOf(c)>=0)window.location.href='runs/'+c+'/report.html';});"
    )
    layout = {"xaxis": axis(_title(x0)), "yaxis": axis(_title(y0)), "height": 520, "showlegend": True}
    return Plot(
        "sweep-scatter",
        "Every case over two of its keys or outcomes, by outcome",
        data,
        layout,
        controls=controls,
        script=script,
        caption="Choose the axes above; hover a point for its case; a kept case opens its run folder's page.",
    )


def _options(options: list[str], chosen: str) -> str:
    return "".join(f'<option value="{o}"{" selected" if o == chosen else ""}>{o}</option>' for o in options)


def _title(key: str) -> str:
    return METRICS.get(key, key)


def _histogram(rows: list[dict], png: str) -> Plot:
    data = []
    for outcome, (colour, _) in OUTCOME_COLOURS.items():
        v = [_num(r.get("rms_ratio")) for r in rows if outcome_of(r) == outcome]
        v = [x for x in v if x is not None]
        if v:
            data.append(
                {"type": "histogram", "name": outcome, "x": v, "marker": {"color": colour}, "nbinsx": 30}
            )
    layout = {"barmode": "stack", "xaxis": axis(METRICS["rms_ratio"]), "yaxis": axis("cases")}
    return Plot("sweep-histogram", "Histogram of the learning ratio", data, layout, png=png)


def _sobol(sobol: dict, png: str) -> list:
    """A bar chart per outcome: first-order and total indices with their 95% half-widths."""
    blocks: list = []
    for i, o in enumerate(sobol.get("outcomes", [])):
        if "keys" not in o:
            blocks.append(Text(f"{o.get('outcome', '?')}: undetermined ({o.get('undetermined', '')})."))
            continue
        keys = list(o["keys"])
        data = [
            {
                "type": "bar",
                "name": name,
                "x": keys,
                "y": [_num(o["keys"][k][part]) for k in keys],
                "error_y": {"type": "data", "array": [_num(o["keys"][k][f"{part}_conf95"]) for k in keys]},
                "marker": {"color": colour},
                "hovertemplate": f"%{{x}}<br>{name} %{{y:.3g}} +- %{{error_y.array:.2g}}<extra></extra>",
            }
            for part, name, colour in (("first", "first order", "#0072B2"), ("total", "total", "#E69F00"))
        ]
        layout = {"barmode": "group", "xaxis": axis("key"), "yaxis": axis("Sobol' index (share of variance)")}
        title = f"Sobol' indices of the {o.get('outcome', 'outcome')} (95% bootstrap intervals)"
        blocks.append(Plot(f"sweep-sobol-{i}", title, data, layout, png=png))
        blocks.append(
            Table(
                ("key", "first order", "+-", "total", "+-"),
                tuple(
                    (
                        k,
                        o["keys"][k]["first"],
                        o["keys"][k]["first_conf95"],
                        o["keys"][k]["total"],
                        o["keys"][k]["total_conf95"],
                    )
                    for k in keys
                ),
                caption=f"{o.get('outcome')}: the indices (sobol.json)",
            )
        )
    return blocks


def _cases_table(rows: list[dict], keys: list[str], kept: set[str]) -> Table:
    cols = ["case", *keys, "rms_ratio", "max_ratio", "max_abs_u", "diverged", "pass", "reason", "error"]
    shown = worst_first(rows)[:MOST_ROWS]
    more = f" (the worst {MOST_ROWS} of {len(rows)})" if len(rows) > MOST_ROWS else ""
    body = tuple(
        tuple(
            Link(r["case"], f"runs/{r['case']}/report.html")
            if c == "case" and r["case"] in kept
            else r.get(c)
            for c in cols
        )
        for r in shown
    )
    return Table(
        tuple(cols),
        body,
        caption=f"the cases, worst first{more}; click a column to sort; a linked case's run was kept",
        sortable=True,
        id="worst",
    )


def sweep_view(folder: Path) -> Page:
    """The sweep folder's page (module docstring)."""
    sj = read_json(folder / "sweep.json")
    rows: list[dict] = sj.get("rows", [])
    varied = {*sj.get("grid", {}), *sj.get("monte_carlo", {}).get("keys", {})}
    keys = [c for c in sj.get("columns", []) if c in varied]  # (in sweep.csv's order: sweep.md's)
    options = keys + [m for m in METRICS if m in sj.get("columns", [])]
    kept = {p.name for p in (folder / "runs").glob("*") if (p / "report.md").is_file()}
    s = sj.get("summary", {})
    figs = set(pngs(folder))
    lines = (
        f"{s.get('cases', len(rows))} cases ({s.get('errors', 0)} raised an error, "
        f"{s.get('diverged', 0)} diverged); sweep file: {sj.get('source', '?')}",
        f"a case passes when: {sj.get('pass', '?')}",
    )
    passed = Text(
        f"{s.get('passed', 0)} of {s.get('cases', 0)} cases pass. Success rate "
        f"{100 * s.get('pass_rate', math.nan):.3g}%, >= {100 * s.get('pass_rate_lower_95', math.nan):.3g}% "
        "at 95% confidence (exact one-sided Clopper-Pearson bound).",
        strong=True,
    )
    summary = Table(
        ("quantity", "value"), tuple((k, v) for k, v in s.items()), caption="sweep.json's summary"
    )
    sections = [Section("Pass rate", (passed, summary))]
    if rows and options:
        data = {
            "columns": {o: [_num(r.get(o)) for r in rows] for o in options},
            "titles": {o: _title(o) for o in options},
            "kept": sorted(kept),
        }
        sections.append(
            Section(
                "Cases",
                (
                    _scatter(rows, options, kept),
                    _histogram(rows, "sweep_histogram.png" if "sweep_histogram.png" in figs else ""),
                ),
            )
        )
    else:
        data = {}
    sobol = read_json(folder / "sobol.json")
    if sobol:
        sections.append(
            Section(
                "Which uncertainty matters (Sobol' indices)",
                tuple(_sobol(sobol, "sweep_sobol.png" if "sweep_sobol.png" in figs else "")),
            )
        )
    sections.append(Section("Worst cases", (_cases_table(rows, keys, kept),)))
    static = figures_section(sorted(figs))
    if static is not None:
        sections.append(static)
    sections.append(links_section(folder, "sweep.md"))
    return Page(f"Sweep: {sj.get('name', '?')}", lines, tuple(sections), {"sweep": data})
