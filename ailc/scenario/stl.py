"""Signal temporal logic: formulas parsed by rtamt, their quantitative robustness computed on
numpy arrays.

The language is rtamt's (``always(abs(u) <= 0.3)``, ``eventually[0:2](z1 < 0.01)``, ``and``,
``or``, ``not``, ``implies``; time bounds in the signal's time unit, optionally with a unit
suffix ``s``/``ms``/``us``/``ns``): :func:`parse` hands the text to rtamt's parser
(``rtamt.StlDiscreteTimeOfflineSpecification``) and keeps its abstract syntax tree. The
semantics are rtamt's discrete-time offline ones; rtamt's own evaluator walks the samples in
Python (about 15 us per sample and operator: 0.1 s for one predicate over a 6283-sample
trial, 1 s with a time bound), so :class:`_Robustness` evaluates the same tree with numpy,
one array operation per node (``tests/scenario/test_stl.py`` checks it against rtamt's evaluator on
random signals and formulas to 1e-12):

- ``a <= b``, ``a < b``: b - a; ``a >= b``, ``a > b``: a - b; ``a == b``: -|a - b|;
  ``a !== b``: |a - b|; not: -x; and/or: min/max; implies: max(-a, b); iff: -|a - b|;
  xor: |a - b|;
- ``always`` / ``eventually`` at sample i: the min / max over samples i..N-1;
  ``historically`` / ``once``: over 0..i;
- ``always[a:b]`` at i: the min over samples i+a..i+b that exist (+inf when none),
  ``eventually[a:b]``: the max (-inf when none); ``historically[a:b]`` / ``once[a:b]`` over
  i-b..i-a (the sliding extrema: ``scipy.ndimage.minimum_filter1d``, O(N)).

Until, since, rise, fall, next and previous are refused (:data:`OPERATORS` says what is
supported). A bound must be >= 0 and a whole number of sample periods (1e-6 tolerance), and,
where the caller states a horizon (a requirement: the trial's samples, or the trials limit),
within it; a window past the last sample reads the samples that exist, so a bound costs no
memory beyond the signal's. A formula is ASCII text of at most :data:`MAX_LENGTH` characters
and :data:`MAX_DEPTH` operators deep (so that a deep or huge one is refused at once, not by
Python's recursion limit); what rtamt's lexer or parser reports (it otherwise skips a
character it does not know, e.g. a Unicode minus, and reads another formula) refuses it.

Non-finite values (``u/0``, ``sqrt`` of a negative, an overflow): no numpy warning is printed.
A NaN robustness sample (0/0, sqrt(-1), inf - inf) is undetermined where it occurs: ``and``,
``or``, ``implies`` and the temporal operators take their extremum over the determined samples
(NaN only where every operand or sample is NaN), so a formula plainly violated where it is
determined is judged; +inf / -inf are values (held, violated without bound).
"""

from __future__ import annotations

import contextlib
import io
import logging
import unicodedata
from dataclasses import dataclass, field
from fractions import Fraction

import numpy as np

__all__ = ["Formula", "parse", "OPERATORS", "FormulaError", "MAX_LENGTH", "MAX_DEPTH"]

#: the longest formula (characters) and the deepest (operators nested in its tree)
MAX_LENGTH = 2000
MAX_DEPTH = 100

#: the operators a formula may use
OPERATORS = (
    "always",
    "eventually",
    "historically",
    "once",
    "and",
    "or",
    "not",
    "implies",
    "iff",
    "xor",
    "abs",
    "sqrt",
    "exp",
    "pow",
    "+",
    "-",
    "*",
    "/",
    "<",
    "<=",
    ">",
    ">=",
    "==",
    "!==",
)

_REFUSED = {
    "Until": "until",
    "TimedUntil": "until",
    "Since": "since",
    "TimedSince": "since",
    "Rise": "rise",
    "Fall": "fall",
    "Next": "next",
    "StrongNext": "next",
    "Previous": "prev",
    "StrongPrevious": "prev",
    "TimedPrecedes": "precedes",
    "Unless": "unless",
}
#: nanoseconds per time unit, as rtamt's
_NS = {"s": 1e9, "ms": 1e6, "us": 1e3, "ns": 1.0}


class FormulaError(ValueError):
    """A formula that does not parse, names an unknown signal, or uses what is not supported."""


