"""Markdown helpers shared by every report: tables and figures (numbers: :func:`ailc.units.fmt`)."""

from __future__ import annotations

from ..units import fmt

__all__ = ["markdown_table", "figure_lines"]


def markdown_table(header: list[str], rows: list[list]) -> str:
    """A Markdown table; floats to 4 significant digits, | escaped."""
    def cell(v):
        if isinstance(v, float):
            return fmt(v, 4)
        return str(v).replace("|", "\\|")
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(cell(v) for v in r) + " |" for r in rows]
    return "\n".join(out)


def figure_lines(name: str, figures: dict[str, str]) -> list[str]:
    """The Markdown lines of figure ``name`` with its caption (none if it was not written)."""
    if name not in figures:
        return []
    return [f"![{figures[name]}]({name})", "", f"*{figures[name]}*", ""]
