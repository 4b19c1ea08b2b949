"""The page of a report.html: its blocks (headings, text, tables, figures) as typed data, and the
one renderer that writes them as one self-contained HTML file.

Self-contained: plotly.js is inlined once per page (:func:`plotly_js`, only when
the page has a figure), no font, stylesheet, script or MathJax is fetched, and every link is
relative to the folder, so the file opens from ``file://``, a CI artefact or an e-mail.
Deterministic: the same blocks give the same bytes (every figure's div id is given, never drawn
at random; no clock is read). Readable without JavaScript: tables and verdicts are HTML, every
figure has a ``<noscript>`` fallback (its PNG where the folder has one). Accessible: the ``lang``
attribute, every figure's title and axis titles with their units, an ``aria-label``, and the
Okabe-Ito palette (:data:`PALETTE`), which readers with a colour-vision deficiency tell apart.

Numbers are rounded for display in the page only (:func:`series`: float32 arrays; table cells:
:func:`cell`, :func:`ailc.core.units.fmt` to 4 significant digits, as report.md's cells), never in
the folder's files.
"""

from __future__ import annotations

import base64
import functools
import html
import importlib.resources
import json
import math
from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

from ailc.core.units import fmt
from ailc.flying.results import finite_json

__all__ = [
    "PALETTE",
    "OUTCOME_COLOURS",
    "Text",
    "Link",
    "Table",
    "Plot",
    "Image",
    "Section",
    "Page",
    "render",
    "cell",
    "series",
    "axis",
    "rows_of",
    "plotly_js",
]

#: the Okabe-Ito colours (Okabe & Ito 2008), safe for every common colour-vision deficiency
PALETTE = ("#0072B2", "#E69F00", "#009E73", "#D55E00", "#CC79A7", "#56B4E9", "#F0E442", "#000000")
#: a case's outcome and its colour and marker (the marker tells them apart in grey too)
OUTCOME_COLOURS = {
    "pass": ("#009E73", "circle"),
    "fail": ("#E69F00", "triangle-up"),
    "diverged": ("#D55E00", "x"),
    "error": ("#000000", "square"),
}


@dataclass(frozen=True)
class Text:
    """A paragraph of plain text (escaped); ``strong``: in bold."""

    text: str
    strong: bool = False


@dataclass(frozen=True)
class Link:
    """A table cell or a paragraph that links (``href`` relative to the folder)."""

    text: str
    href: str


@dataclass(frozen=True)
class Table:
    """An HTML table: ``header`` and ``rows`` of cells (:func:`cell`); ``sortable``: a click on a
    column's header sorts by it (numbers by value: each numeric cell carries its full value)."""

    header: tuple[str, ...]
    rows: tuple[tuple, ...]
    caption: str = ""
    sortable: bool = False
    id: str = ""


@dataclass(frozen=True)
class Plot:
    """A plotly figure: ``data`` (its traces) and ``layout`` as plotly.js reads them, drawn into the
    div ``id``; ``png``: the folder's PNG of the same figure (relative), shown without JavaScript;
    ``controls``: HTML before the div (selectors), ``script``: JavaScript run after it is drawn
    (``div`` names its element)."""

    id: str
    title: str
    data: list[dict]
    layout: dict
    png: str = ""
    caption: str = ""
    controls: str = ""
    script: str = ""


@dataclass(frozen=True)
class Image:
    """A PNG of the folder (relative path) with its caption."""

    src: str
    caption: str


@dataclass(frozen=True)
class Section:
    """A titled part of the page; ``blocks``: Text, Link, Table, Plot, Image or nested Sections;
    ``folded``: in a ``<details>`` element, closed."""

    title: str
    blocks: tuple = ()
    folded: bool = False


@dataclass(frozen=True)
class Page:
    """A whole report: its title, the lines under it (plain text), its sections, and ``data``:
    named JSON values the page's scripts read (``AILC_DATA[name]``)."""

    title: str
    lines: tuple[str, ...] = ()
    sections: tuple[Section, ...] = ()
    data: dict[str, Any] = field(default_factory=dict)


def cell(v) -> str:
    """A table cell's text: a float to 4 significant digits (:func:`ailc.core.units.fmt`, as
    report.md's cells), None as "-", anything else as text on one line."""
    if isinstance(v, float):
        return fmt(v, 4)
    if v is None:
        return "-"
    return " ".join(str(v).splitlines())