@dataclass(frozen=True)
class Formula:
    """A parsed formula: its ``text``, the ``signals`` it reads, the sample ``period`` its time
    bounds were converted with, and rtamt's tree (``node``)."""

    text: str
    signals: tuple[str, ...]
    period: float
    node: object = field(repr=False, compare=False)

    def robustness(self, signals: dict[str, np.ndarray], at: int = 0) -> tuple[float, int]:
        """(robustness at sample ``at``, the sample that decides it) over ``signals`` (name ->
        array, all of one length N > at). The deciding sample is that of the extremum of the
        outermost temporal operator's operand (``at`` when the formula has none at the top)."""
        with np.errstate(all="ignore"):  # non-finite samples are values here (module docstring)
            values = _Robustness(self.period, signals).visit(self.node)
            return float(values[at]), _critical(self.node, self.period, signals, at)


def parse(
    text: str,
    signals: tuple[str, ...],
    period: float,
    unit_free: bool = False,
    horizon: tuple[int, str] | None = None,
) -> Formula:
    """Parse ``text`` over the signal names ``signals``; time bounds are converted to samples of
    ``period`` (in the signal's time unit: s for a trace, 1 for a series of trials, where
    ``unit_free`` refuses unit suffixes); ``horizon`` (samples, what they are in words) the
    largest bound. Raises :class:`FormulaError` with a one-line reason."""
    if not isinstance(text, str) or not text.strip():
        raise FormulaError("must be a formula, e.g. always(abs(u) <= 0.3)")
    if len(text) > MAX_LENGTH:
        raise FormulaError(f"is {len(text)} characters long; a formula is at most {MAX_LENGTH}")
    _check_characters(text)
    node = _rtamt_tree(text, signals)
    _check_depth(node)
    names = _check(node, period, unit_free, horizon)
    for name in sorted(names):
        if name not in signals:
            raise FormulaError(_unknown(name, signals))
    return Formula(text, tuple(n for n in signals if n in names), float(period), node)


def _rtamt_tree(text: str, signals: tuple[str, ...]):
    """rtamt's tree of the one formula ``text``; what its lexer or parser reports on stderr (it
    recovers from a character it does not know by skipping it) refuses the formula, silenced."""
    import rtamt  # deferred (start-up): its ANTLR parser is read only when a scenario has requirements

    spec = rtamt.StlDiscreteTimeOfflineSpecification()
    for name in signals:
        spec.declare_var(name, "float")
    spec.spec = text
    previous = logging.root.manager.disable
    logging.disable(logging.WARNING)  # rtamt logs a warning for a name it declares itself
    said = io.StringIO()
    try:
        with contextlib.redirect_stderr(said):  # ANTLR's console listener prints there
            spec.parse()
    except KeyError as err:  # a name not declared
        raise FormulaError(_unknown(err.args[0], signals)) from None
    except RecursionError:
        raise FormulaError(f"is nested too deeply (at most {MAX_DEPTH} operators deep)") from None
    except Exception as err:  # rtamt's own exception, or what its parser raises on odd input
        raise FormulaError(
            " ".join(str(err).replace("RTAMT Exception:", "").split()) or type(err).__name__
        ) from None
    finally:
        logging.disable(previous)
    if said.getvalue().strip():
        raise FormulaError("does not parse: " + said.getvalue().strip().splitlines()[0])
    if len(spec.ast.specs) != 1:
        raise FormulaError("must be one formula")
    return spec.ast.specs[0]


#: what a character that is not ASCII but looks like an operator is written as
_LOOKALIKE = {"\u2212": "-", "\u2013": "-", "\u2014": "-", "\u2264": "<=", "\u2265": ">=", "\u2260": "!=="}


def _check_characters(text: str) -> None:
    """Only printable ASCII (and blanks): rtamt's lexer would skip another character."""
    for i, ch in enumerate(text):
        if (" " <= ch <= "~") or ch in "\t\n\r":
            continue
        name = unicodedata.name(ch, "a control character" if ord(ch) < 32 else "a character")
        hint = f": write {_LOOKALIKE[ch]}" if ch in _LOOKALIKE else ""
        raise FormulaError(
            f"character {i + 1} is U+{ord(ch):04X} ({name}), not ASCII: a formula is written in ASCII{hint}"
        )


def _check_depth(root) -> None:
    """At most :data:`MAX_DEPTH` operators deep (walked without recursion)."""
    todo = [(root, 1)]
    while todo:
        node, depth = todo.pop()
        if depth > MAX_DEPTH:
            raise FormulaError(f"is nested too deeply (at most {MAX_DEPTH} operators deep)")
        todo.extend((c, depth + 1) for c in getattr(node, "children", ()))


def _unknown(name, signals) -> str:
    return f"unknown signal {name!r} (signals: {', '.join(signals)})"


def _kind(node) -> str:
    return type(node).__name__


