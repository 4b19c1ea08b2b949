"""Requirements: a scenario's named signal-temporal-logic formulas (:mod:`ailc.scenario.stl`) over a
trial's trace or over the per-trial series of a campaign, and a campaign's robustness.

A scenario's ``requirements`` block (validated like every key: an unknown signal, a formula
that does not parse, a bad bound is one line naming the file and the key)::

    requirements:
      learned:                        # a name (letters, digits, _)
        over: trials                  # the per-trial series; its time is the trial number k
        formula: always(max_abs_z1 <= 0.1)
        at: 20                        # evaluated at trial 20, i.e. from trial 20 on (default 1; last:
                                      # the last trial)
        normalise: [max_abs_z1]       # these signals divided by trial 1's (default: none)
      elevator:
        over: trace                   # each trial's trace; its time is t (s)
        trials: all                   # all (default), first, last, a list [1, 5], or {from: 20}
        formula: always(abs(u) <= 0.3)
      settled:
        over: trace
        trials: last
        at: 2.0                       # s: evaluated at t = 2 s, i.e. after t = 2 s
        formula: always(abs(z1) <= 0.0087)
      no_divergence:
        over: trials
        formula: always(diverged < 0.5)   # +0.5 when no trial diverged, -0.5 else
        scale: 0.5                    # the robustness divided by this (default 1)

Signals. A trace (:data:`TRACE_SIGNALS`, the trace's units: s, rad, rad/s): t, gamma, alpha, q
(the plant's true state where a sensor model showed the controller another, as trials.csv
measures z1; alpha as the controller measures it: JSBSim's is the deviation from trim), yr,
z1 = gamma - yr, u, and V_T (m/s) where the plant has it. The series (:data:`SERIES_SIGNALS`
and every numeric column of trials.csv: the controller's and the plant's, e.g. sat_steps,
max_abs_dV, delta_k): trial, rms_z1, max_abs_z1, max_abs_u, norm_u, stop_time and diverged
(0/1).

Robustness. A formula's robustness is rtamt's (positive: it holds with that margin; negative:
it fails by that much) at the time ``at``. A trace requirement's is the smallest over the
selected trials (each trial's is a column ``req_<name>`` of trials.csv, with the time of its
deciding sample in ``req_<name>_t``, written as the trial ends, so a resumed run has them); a
series requirement's is its formula's on the series. Divided by ``scale``, the smallest over
the requirements is **the campaign's robustness**: positive means every requirement holds with
that margin, negative says by how much the worst one fails. A requirement holds when its
robustness is >= 0.

Trials that did not fly to the end. A trial that stopped (diverged) is read as flown: its trace
up to its last sample whose signals are finite, held there to T; the trials after a campaign
stopped repeat the stopped trial (its row, with diverged = 1, and its trace robustness), so
that every formula has a value. Whether a trial diverged is itself a requirement one states
(``no_divergence`` above).

Values that are not finite. Within a formula a NaN sample (``sqrt`` of a negative, 0/0) is
undetermined where it occurs and the others decide (:mod:`ailc.scenario.stl`); a requirement is
undetermined (NaN, left out of the minimum, ``holds`` None) only when no sample decides it, e.g.
every trial's is NaN, or its ``at`` trial is never flown. -inf fails and +inf holds (``u/0`` of a
negative / positive u). ``ailc validate`` warns of a requirement a campaign of the scenario's
trials never evaluates (:func:`unevaluated`).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from ailc.core import schema
from ailc.core.errors import AILCError
from ailc.core.schema import LIMITS
from ailc.scenario import stl

__all__ = [
    "Requirement",
    "Outcome",
    "Verdict",
    "TRACE_SIGNALS",
    "SERIES_SIGNALS",
    "validate",
    "from_scenario",
    "TraceMonitor",
    "evaluate",
    "columns",
    "row_columns",
    "requirement_row",
    "unevaluated",
]

#: the signals of a trace requirement (V_T only where the plant has it)
TRACE_SIGNALS = ("t", "gamma", "alpha", "q", "yr", "z1", "u", "V_T")
#: the signals of a series requirement every campaign has (besides the controller's and plant's columns)
SERIES_SIGNALS = ("trial", "rms_z1", "max_abs_z1", "max_abs_u", "norm_u", "stop_time", "diverged")
_NAME = re.compile(r"[A-Za-z][A-Za-z0-9_]*$")
#: ``at: last`` of a series requirement: the campaign's last trial
LAST = -1.0
#: a trace requirement's trials: all, first, last, the trial numbers, or ("from", K)
Selection = Literal["all", "first", "last"] | tuple[int, ...] | tuple[Literal["from"], int]


@dataclass(frozen=True)
class Requirement:
    """One named requirement: over a trace (``over == "trace"``, time in s) or the series of
    trials (``"trials"``, time = trial number); ``trials`` the selection of a trace requirement
    ("all", "first", "last", ("from", k) or a tuple of trial numbers); ``at`` the time it is
    evaluated at (s, or a trial number); ``normalise`` the series signals divided by trial 1's;
    its robustness is divided by ``scale``."""

    name: str
    over: str
    formula: stl.Formula
    trials: Selection = "all"
    at: float = 0.0
    normalise: tuple[str, ...] = ()
    scale: float = 1.0

    @property
    def column(self) -> str:
        """Its column in trials.csv (a trace requirement): the trial's robustness."""
        return f"req_{self.name}"

    def selected(self, planned: int) -> list[int]:
        """The trials a trace requirement reads, of a campaign of ``planned`` trials."""
        sel = self.trials
        if sel == "all":
            return list(range(1, planned + 1))
        if sel == "first":
            return [1]
        if sel == "last":
            return [planned]
        if isinstance(sel, tuple) and sel and sel[0] == "from":
            return list(range(min(sel[1], planned), planned + 1))
        return [k for k in sel if k <= planned]

    def text(self) -> str:
        """In words: what it reads, where it is evaluated, the formula."""
        if self.over == "trace":
            sel = self.trials
            names = {"all": "in every trial", "first": "in trial 1", "last": "in the last trial"}
            which = (
                names.get(sel)
                if isinstance(sel, str)
                else (
                    f"in every trial from {sel[1]} on"
                    if sel[0] == "from"
                    else "in trials " + ", ".join(map(str, sel))
                )
            )
            when = f", from t = {self.at:g} s" if self.at else ""
            return f"{which}{when}: `{self.formula.text}`"
        norm = f" ({', '.join(self.normalise)} divided by trial 1's)" if self.normalise else ""
        start = (
            "in the last trial"
            if self.at == LAST
            else f"from trial {int(self.at)}"
            if self.at > 1
            else "over the trials"
        )
        return f"{start}{norm}: `{self.formula.text}`"


