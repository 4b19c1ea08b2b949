"""How two results of the same scenario compare: the one place that decides it.

Within one host and one set of versions a flight is bit-identical, run after run (every random
draw is seeded, the kernels are compiled for the host CPU, JSBSim calls the host's libm): two
results whose hosts (:func:`ailc.core.version.host`: the machine, the CPU model and the ISA flags
that change rounding, the C library, the versions of python, numpy, numba and jsbsim, the commit)
are equal are compared bit for bit. On another host, or with other versions, the last digits
differ: 1e-16 to 8e-11 relative on the shipped JSBSim trials (issue 36; an FMA or a libm's sin
rounds differently, and the closed loop carries the difference along), so numbers are compared
at :data:`REL_TOL` relative, and the words say so. Counts and flags (samples, diverged) are
compared exactly either way; NaN equals NaN.

1e-9 is 12 times the largest difference seen between hosts on a trial that ran to its end, and
a millionth of what the reports can show (3 significant figures): a real change in a flight (a
different disturbance draw, a different gain) moves its rms z1 by far more. A flight that
amplifies its rounding (a divergence, a margin at x100 gain: 5.5% between hosts) may still
differ beyond it: then it is not the same flight, and is said so.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ailc.core.version import host

__all__ = ["REL_TOL", "Sameness", "Compared", "sameness", "compare_rows"]

#: the relative tolerance of two results flown on unlike hosts (module docstring: why 1e-9)
REL_TOL = 1e-9


@dataclass(frozen=True)
class Sameness:
    """How two results are compared: ``exact`` (bit for bit) or at ``rel_tol`` (relative), and
    ``why`` in words ("flown on this host with the same versions: compared bit for bit")."""

    exact: bool
    rel_tol: float
    why: str

    def equal(self, a, b) -> bool:
        """Whether the numbers ``a`` and ``b`` are the same by this comparison (bools, ints and
        strings exactly; NaN equals NaN; None equals None only)."""
        if a is None or b is None or isinstance(a, (bool, str)) or isinstance(b, (bool, str)):
            return a == b
        if isinstance(a, int) and isinstance(b, int):
            return a == b
        x, y = float(a), float(b)
        if math.isnan(x) or math.isnan(y):
            return math.isnan(x) and math.isnan(y)
        return x == y if self.exact else math.isclose(x, y, rel_tol=self.rel_tol, abs_tol=0.0)


def _differs(a: dict, b: dict) -> list[str]:
    keys = sorted(set(a) | set(b))
    out = []
    for key in keys:
        if isinstance(a.get(key), dict) and isinstance(b.get(key), dict):
            out += [f"{key}.{k}" for k in _differs(a[key], b[key])]
        elif a.get(key) != b.get(key):
            out.append(key)
    return out


def sameness(recorded: dict | None, here: dict | None = None, resumed_on: list | tuple = ()) -> Sameness:
    """How a result made on host ``recorded`` (a :func:`~ailc.core.version.host` record, as a run
    folder's run.json holds it; None: not recorded), and resumed on the hosts ``resumed_on`` (its
    ``resumed_on``), compares with one made on ``here`` (default: this host now): bit for bit when
    every record equals ``here``, else at :data:`REL_TOL`, saying which parts differ."""
    here = host() if here is None else here
    others = [h for h in resumed_on if h != here]
    if others:
        why = f"resumed on {len(others)} other host(s) or versions: compared at rel. {REL_TOL:g}"
        return Sameness(False, REL_TOL, why)
    if not isinstance(recorded, dict):
        why = f"the host it was flown on is not recorded: compared at rel. {REL_TOL:g}"
        return Sameness(False, REL_TOL, why)
    differ = _differs(recorded, here)
    if not differ:
        return Sameness(True, 0.0, "flown on this host with the same versions: compared bit for bit")
    what = ", ".join(differ)
    why = f"flown on another host or versions ({what} differ): compared at rel. {REL_TOL:g}"
    return Sameness(False, REL_TOL, why)


@dataclass(frozen=True)
class Compared:
    """Two rows compared on ``columns`` by ``how``: ``same``, the columns that differ and, for the
    largest relative difference among the numbers, its value (0: none)."""

    same: bool
    how: Sameness
    differ: tuple[str, ...]
    largest_rel: float

    @property
    def words(self) -> str:
        """The comparison in words: how it was made, and what differed by how much."""
        if self.same:
            return self.how.why
        rel = f", largest relative difference {self.largest_rel:.2g}" if self.largest_rel > 0 else ""
        return f"{', '.join(self.differ)} differ{rel}; {self.how.why}"


def compare_rows(a: dict, b: dict, columns: tuple[str, ...], how: Sameness) -> Compared:
    """Rows ``a`` and ``b`` (a trial's, as trials.csv holds them) compared on ``columns`` by ``how``."""
    differ, largest = [], 0.0
    for c in columns:
        x, y = a.get(c), b.get(c)
        if how.equal(x, y):
            continue
        differ.append(c)
        if isinstance(x, (int, float)) and isinstance(y, (int, float)) and not isinstance(x, bool):
            scale = max(abs(float(x)), abs(float(y)))
            if scale > 0 and math.isfinite(scale):
                largest = max(largest, abs(float(x) - float(y)) / scale)
    return Compared(not differ, how, tuple(differ), largest)
