"""Units and numbers: the one feet-to-metres factor and the one number formatter.

The tool works in SI (rad, rad/s, s, m, m/s); JSBSim works in feet. Every conversion goes
through :data:`FT`; every number a finding, a report or a message prints goes through
:func:`fmt`. This module imports nothing of the project.
"""

from __future__ import annotations

import math

__all__ = ["FT", "fmt", "pct"]

#: metres per foot (international foot), the one conversion between JSBSim's feet and SI
FT = 0.3048


def fmt(x, digits: int = 3, *, none: str = "-", zero: float = 1e-12) -> str:
    """A number as text: ``digits`` significant digits; ``none`` for None; yes/no for a bool;
    an int as it is; inf and nan as Python writes them; "0" when ``|x| < zero`` (a rounding
    residue, not a number worth its digits)."""
    if x is None:
        return none
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, int):
        return str(x)
    if not math.isfinite(x):
        return str(x)
    if abs(x) < zero:
        return "0"
    return f"{x:.{digits}g}"


def pct(r, digits: int = 3) -> str:
    """A ratio as a percentage (``digits`` significant digits); "-" for None."""
    return "-" if r is None else f"{100 * r:.{digits}g}%"