def series(values) -> Any:
    """A numeric array for plotly.js: float32, base64-encoded (plotly's typed-array form: about a
    third of its text's size); NaN stays NaN (a gap)."""
    a = np.ascontiguousarray(np.asarray(values, dtype=np.float32))
    return {"dtype": "f4", "bdata": base64.b64encode(a.tobytes()).decode("ascii")}


def axis(title: str, log: bool = False, **kw: Any) -> dict:
    """An axis of a plotly layout with its title (the quantity and its unit)."""
    out: dict = {"title": {"text": title}, "automargin": True, **kw}
    if log:
        out["type"] = "log"
    return out


_CSS = """
body{font-family:system-ui,-apple-system,"Segoe UI",Roboto,Helvetica,Arial,sans-serif;margin:0;color:#111;
background:#fff;line-height:1.45}
main{max-width:1200px;margin:0 auto;padding:1rem 1.5rem 3rem}
h1{font-size:1.6rem;margin:.5rem 0}h2{font-size:1.3rem;border-bottom:1px solid #ccc;padding-bottom:.2rem;
margin-top:2rem}h3{font-size:1.1rem}
table{border-collapse:collapse;margin:.5rem 0 1rem;font-size:.9rem;display:block;overflow-x:auto}
th,td{border:1px solid #bbb;padding:.2rem .5rem;text-align:left;vertical-align:top}
th{background:#eef2f7}tr:nth-child(even) td{background:#f8f9fb}
table.sortable th{cursor:pointer}table.sortable th:after{content:" \\2195";color:#888}
caption{text-align:left;font-style:italic;padding:.2rem 0}
figure{margin:1rem 0}figcaption{font-style:italic;font-size:.9rem}
.plot{width:100%;min-height:420px}img{max-width:100%}
.v-yes{color:#00593c;font-weight:bold}.v-no,.v-undetermined{color:#a33a00;font-weight:bold}
.v-partly{color:#8a5a00;font-weight:bold}
.controls label{margin-right:1rem}.lines{color:#333}
details>summary{cursor:pointer;font-weight:bold}
"""

# the page's own script: sortable tables (numbers by their full value, data-v)
_SORT_JS = """
document.querySelectorAll("table.sortable").forEach(function(t){
 t.querySelectorAll("th").forEach(function(th,i){th.addEventListener("click",function(){
  var b=t.tBodies[0],rows=Array.from(b.rows),up=th.dataset.dir!=="up";th.dataset.dir=up?"up":"down";
  rows.sort(function(r,s){var a=r.cells[i],c=s.cells[i];var x=a.dataset.v,y=c.dataset.v;
   var d=(x!==undefined&&y!==undefined)?(parseFloat(x)-parseFloat(y))
    :a.textContent.localeCompare(c.textContent);
   return up?d:-d;});rows.forEach(function(r){b.appendChild(r);});});});});
"""


def _e(text) -> str:
    return html.escape(str(text), quote=True)


def _json(obj) -> str:
    """JSON for a <script>: no NaN (null: plotly.js reads it as a gap), ``</`` escaped."""
    return json.dumps(finite_json(obj), separators=(",", ":"), allow_nan=False).replace("</", "<\\/")


def _cell_html(v, tag: str = "td") -> str:
    if isinstance(v, Link):
        return f'<{tag}><a href="{_e(v.href)}">{_e(v.text)}</a></{tag}>'
    number = isinstance(v, (int, float, np.number)) and not isinstance(v, bool)
    attr = f' data-v="{float(v)!r}"' if number and math.isfinite(float(v)) else ""
    if isinstance(v, str) and v in ("yes", "no", "partly", "n/a", "undetermined"):
        attr = f' class="v-{v.replace("/", "")}"'
    return f"<{tag}{attr}>{_e(cell(v))}</{tag}>"


def _table(t: Table) -> str:
    cls = ' class="sortable"' if t.sortable else ""
    ident = f' id="{_e(t.id)}"' if t.id else ""
    out = [f"<table{cls}{ident}>"]
    if t.caption:
        out.append(f"<caption>{_e(t.caption)}</caption>")
    out.append("<thead><tr>" + "".join(f'<th scope="col">{_e(h)}</th>' for h in t.header) + "</tr></thead>")
    out.append("<tbody>")
    for r in t.rows:
        out.append("<tr>" + "".join(_cell_html(v) for v in r) + "</tr>")
    out.append("</tbody></table>")
    return "\n".join(out)