@dataclass(frozen=True)
class Outcome:
    """One requirement's result on a campaign: ``robustness`` (divided by its scale; NaN when
    undetermined), the trial that decides it and, for a trace requirement, the time in it (s)."""

    name: str
    robustness: float
    trial: int | None
    time: float | None = None

    @property
    def holds(self) -> bool | None:
        """Whether it holds (robustness >= 0; -inf fails, +inf holds); None when undetermined (NaN)."""
        return None if math.isnan(self.robustness) else self.robustness >= 0.0


@dataclass
class Verdict:
    """The requirements' results on a campaign: each one's :class:`Outcome`, the campaign's
    robustness (the smallest), the requirement that decides it."""

    outcomes: list[Outcome] = field(default_factory=list)

    @property
    def robustness(self) -> float:
        vals = [o.robustness for o in self.outcomes if not math.isnan(o.robustness)]
        return min(vals) if vals else math.nan

    @property
    def worst(self) -> Outcome | None:
        done = [o for o in self.outcomes if not math.isnan(o.robustness)]
        return min(done, key=lambda o: o.robustness) if done else None

    @property
    def violated(self) -> str:
        """The requirement that fails most ("" when every one holds or none has a value)."""
        w = self.worst
        return w.name if w is not None and w.robustness < 0 else ""

    def row(self) -> dict:
        """The columns a sweep or falsification row holds: robustness, violated, each ``req_<name>``."""
        return {
            "robustness": self.robustness,
            "violated": self.violated,
            **{f"req_{o.name}": o.robustness for o in self.outcomes},
        }

    def to_json(self) -> dict:
        w = self.worst
        return {
            "robustness": self.robustness,
            "violated": self.violated,
            "decided_by": None if w is None else w.name,
            "requirements": [
                {
                    "name": o.name,
                    "robustness": o.robustness,
                    "holds": o.holds,
                    "trial": o.trial,
                    "time_s": o.time,
                }
                for o in self.outcomes
            ],
        }


