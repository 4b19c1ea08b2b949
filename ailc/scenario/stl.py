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
supported). A bound must be a whole number of sample periods (1e-6 tolerance).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field

import numpy as np

__all__ = ["Formula", "parse", "OPERATORS", "FormulaError"]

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
        values = _Robustness(self.period, signals).visit(self.node)
        return float(values[at]), _critical(self.node, self.period, signals, at)


def parse(text: str, signals: tuple[str, ...], period: float, unit_free: bool = False) -> Formula:
    """Parse ``text`` over the signal names ``signals``; time bounds are converted to samples of
    ``period`` (in the signal's time unit: s for a trace, 1 for a series of trials, where
    ``unit_free`` refuses unit suffixes). Raises :class:`FormulaError` with a one-line reason."""
    import rtamt  # deferred (start-up): its ANTLR parser is read only when a scenario has requirements

    if not isinstance(text, str) or not text.strip():
        raise FormulaError("must be a formula, e.g. always(abs(u) <= 0.3)")
    spec = rtamt.StlDiscreteTimeOfflineSpecification()
    for name in signals:
        spec.declare_var(name, "float")
    spec.spec = text
    previous = logging.root.manager.disable
    logging.disable(logging.WARNING)  # rtamt logs a warning for a name it declares itself
    try:
        spec.parse()
    except KeyError as err:  # a name not declared
        raise FormulaError(_unknown(err.args[0], signals)) from None
    except Exception as err:  # rtamt's own exception, or what its parser raises on odd input
        raise FormulaError(
            " ".join(str(err).replace("RTAMT Exception:", "").split()) or type(err).__name__
        ) from None
    finally:
        logging.disable(previous)
    if len(spec.ast.specs) != 1:
        raise FormulaError("must be one formula")
    node = spec.ast.specs[0]
    names = _check(node, period, unit_free)
    for name in sorted(names):
        if name not in signals:
            raise FormulaError(_unknown(name, signals))
    return Formula(text, tuple(n for n in signals if n in names), float(period), node)


def _unknown(name, signals) -> str:
    return f"unknown signal {name!r} (signals: {', '.join(signals)})"


def _kind(node) -> str:
    return type(node).__name__


def _check(node, period: float, unit_free: bool) -> set[str]:
    """The signal names under ``node``; FormulaError for what is refused or a bad bound."""
    kind = _kind(node)
    if kind in _REFUSED:
        raise FormulaError(
            f"the operator {_REFUSED[kind]!r} is not supported (supported: {', '.join(OPERATORS)})"
        )
    if kind == "Variable":
        if node.field:
            raise FormulaError(f"{node.var}.{node.field}: a signal has no fields")
        return {node.var}
    if hasattr(node, "begin"):
        b, e = _bounds(node, period, unit_free)
        if b > e:
            raise FormulaError(
                f"the interval [{float(node.begin):g}:{float(node.end):g}] is empty "
                "(its start is past its end)"
            )
    out: set[str] = set()
    for child in node.children:
        out |= _check(child, period, unit_free)
    return out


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
                f"[{float(node.begin):g}:{float(node.end):g}] in trials, without s/ms/us/ns"
            )
        seconds = float(value) * (_NS[unit] / 1e9 if unit else 1.0)
        n = seconds / period
        if abs(n - round(n)) > 1e-6 * max(1.0, abs(n)):
            raise FormulaError(
                f"the time bound {float(value):g}{unit} is not a whole number of sample periods ({period:g})"
            )
        out.append(int(round(n)))
    return out[0], out[1]


def _sliding(x: np.ndarray, lo: int, hi: int, reduce: str, future: bool) -> np.ndarray:
    """out[i] = reduce(x[i+lo .. i+hi]) (future) or reduce(x[i-hi .. i-lo]) (past), over the
    samples that exist; +inf (min) or -inf (max) when there are none."""
    import scipy.ndimage as ndi  # deferred (scipy): only a formula with a time bound needs it

    n, width = len(x), hi - lo + 1
    fill = np.inf if reduce == "min" else -np.inf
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

    def _Conjunction(self, node):
        return np.minimum(*self._kids(node))

    def _Disjunction(self, node):
        return np.maximum(*self._kids(node))

    def _Implies(self, node):
        a, b = self._kids(node)
        return np.maximum(-a, b)

    def _Iff(self, node):
        a, b = self._kids(node)
        return -np.abs(a - b)

    def _Xor(self, node):
        a, b = self._kids(node)
        return np.abs(a - b)

    def _Always(self, node):
        return np.minimum.accumulate(self._kids(node)[0][::-1])[::-1]

    def _Eventually(self, node):
        return np.maximum.accumulate(self._kids(node)[0][::-1])[::-1]

    def _Historically(self, node):
        return np.minimum.accumulate(self._kids(node)[0])

    def _Once(self, node):
        return np.maximum.accumulate(self._kids(node)[0])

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
    return first + int(np.argmin(window) if reduce == "min" else np.argmax(window))