def _plot(p: Plot) -> str:
    fallback = (
        f'<img src="{_e(p.png)}" alt="{_e(p.title)}">'
        if p.png
        else f"<p>(figure: {_e(p.title)}; it needs JavaScript)</p>"
    )
    caption = f"<figcaption>{_e(p.caption)}</figcaption>" if p.caption else ""
    controls = f'<div class="controls">{p.controls}</div>' if p.controls else ""
    return (
        f'<figure>{controls}<div id="{_e(p.id)}" class="plot" role="img" aria-label="{_e(p.title)}"></div>'
        f"<noscript>{fallback}</noscript>{caption}</figure>"
    )


def _block(b, depth: int, plots: list[Plot]) -> str:
    if isinstance(b, Text):
        body = f"<strong>{_e(b.text)}</strong>" if b.strong else _e(b.text)
        return f"<p>{body}</p>"
    if isinstance(b, Link):
        return f'<p><a href="{_e(b.href)}">{_e(b.text)}</a></p>'
    if isinstance(b, Table):
        return _table(b)
    if isinstance(b, Plot):
        plots.append(b)
        return _plot(b)
    if isinstance(b, Image):
        return (
            f'<figure><img src="{_e(b.src)}" alt="{_e(b.caption)}" loading="lazy">'
            f"<figcaption>{_e(b.caption)}</figcaption></figure>"
        )
    if isinstance(b, Section):
        return _section(b, depth + 1, plots)
    raise TypeError(f"not a block of a page: {b!r}")


def _section(s: Section, depth: int, plots: list[Plot]) -> str:
    h = f"h{min(depth, 4)}"
    body = "\n".join(_block(b, depth, plots) for b in s.blocks)
    if s.folded:
        return f"<section><details><summary>{_e(s.title)}</summary>\n{body}\n</details></section>"
    return f"<section><{h}>{_e(s.title)}</{h}>\n{body}\n</section>"


def _draw(p: Plot) -> str:
    layout = {
        "title": {"text": p.title},
        "margin": {"t": 60, "r": 20, "b": 60, "l": 70},
        "colorway": list(PALETTE),
        "font": {"family": "system-ui, sans-serif"},
        "hovermode": "closest",
        **p.layout,
    }
    config = {"displaylogo": False, "responsive": True, "typesetMath": False}
    script = f"(function(div){{{p.script}}})(div);" if p.script else ""
    return (
        f'(function(){{var div=document.getElementById("{p.id}");'
        f"Plotly.newPlot(div,{_json(p.data)},{_json(layout)},{_json(config)})"
        f".then(function(){{{script}}});}})();"
    )


@functools.cache
def plotly_js() -> str:
    """plotly.js as the plotly package ships it (what :func:`plotly.offline.get_plotlyjs` returns,
    read without importing plotly's figure machinery)."""
    return (importlib.resources.files("plotly") / "package_data" / "plotly.min.js").read_text(
        encoding="utf-8"
    )


def render(page: Page) -> str:
    """The page as one HTML document (module docstring)."""
    plots: list[Plot] = []
    body = "\n".join(_section(s, 2, plots) for s in page.sections)
    ids = [p.id for p in plots]
    if len(set(ids)) != len(ids):
        raise ValueError(f"two figures of one page share a div id: {ids}")
    lines = "".join(f'<p class="lines">{_e(t)}</p>' for t in page.lines)
    scripts = []
    if plots:
        scripts.append(f"<script>{plotly_js()}</script>")
    js = f"var AILC_DATA={_json(page.data)};\n" + "\n".join(_draw(p) for p in plots) + _SORT_JS
    scripts.append(f"<script>{js}</script>")
    return (
        '<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n'
        '<meta name="viewport" content="width=device-width, initial-scale=1">\n'
        f"<title>{_e(page.title)}</title>\n<style>{_CSS}</style>\n</head>\n<body>\n<main>\n"
        f"<h1>{_e(page.title)}</h1>\n{lines}\n{body}\n</main>\n" + "\n".join(scripts) + "\n</body>\n</html>\n"
    )


def rows_of(header: Sequence[str], records: Sequence[dict]) -> tuple[tuple, ...]:
    """The rows of a table of ``header`` from mappings (a missing key: None)."""
    return tuple(tuple(r.get(h) for h in header) for r in records)