def _check(node, period: float, unit_free: bool, horizon: tuple[int, str] | None = None) -> set[str]:
    """The signal names under ``node``; FormulaError for what is refused or a bad bound."""
    kind = _kind(node)
    if kind in _REFUSED:
        raise FormulaError(
            f"the operator {_REFUSED[kind]!r} is not supported (supported: {', '.join(OPERATORS)})"
        )
    if kind == "Constant" and not np.isfinite(float(node.val)):
        raise FormulaError(f"the number {_show(node.val)} is too large for a float")
    if kind == "Variable":
        if node.field:
            raise FormulaError(f"{node.var}.{node.field}: a signal has no fields")
        return {node.var}
    if hasattr(node, "begin"):
        b, e = _bounds(node, period, unit_free)
        if b > e:
            raise FormulaError(
                f"the interval [{_show(node.begin)}:{_show(node.end)}] is empty (its start is past its end)"
            )
        if horizon is not None and e > horizon[0]:
            raise FormulaError(
                f"the time bound {_show(node.end)}{node.end_unit or node.begin_unit} is past "
                f"the end of {horizon[1]}"
            )
    out: set[str] = set()
    for child in node.children:
        out |= _check(child, period, unit_free, horizon)
    return out


def _show(value) -> str:
    """A bound as written (a very long number shortened)."""
    text = str(value)
    return f"{text[:8]}...({len(text)} digits)" if len(text) > 16 else f"{float(value):g}"


def _bounds(node, period: float, unit_free: bool) -> tuple[int, int]:
    """A time bound's two ends in samples of ``period``."""
    out = []
    for value, unit in (
        (node.begin, node.begin_unit or node.end_unit),
        (node.end, node.end_unit or node.begin_unit),
    ):
        if unit and unit_free:
            raise FormulaError(
                "a series of trials has no time unit: write "
                f"[{_show(node.begin)}:{_show(node.end)}] in trials, without s/ms/us/ns"
            )
        if value < 0:
            raise FormulaError(f"the time bound {_show(value)}{unit} is negative: a bound is >= 0")
        # exact (rtamt's bounds are Fractions): a bound of any size gives a whole number or a reason
        n = Fraction(value) * Fraction(int(_NS[unit]) if unit else 10**9, 10**9) / Fraction(period)
        if abs(n - round(n)) > Fraction(1, 10**6) * max(Fraction(1), abs(n)):
            raise FormulaError(
                f"the time bound {_show(value)}{unit} is not a whole number of sample periods ({period:g})"
            )
        out.append(int(round(n)))
    return out[0], out[1]


def _sliding(x: np.ndarray, lo: int, hi: int, reduce: str, future: bool) -> np.ndarray:
    """out[i] = reduce(x[i+lo .. i+hi]) (future) or reduce(x[i-hi .. i-lo]) (past), over the
    samples that exist; +inf (min) or -inf (max) when there are none. NaN samples are left out
    (NaN where a window holds only NaN); a window past the signal is cut at its last sample."""
    n = len(x)
    fill = np.inf if reduce == "min" else -np.inf
    if lo > n - 1:
        return np.full(n, fill)
    hi = min(hi, n - 1)  # samples past the end do not exist: the same extremum, no more memory
    gap = np.isnan(x)
    if not gap.any():
        return _window(x, lo, hi, reduce, future, fill)
    w = _window(np.where(gap, fill, x), lo, hi, reduce, future, fill)
    flag = gap.astype(float)
    some_nan = _window(flag, lo, hi, "max", future, 0.0) > 0
    none_determined = _window(flag, lo, hi, "min", future, 1.0) > 0
    return np.where(some_nan & none_determined, np.nan, w)


