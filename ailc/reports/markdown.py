"""Markdown helpers shared by every report: tables, figures and the provenance line (numbers:
:func:`ailc.core.units.fmt`). What they write is GitHub-flavoured Markdown (GFM): every table has a
header row, a delimiter row of as many cells, and rows of plain text with ``|`` escaped
(tests/reports/test_markdown.py parses every report kind with markdown-it-py's GFM tables)."""

from __future__ import annotations

from ailc.core.units import fmt

__all__ = ["markdown_table", "table_cell", "figure_lines", "made_with"]


def table_cell(v) -> str:
    """One cell of a GFM table: a float to 4 significant digits, anything else as text on one
    line (line breaks become spaces) with ``|`` escaped (``\\|``), so that it stays one cell."""
    if isinstance(v, float):
        return fmt(v, 4)
    return " ".join(str(v).splitlines()).replace("|", "\\|")


def markdown_table(header: list[str], rows: list[list]) -> str:
    """A GFM table of plain-text ``header`` and ``rows`` (each cell :func:`table_cell`; a row
    shorter than the header is padded with empty cells, a longer one is an error)."""
    n = len(header)
    if not n:
        raise ValueError("a table needs at least one column")
    long = [r for r in rows if len(r) > n]
    if long:
        raise ValueError(f"a row has {len(long[0])} cells for {n} columns: {long[0]!r}")
    out = ["| " + " | ".join(table_cell(h) for h in header) + " |", "|" + "---|" * n]
    out += ["| " + " | ".join([table_cell(v) for v in r] + [""] * (n - len(r))) + " |" for r in rows]
    return "\n".join(out)


def figure_lines(name: str, figures: dict[str, str]) -> list[str]:
    """The Markdown lines of figure ``name`` with its caption (none if it was not written)."""
    if name not in figures:
        return []
    return [f"![{figures[name]}]({name})", "", f"*{figures[name]}*", ""]


def made_with(provenance: dict | None) -> list[str]:
    """The lines that close a report: the versions it was made with and when
    (:func:`ailc.core.version.provenance`, as its summary records it); none for a summary without."""
    if not provenance:
        return []
    names = {"ailc": "ailc", "jsbsim": "JSBSim", "numpy": "numpy", "numba": "numba", "python": "Python"}
    parts = [f"{names.get(k, k)} {v}" for k, v in provenance.items() if k != "date"]
    return [
        f"Made with {', '.join(parts)}" + (f" on {provenance['date']}" if "date" in provenance else "") + ".",
        "",
    ]
