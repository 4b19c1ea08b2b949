"""Markdown helpers shared by every report: tables, numbers, percentages, figures."""

from __future__ import annotations

import math

__all__ = ["markdown_table", "num", "pct", "figure_lines", "sample_rows"]


def num(x, digits: int = 4) -> str:
    """A number for a report: ``digits`` significant digits; "-" for None; yes/no for a bool."""
    if x is None:
        return "-"
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, int):
        return str(x)
    if not math.isfinite(x):
        return str(x)
    return "0" if abs(x) < 1e-12 else f"{x:.{digits}g}"


def pct(r) -> str:
    """A ratio as a percentage (3 significant digits); "-" for None."""
    return "-" if r is None else f"{100 * r:.3g}%"


def markdown_table(header: list[str], rows: list[list]) -> str:
    """A Markdown table; floats to 4 significant digits, | escaped."""
    def cell(v):
        if isinstance(v, float):
            return f"{v:.4g}" if math.isfinite(v) else str(v)
        return str(v).replace("|", "\\|")
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(cell(v) for v in r) + " |" for r in rows]
    return "\n".join(out)


def figure_lines(name: str, figures: dict[str, str]) -> list[str]:
    """The Markdown lines of figure ``name`` with its caption (none if it was not written)."""
    if name not in figures:
        return []
    return [f"![{figures[name]}]({name})", "", f"*{figures[name]}*", ""]


def sample_rows(n: int) -> list[int]:
    """Indices of rows to show of ``n``: the first 5, ~10 in between, the last 5."""
    if n <= 20:
        return list(range(n))
    mid = sorted(set(round(i * (n - 1) / 10) for i in range(1, 10)))
    return sorted(set(list(range(5)) + mid + list(range(n - 5, n))))