def _window(x: np.ndarray, lo: int, hi: int, reduce: str, future: bool, fill: float) -> np.ndarray:
    """The sliding extremum of :func:`_sliding` (``fill`` outside the signal)."""
    import scipy.ndimage as ndi  # deferred (scipy): only a formula with a time bound needs it

    n, width = len(x), hi - lo + 1
    pad = np.full(hi + 1, fill)
    filt = ndi.minimum_filter1d if reduce == "min" else ndi.maximum_filter1d
    if future:  # window [i+lo, i+hi]: a filter whose window starts at j, read at j = i + lo
        y = np.concatenate([x, pad])
        w = filt(y, width, mode="constant", cval=fill, origin=-(width // 2))
        return w[lo : lo + n]
    y = np.concatenate([pad, x])  # window [i-hi, i-lo]: ends at i - lo; index shifted by hi + 1
    w = filt(y, width, mode="constant", cval=fill, origin=(width - 1) // 2)
    return w[hi + 1 - lo : hi + 1 - lo + n]


_UNARY = {
    "Abs",
    "Sqrt",
    "Exp",
    "Neg",
    "Always",
    "Eventually",
    "Historically",
    "Once",
    "TimedAlways",
    "TimedEventually",
    "TimedHistorically",
    "TimedOnce",
}


class _Robustness:
    """The robustness signal of a node (an array over the samples), by rtamt's discrete-time
    offline semantics (module docstring)."""

    def __init__(self, period: float, signals: dict[str, np.ndarray]):
        self.period, self.signals = period, signals
        self.n = len(next(iter(signals.values()))) if signals else 1

    def visit(self, node) -> np.ndarray:
        return getattr(self, "_" + _kind(node))(node)

    def _kids(self, node):
        """The operands' robustness: the first one or two children (rtamt's Addition node lists
        its two operands twice; its own evaluator reads children[0] and children[1] too)."""
        arity = 1 if len(node.children) == 1 or _kind(node) in _UNARY else 2
        return [self.visit(c) for c in node.children[:arity]]

    def _Variable(self, node):
        return np.asarray(self.signals[node.var], dtype=float)

    def _Constant(self, node):
        return np.full(self.n, float(node.val))

    def _Predicate(self, node):
        a, b = self._kids(node)
        op = node.operator.value  # rtamt's StlComparisonOperator: < 0, <= 1, == 2, !== 3, > 4, >= 5
        if op in (0, 1):
            return b - a
        if op in (4, 5):
            return a - b
        if op == 2:
            return -np.abs(a - b)
        return np.abs(a - b)

    def _Abs(self, node):
        return np.abs(self._kids(node)[0])

    def _Sqrt(self, node):
        return np.sqrt(self._kids(node)[0])

    def _Exp(self, node):
        return np.exp(self._kids(node)[0])

    def _Pow(self, node):
        a, b = self._kids(node)
        return np.power(a, b)

    def _Addition(self, node):
        a, b = self._kids(node)
        return a + b

    def _Subtraction(self, node):
        a, b = self._kids(node)
        return a - b

    def _Multiplication(self, node):
        a, b = self._kids(node)
        return a * b

    def _Division(self, node):
        a, b = self._kids(node)
        return a / b

    def _Neg(self, node):
        return -self._kids(node)[0]

    # fmin / fmax: a NaN operand is undetermined, the other decides (module docstring)
    def _Conjunction(self, node):
        return np.fmin(*self._kids(node))

    def _Disjunction(self, node):
        return np.fmax(*self._kids(node))

    def _Implies(self, node):
        a, b = self._kids(node)
        return np.fmax(-a, b)

    def _Iff(self, node):
        a, b = self._kids(node)
        return -np.abs(a - b)

    def _Xor(self, node):
        a, b = self._kids(node)
        return np.abs(a - b)

    def _Always(self, node):
        return np.fmin.accumulate(self._kids(node)[0][::-1])[::-1]

    def _Eventually(self, node):
        return np.fmax.accumulate(self._kids(node)[0][::-1])[::-1]

    def _Historically(self, node):
        return np.fmin.accumulate(self._kids(node)[0])

    def _Once(self, node):
        return np.fmax.accumulate(self._kids(node)[0])

    def _timed(self, node, reduce: str, future: bool):
        lo, hi = _bounds(node, self.period, False)
        return _sliding(self._kids(node)[0], lo, hi, reduce, future)

    def _TimedAlways(self, node):
        return self._timed(node, "min", True)

    def _TimedEventually(self, node):
        return self._timed(node, "max", True)

    def _TimedHistorically(self, node):
        return self._timed(node, "min", False)

    def _TimedOnce(self, node):
        return self._timed(node, "max", False)


_TEMPORAL = {
    "Always": ("min", True),
    "Eventually": ("max", True),
    "Historically": ("min", False),
    "Once": ("max", False),
    "TimedAlways": ("min", True),
    "TimedEventually": ("max", True),
    "TimedHistorically": ("min", False),
    "TimedOnce": ("max", False),
}


def _critical(node, period: float, signals: dict, at: int) -> int:
    """The sample deciding the robustness at ``at``: the extremum of the outermost temporal
    operator's operand over its window (through a leading not), else ``at``."""
    while _kind(node) == "Neg":
        node = node.children[0]
    kind = _kind(node)
    if kind not in _TEMPORAL:
        return at
    reduce, future = _TEMPORAL[kind]
    inner = _Robustness(period, signals).visit(node.children[0])
    n = len(inner)
    if hasattr(node, "begin"):
        lo, hi = _bounds(node, period, False)
    else:
        lo, hi = 0, n
    first, last = (at + lo, min(n - 1, at + hi)) if future else (max(0, at - hi), at - lo)
    if first > last or first >= n or last < 0:
        return at
    window = inner[first : last + 1]
    if np.isnan(window).all():
        return at
    window = np.where(np.isnan(window), np.inf if reduce == "min" else -np.inf, window)
    return first + int(np.argmin(window) if reduce == "min" else np.argmax(window))