def columns(reqs: tuple[Requirement, ...]) -> list[str]:
    """The columns trace requirements add to trials.csv: ``req_<name>``, ``req_<name>_t``."""
    return [c for r in reqs if r.over == "trace" for c in (r.column, r.column + "_t")]


def requirement_row(reqs: tuple[Requirement, ...], result) -> dict:
    """The requirements' columns of a sweep's or falsification's row for a campaign result
    (:meth:`Verdict.row`; none without requirements)."""
    return evaluate(reqs, result.rows, result.trials_planned).row() if reqs else {}


def row_columns(reqs: tuple[Requirement, ...]) -> list[str]:
    """The columns of :meth:`Verdict.row` for ``reqs`` (none without requirements)."""
    return ["robustness", "violated", *(f"req_{r.name}" for r in reqs)] if reqs else []


def unevaluated(reqs: tuple[Requirement, ...], trials: int) -> list[str]:
    """The warnings on what a campaign of ``trials`` trials never evaluates: a series
    requirement's ``at`` trial after the last, a trace requirement's selected trials after it."""
    out = []
    for r in reqs:
        if r.over == "trials" and r.at != LAST and r.at > trials:
            out.append(
                f"requirements.{r.name}.at: trial {int(r.at)} is after the campaign's last "
                f"({trials} trials): the requirement is never evaluated (undetermined)"
            )
        elif r.over == "trace" and isinstance(r.trials, tuple) and r.trials[0] != "from":
            late = [k for k in r.trials if isinstance(k, int) and k > trials]
            if late:
                never = "never evaluated (undetermined)" if len(late) == len(r.trials) else "not read"
                out.append(
                    f"requirements.{r.name}.trials: trial(s) {', '.join(map(str, late))} after the "
                    f"campaign's last ({trials} trials): {never}"
                )
    return out


# --- the block, validated ------------------------------------------------------------------------


def _selection(path, v):
    if v in ("all", "first", "last"):
        return v
    if isinstance(v, list) and v:
        return tuple(sorted({schema.integer(f"{path}[{i}]", k, ge=1) for i, k in enumerate(v)}))
    if isinstance(v, dict) and set(v) == {"from"}:
        return ("from", schema.integer(f"{path}.from", v["from"], ge=1))
    schema.fail(
        path, f"must be all, first, last, a list of trial numbers or {{from: K}}, got {schema.show(v)}"
    )


_ONE: dict[str, schema.Validator] = {
    "over": schema.choice(("trace", "trials")),
    "formula": schema.text,
    "trials": _selection,
    "at": schema.anything,
    "normalise": schema.anything,
    "scale": schema.positive,
    "description": schema.text,
}
_ONE_JSON = {
    "type": "object",
    "required": ["over", "formula"],
    "additionalProperties": False,
    "properties": {
        "over": {
            "enum": ["trace", "trials"],
            "description": "a trial's trace (time t in s) or the per-trial series (time = trial number)",
        },
        "formula": {
            "type": "string",
            "description": "signal temporal logic (rtamt), e.g. always(abs(u) <= 0.3)",
        },
        "trials": {
            "description": "the trials a trace requirement reads: all, first, last, [k, ...], {from: k}"
        },
        "at": {
            "anyOf": [{"type": "number", "minimum": 0}, {"const": "last"}],
            "description": "evaluated at this time (s) or trial, or the last trial (default 0 s, trial 1)",
        },
        "normalise": {
            "type": "array",
            "items": {"type": "string"},
            "description": "series signals divided by trial 1's",
        },
        "scale": {
            "type": "number",
            "exclusiveMinimum": 0,
            "description": "the robustness is divided by this",
        },
        "description": {"type": "string"},
    },
}


@schema.with_json(
    {
        "type": "object",
        "minProperties": 1,
        "propertyNames": {"pattern": _NAME.pattern},
        "additionalProperties": _ONE_JSON,
        "description": "named signal-temporal-logic requirements (docs: ailc.scenario.requirements)",
    }
)
def validate(path: str, v, *, T: float, dt: float, trace: tuple[str, ...], series: tuple[str, ...]) -> tuple:
    """The ``requirements`` block at ``path``: a tuple of :class:`Requirement` (trials of T s,
    sampled every dt s; ``trace`` and ``series`` the signal names this scenario's campaign has)."""
    if not isinstance(v, dict) or not v:
        schema.fail(path, f"must be a mapping of requirement names to requirements, got {schema.show(v)}")
    out = []
    for name, body in v.items():
        p = f"{path}.{name}"
        if not isinstance(name, str) or not _NAME.match(name):
            schema.fail(p, "a requirement's name is letters, digits and _, starting with a letter")
        out.append(
            _one(p, name, schema.mapping(p, body, _ONE, required=("over", "formula")), T, dt, trace, series)
        )
    return tuple(out)


