"""Numbers, lists and ranges given on the command line: the one parser.

``ailc trim --speeds 80,150:250:50``, ``ailc envelope --altitudes ...``, ``ailc margins --at
1,10,50`` and ``--error-ratio 3`` read their text here. The grammar is small and the same
everywhere:

- a NUMBER is plain decimal notation: ``200``, ``-1000``, ``0.25``, ``.5``, ``1e4``; a whole
  number (``integer=True``) is digits only: ``50``. Not accepted (each a one-line error naming
  the option): ``nan``, ``inf`` and anything that is not finite (``1e400``), digit separators
  (``1_000``: Python's ``float`` reads it, but a list is separated by commas, and ``10,000``
  would silently be the two values 10 and 0, so a number with a leading zero such as ``000`` or
  ``05`` is refused too), hexadecimal, fractions, digits other than ASCII's (``float`` reads
  ``١٢٣`` as 123);
- a RANGE is ``start:stop:step``, step > 0 and stop >= start, stop included when the steps reach
  it (to a relative 1e-9 of a step);
- a LIST is items separated by commas, each a NUMBER or a RANGE; the result is sorted and
  distinct.

Every check comes before any arithmetic that could fail: each number is finite (and a range's
ends within [lo, hi]) before a range is expanded, and a range's count, (stop - start) / step, is finite and
within ``most`` before it is rounded to an integer (a step of 1e-320 is "more than N values",
not an OverflowError). Errors are :class:`~ailc.core.errors.AILCError` (one line, exit 2).
"""

from __future__ import annotations

import math
import re

from ailc.core.errors import AILCError

__all__ = ["number", "values", "MAX_TEXT"]

#: the longest argument text read (characters): far more than any grid or list of trials needs
MAX_TEXT = 10_000

_NUMBER = re.compile(r"[-+]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][-+]?[0-9]+)?")
_WHOLE = re.compile(r"\+?[0-9]+")
_LEADING_ZERO = re.compile(r"[-+]?0[0-9]")
#: a whole number of more digits than this is out of any range here (and int() of it is costly)
_MOST_DIGITS = 30


def _span(lo: float, hi: float, unit: str) -> str:
    u = f" {unit}" if unit else ""
    return f"[{lo:g}, {hi:g}]{u}"


def _outside(lo: float, hi: float, unit: str) -> str:
    return f": it is outside {_span(lo, hi, unit)}" if math.isfinite(lo) or math.isfinite(hi) else ""


def _scalar(
    item: str, option: str, *, integer: bool, lo: float, hi: float, unit: str, how: str, ranges: bool = True
) -> float:
    """One NUMBER of the grammar, finite and within [lo, hi]."""
    if _LEADING_ZERO.match(item):
        raise AILCError(
            f"{option}: {item!r} has a leading zero; write numbers without digit separators "
            f"(10000, not 10,000 or 10_000); give {how}"
        )
    grammar = _WHOLE if integer else _NUMBER
    if not grammar.fullmatch(item):
        try:
            v = float(item)
        except ValueError:
            v = None
        if v is not None and not math.isfinite(v) and "_" not in item:
            raise AILCError(f"{option}: {item!r} is not a finite number{_outside(lo, hi, unit)}")
        kind = "a whole number" if integer else "a number"
        raise AILCError(f"{option}: {item!r} is not {kind}{' or a range' if ranges else ''}; give {how}")
    if integer and len(item.lstrip("+")) > _MOST_DIGITS:
        raise AILCError(f"{option}: {item[:20]!r}... is outside {_span(lo, hi, unit)}")
    v = int(item) if integer else float(item)
    if not math.isfinite(v):  # (1e400: the grammar's digits, beyond a float)
        raise AILCError(f"{option}: {item!r} is not a finite number{_outside(lo, hi, unit)}")
    _within(v, option, lo=lo, hi=hi, unit=unit, integer=integer)
    return v


def _within(v: float, option: str, *, lo: float, hi: float, unit: str, integer: bool) -> None:
    if not lo <= v <= hi:
        shown = f"{v}" if integer else f"{v:g}"
        raise AILCError(f"{option}: {shown}{' ' + unit if unit else ''} is outside {_span(lo, hi, unit)}")


