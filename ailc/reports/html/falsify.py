"""The falsification folder's page (falsify.json): the search against random sampling (the
evaluations' counts, violations and lowest robustness), the robustness of each evaluation in
order with its running minimum, the box's coverage (each key's visited values over its range), the
worst case with a link to its run folder's page, and every evaluation in a sortable table."""

from __future__ import annotations

import math
from pathlib import Path

from ailc.reports.html.folder import figures_section, links_section, pngs, read_json
from ailc.reports.html.page import PALETTE, Link, Page, Plot, Section, Table, Text, axis

__all__ = ["falsify_view", "METHOD_HEADER"]

#: the comparison table's columns (falsify.json's summary per method)
METHOD_HEADER = ("method", "evaluations", "violations", "first violation", "lowest robustness")
_COLOUR = {"optimizer": PALETTE[0], "random": PALETTE[1]}


def _num(v) -> float | None:
    return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) else None


def _by_method(rows: list[dict]) -> dict[str, list[dict]]:
    out: dict[str, list[dict]] = {}
    for r in rows:
        out.setdefault(str(r.get("method", "?")), []).append(r)
    return out


def _robustness(rows: list[dict], png: str) -> Plot:
    data = []
    for m, rs in _by_method(rows).items():
        rob = [_num(r.get("robustness")) for r in rs]
        best, low = [], math.inf
        for v in rob:
            low = min(low, v) if v is not None else low
            best.append(low if math.isfinite(low) else None)
        n = list(range(1, len(rs) + 1))
        colour = _COLOUR.get(m, PALETTE[2])
        data += [
            {
                "type": "scatter",
                "mode": "markers",
                "name": f"{m}: each evaluation",
                "x": n,
                "y": rob,
                "customdata": [r.get("eval", "") for r in rs],
                "marker": {"color": colour, "symbol": "circle" if m == "optimizer" else "diamond"},
                "hovertemplate": "%{customdata}<br>evaluation %{x}<br>robustness %{y:.4g}<extra>"
                + m
                + "</extra>",
            },
            {
                "type": "scatter",
                "mode": "lines",
                "name": f"{m}: lowest so far",
                "x": n,
                "y": best,
                "line": {"color": colour, "shape": "hv"},
                "hoverinfo": "skip",
            },
        ]
    layout = {
        "xaxis": axis("evaluation (in the order of its method)"),
        "yaxis": axis("robustness (< 0: a requirement violated)"),
        "shapes": [
            {"type": "line", "xref": "paper", "x0": 0, "x1": 1, "y0": 0, "y1": 0, "line": {"dash": "dot"}}
        ],
    }
    return Plot(
        "falsify-robustness",
        "Robustness per evaluation: the search against random sampling",
        data,
        layout,
        png,
    )


def _coverage(rows: list[dict], keys: list[str]) -> Plot:
    """Each key's visited values as positions in its range (0: its low end, 1: its high end: the
    rows' ``x``), one row of points per key."""
    data = []
    for m, rs in _by_method(rows).items():
        xs, ys, text = [], [], []
        for r in rs:
            pos = r.get("x") or []
            for i, k in enumerate(keys[: len(pos)]):
                xs.append(_num(pos[i]))
                ys.append(k)
                text.append(f"{r.get('eval', '')}: {k} = {r.get(k)}")
        data.append(
            {
                "type": "scatter",
                "mode": "markers",
                "name": m,
                "x": xs,
                "y": ys,
                "text": text,
                "marker": {
                    "color": _COLOUR.get(m, PALETTE[2]),
                    "opacity": 0.7,
                    "symbol": "circle" if m == "optimizer" else "diamond",
                },
                "hovertemplate": "%{text}<br>position %{x:.3f}<extra>" + m + "</extra>",
            }
        )
    layout = {
        "xaxis": axis("position in the key's range (0: low end, 1: high end)", range=[-0.05, 1.05]),
        "yaxis": axis("key", type="category", automargin=True),
        "height": 160 + 40 * len(keys),
    }
    return Plot("falsify-coverage", "The box's coverage: where each method looked", data, layout)


def falsify_view(folder: Path) -> Page:
    """The falsification folder's page (module docstring)."""
    fj = read_json(folder / "falsify.json")
    rows: list[dict] = fj.get("rows", [])
    keys = list(fj.get("keys", {}))
    s = fj.get("summary", {})
    figs = set(pngs(folder))
    lines = (
        f"budget {fj.get('budget', '?')} campaigns of {fj.get('trials', '?')} trials; optimiser: "
        f"{fj.get('optimizer', '?')}; compared with: {fj.get('compare') or 'none'}",
        f"stopped: {fj.get('stop', '?')}",
    )
    methods = tuple(
        (m, v.get("evaluations"), v.get("violations"), v.get("first_violation"), v.get("lowest_robustness"))
        for m, v in s.items()
        if isinstance(v, dict) and m != "worst"
    )
    worst = s.get("worst") or {}
    worst_blocks: list = []
    if worst:
        worst_blocks.append(Table(("key", "value"), tuple(worst.items()), caption="the worst case found"))
    if (folder / "worst" / "report.md").is_file():
        worst_blocks.append(Link("worst/: the worst case flown again (its report)", "worst/report.html"))
    sections = [
        Section(
            "Optimiser against random sampling",
            (Table(METHOD_HEADER, methods, caption="falsify.json's summary", id="methods"),),
        ),
        Section("Worst case", tuple(worst_blocks) or (Text("No evaluation finished."),)),
    ]
    if rows:
        progress = "falsify_progress.png" if "falsify_progress.png" in figs else ""
        sections.append(Section("Evaluations", (_robustness(rows, progress), _coverage(rows, keys))))
        cols = [c for c in fj.get("columns", []) if c != "x"]
        ordered = sorted(
            rows, key=lambda r: (_num(r.get("robustness")) is None, _num(r.get("robustness")) or 0)
        )
        sections.append(
            Section(
                "Every evaluation",
                (
                    Table(
                        tuple(cols),
                        tuple(tuple(r.get(c) for c in cols) for r in ordered),
                        caption="lowest robustness first; click a column to sort",
                        sortable=True,
                        id="evaluations",
                    ),
                ),
            )
        )
    static = figures_section(sorted(figs))
    if static is not None:
        sections.append(static)
    sections.append(links_section(folder, "falsify.md"))
    return Page(f"Falsification: {fj.get('name', '?')}", lines, tuple(sections))