def _one(p: str, name: str, m: dict, T: float, dt: float, trace, series) -> Requirement:
    over = m["over"]
    signals, period = (trace, dt) if over == "trace" else (series, 1.0)
    lim = LIMITS["trials"].most
    horizon = (
        (int(round(T / dt)), f"the trial (time.T = {T:g} s)")
        if over == "trace"
        else (int(lim), f"the trials ({lim:g} at most)")
    )
    try:
        formula = stl.parse(m["formula"], signals, period, unit_free=over == "trials", horizon=horizon)
    except stl.FormulaError as err:
        schema.fail(f"{p}.formula", str(err))
    if over == "trials" and "trials" in m:
        schema.fail(
            f"{p}.trials",
            "selects the trials of a trace requirement; a series requirement reads "
            "every trial (use at: K to start at trial K)",
        )
    at = m.get("at", 0.0 if over == "trace" else 1.0)
    if at == "last" and over == "trials":
        at = LAST
    elif not isinstance(at, (int, float)) or isinstance(at, bool) or at < 0:
        schema.fail(
            f"{p}.at",
            f"must be a time >= 0 (s) or, over trials, a trial number or last; got {schema.show(at)}",
        )
    if over == "trace" and not at <= T - dt * 0.5:
        schema.fail(f"{p}.at", f"must be within the trial (< time.T = {T:g} s), got {at:g}")
    if over == "trace" and abs(at / dt - round(at / dt)) > 1e-6 * max(1.0, at / dt):
        schema.fail(f"{p}.at", f"must be a whole number of samples (time.dt = {dt:g} s), got {at:g}")
    if over == "trials" and at != LAST and (at < 1 or at != int(at)):
        schema.fail(f"{p}.at", f"a series requirement starts at a trial number >= 1, got {at:g}")
    norm = m.get("normalise", [])
    if over == "trace" and norm:
        schema.fail(f"{p}.normalise", "is for a series requirement (over: trials)")
    if not isinstance(norm, list) or not all(isinstance(s, str) for s in norm):
        schema.fail(f"{p}.normalise", f"must be a list of series signals, got {schema.show(norm)}")
    for s in norm:
        if s not in series or s in ("trial", "diverged"):
            schema.fail(
                f"{p}.normalise",
                f"{s!r} is not a series signal to normalise (signals: "
                f"{', '.join(x for x in series if x not in ('trial', 'diverged'))})",
            )
    return Requirement(
        name, over, formula, m.get("trials", "all"), float(at), tuple(norm), m.get("scale", 1.0)
    )


def from_scenario(s: dict, pcls, ccls, disturbances) -> tuple[Requirement, ...]:
    """The validated ``requirements`` of the scenario mapping ``s`` (none when absent): the
    signals its campaign has follow from the plant class ``pcls``, the controller class ``ccls``
    and the disturbances (an actuator model counts saturated samples)."""
    if "requirements" not in s:
        return ()
    trace = tuple(x for x in TRACE_SIGNALS if x != "V_T" or "VT" in pcls.telemetry_labels)
    extra = (*ccls.trial_columns, *pcls.trial_columns, *(("sat_steps",) if disturbances.actuator else ()))
    series = tuple(dict.fromkeys((*SERIES_SIGNALS, *extra)))
    return validate(
        "requirements", s["requirements"], T=s["time"]["T"], dt=s["time"]["dt"], trace=trace, series=series
    )


# --- per trial: a trace requirement's robustness, as the trial ends ------------------------------