def _text(text: str | None, option: str, how: str) -> str:
    """The argument's text, stripped: not empty, at most :data:`MAX_TEXT` characters."""
    text = (text or "").strip()
    if not text:
        raise AILCError(f"{option}: must not be empty; give {how}")
    if len(text) > MAX_TEXT:
        raise AILCError(f"{option}: longer than {MAX_TEXT} characters; give {how}")
    return text


def number(
    text: str | None,
    option: str,
    *,
    lo: float = -math.inf,
    hi: float = math.inf,
    gt: float | None = None,
    unit: str = "",
    integer: bool = False,
    how: str = "",
) -> float:
    """One finite NUMBER (module docstring) within [lo, hi] (and > ``gt`` if given); ``how``
    says what to give instead (the default: a number, or a whole number)."""
    how = how or ("a whole number" if integer else "a number") + (
        f" in {_span(lo, hi, unit)}" if math.isfinite(lo) or math.isfinite(hi) else ""
    )
    item = _text(text, option, how)
    v = _scalar(item, option, integer=integer, lo=lo, hi=hi, unit=unit, how=how, ranges=False)
    if gt is not None and not v > gt:
        raise AILCError(f"{option}: must be > {gt:g}, got {item}")
    return v


def values(
    text: str | None,
    option: str,
    *,
    lo: float,
    hi: float,
    most: int,
    unit: str = "",
    integer: bool = False,
    how: str = "",
) -> tuple:
    """The values of a LIST of NUMBERs and RANGEs (module docstring), each within [lo, hi],
    at most ``most`` of them (counted before a range is expanded); sorted and distinct (floats
    rounded to 1e-9, so that 0.1 + 0.2 and 0.3 are one value). ``how`` says what to give."""
    how = how or (
        "a list such as 1,10,50 or a range start:stop:step such as 1:100:10"
        if integer
        else f"a list such as 150,200,250 or a range start:stop:step such as 60:120:10 ({unit})"
    )
    text = _text(text, option, how)
    items = text.split(",")
    if len(items) > most:
        raise AILCError(f"{option}: {len(items)} values; at most {most}")
    out: list[float] = []
    for raw in items:
        item = raw.strip()
        if item.count(":") == 2:
            out += _range(
                item,
                option,
                lo=lo,
                hi=hi,
                left=most - len(out),
                most=most,
                unit=unit,
                integer=integer,
                how=how,
                whole=text,
            )
        elif ":" in item or not item:
            raise AILCError(f"{option}: {item!r} is not a number or a range; give {how}")
        else:
            out.append(_scalar(item, option, integer=integer, lo=lo, hi=hi, unit=unit, how=how))
    if integer:
        return tuple(sorted(set(int(v) for v in out)))
    return tuple(sorted({round(v, 9) for v in out}))


def _range(
    item: str, option: str, *, lo, hi, left: int, most: int, unit: str, integer: bool, how: str, whole: str
) -> list:
    """The values of RANGE ``item`` (start:stop:step), each part checked before arithmetic; at
    most ``left`` of them (of ``most`` in all)."""
    parts = [p.strip() for p in item.split(":")]
    if not all(parts):
        raise AILCError(f"{option}: {item!r} is not a number or a range; give {how}")
    start, stop, step = (
        _scalar(p, option, integer=integer, lo=-math.inf, hi=math.inf, unit=unit, how=how) for p in parts
    )
    if not step > 0 or not stop >= start:
        raise AILCError(f"{option}: {item!r}: a range needs step > 0 and stop >= start; give {how}")
    count = (stop - start) / step  # finite operands; the quotient may still overflow
    if not (math.isfinite(count) and count + 1 <= left):
        raise AILCError(f"{option}: {whole!r} gives more than {most} values")
    for v in (start, stop):
        _within(v, option, lo=lo, hi=hi, unit=unit, integer=integer)
    n = math.floor(count + 1e-9) + 1
    return [start + i * step for i in range(n)]