class TraceMonitor:
    """Each trace requirement's robustness on a trial (the trial's columns :func:`columns`).

    ``labels``/``telemetry_labels``: the trace's and telemetry's columns; ``dt`` (s) and ``n``
    samples per trial."""

    def __init__(self, reqs: tuple[Requirement, ...], labels, telemetry_labels, dt: float, n: int):
        self.reqs = tuple(r for r in reqs if r.over == "trace")
        self.labels, self.tel, self.dt, self.n = tuple(labels), tuple(telemetry_labels), dt, n
        self.columns = columns(self.reqs)

    def __call__(self, trace: np.ndarray, telem: np.ndarray, truth: np.ndarray | None) -> dict:
        """The trial's columns from its trace (done, L), telemetry (done, M) and, where a sensor
        model showed the controller another state, the true state (done, 3)."""
        if not self.reqs:
            return {}
        sig = self._signals(trace, telem, truth)
        out = {}
        for r in self.reqs:
            rob, at = _held(r, sig, self.n, self.dt)
            out[r.column], out[r.column + "_t"] = rob, at
        return out

    def _signals(self, trace, telem, truth) -> dict[str, np.ndarray]:
        col = self.labels.index
        x = trace[:, [col("x1"), col("x2"), col("x3")]] if truth is None else truth
        yr = trace[:, col("yr")]
        sig = {
            "gamma": x[:, 0],
            "alpha": x[:, 1],
            "q": x[:, 2],
            "yr": yr,
            "u": trace[:, col("u")],
            "z1": trace[:, col("z1")] if truth is None else x[:, 0] - yr,
        }
        if "VT" in self.tel:
            sig["V_T"] = telem[:, self.tel.index("VT")]
        return sig


def _held(r: Requirement, sig: dict, n: int, dt: float) -> tuple[float, float]:
    """(robustness, time of the deciding sample) of trace requirement ``r``: the samples flown up
    to the last one whose signals are finite, held there to ``n`` samples (module docstring)."""
    names = [s for s in r.formula.signals if s != "t"]
    cols = [np.asarray(sig[s], dtype=float) for s in names]
    done = len(cols[0]) if cols else n
    finite = np.all(np.isfinite(np.vstack(cols)), axis=0) if cols else np.ones(done, bool)
    good = int(np.argmin(finite)) if not finite.all() else done
    if good == 0:
        return math.nan, math.nan
    idx = np.minimum(np.arange(n), good - 1)
    use = {s: c[idx] for s, c in zip(names, cols)}
    use["t"] = np.arange(n) * dt
    rob, k = r.formula.robustness(use, int(round(r.at / dt)))
    return rob, k * dt


# --- per campaign ----------------------------------------------------------------------------


def evaluate(reqs: tuple[Requirement, ...], rows: list[dict], planned: int) -> Verdict:
    """The requirements' :class:`Verdict` on a campaign of ``planned`` trials from its rows
    (trials.csv's, with the trace requirements' columns)."""
    out = []
    for r in reqs:
        if not rows:
            out.append(Outcome(r.name, math.nan, None))
        elif r.over == "trace":
            out.append(_trace_outcome(r, rows, planned))
        else:
            out.append(_series_outcome(r, rows, planned))
    return Verdict(out)


def _hold(rows: list[dict], k: int) -> dict:
    """Trial k's row; a trial after the campaign stopped repeats the last one flown."""
    return rows[min(k, len(rows)) - 1]


def _trace_outcome(r: Requirement, rows: list[dict], planned: int) -> Outcome:
    vals = [(float(_hold(rows, k).get(r.column, math.nan)), k) for k in r.selected(planned)]
    vals = [(v, k) for v, k in vals if not math.isnan(v)]
    if not vals:
        return Outcome(r.name, math.nan, None)
    v, k = min(vals)
    return Outcome(r.name, v / r.scale, k, float(_hold(rows, k)[r.column + "_t"]))


def _series_outcome(r: Requirement, rows: list[dict], planned: int) -> Outcome:
    K = max(planned, len(rows))
    held = [_hold(rows, k) for k in range(1, K + 1)]
    sig = {}
    for s in r.formula.signals:
        if s == "trial":
            sig[s] = np.arange(1, K + 1, dtype=float)
            continue
        if s not in rows[0]:
            raise AILCError(f"requirement {r.name}: this campaign has no series {s!r}")
        a = np.array([float(h[s]) for h in held])
        if s in r.normalise:
            a = a / a[0] if a[0] != 0 and math.isfinite(a[0]) else np.full(K, math.nan)
        sig[s] = a
    if not sig:
        sig["trial"] = np.arange(1, K + 1, dtype=float)
    at = K - 1 if r.at == LAST else int(r.at) - 1
    if at >= K:
        return Outcome(r.name, math.nan, None)
    rob, k = r.formula.robustness(sig, at)
    return Outcome(r.name, rob / r.scale if not math.isnan(rob) else math.nan, k + 1)
