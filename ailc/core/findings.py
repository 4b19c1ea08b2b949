"""The vocabulary of judgement: :class:`Finding`, the verdict words, the one table of
thresholds, :class:`LearningBar`, :class:`Diagnosis` and the helpers every check reads trial
rows with. The checks themselves and :func:`ailc.judging.verdicts.diagnose` sit above the scenario and
the results; this module sits below everything that judges (the controllers' and plants' own
findings, the verdict engine, the reports) and imports nothing of the project.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

__all__ = [
    "Finding",
    "VERDICTS",
    "yes_no",
    "Rule",
    "RULES",
    "rule",
    "le",
    "LearningBar",
    "Diagnosis",
    "Experiment",
    "THRESHOLDS",
    "complete_rows",
    "first_diverged",
    "tail",
    "growth",
]

#: every threshold a verdict uses, in one place
THRESHOLDS = {
    "learns": 0.2,  # last max|z1| <= 20% of trial 1's: the controller learns
    "error_to_zero": 0.05,  # <= 5%: the tracking error tends to zero (the paper's claim)
    "partly": 0.5,  # <= 50%: learns (or tends to zero) only partly
    "u_window": 100,  # trials in the window over which max|u| must not grow (at most)
    "u_growth": 1.01,  # max|u| end/start of that window
    "tail_fraction": 0.2,  # "the last 20% of the trials"
    "estimates_growth": 1.05,  # norm of all estimates, end/start of the tail
    "physical_elevator_rad": 0.6,  # a generous physical bound on a pitch-control deflection
    "estimate_factor": 10.0,  # an estimate of 1/a within this factor of it is "near"
    "floor_settled": 0.1,  # rms z1 changed by at most 10% over the last 20% of the trials
    "twin_good": 0.10,  # open-loop rms gamma error / signal <= 10%: a good stand-in
    "twin_poor": 0.30,  # > 30%: not a stand-in
    "twin_ratio": 2.0,  # last-trial rms and max|z1|, aircraft / twin, within [1/2, 2]: alike
    "estimate_near": 0.5,  # an estimate of 1/a within 50% of it: an estimate
    "chatter_band": 0.1,  # u's power above this fraction of the sample rate is chatter
    "chatter_power": 0.25,  # more than 25% of u's power (about its mean) in that band: it chatters
    "chatter_size": 0.01,  # ... and the band's rms is at least 1% of the actuator's travel
    "saturated": 0.05,  # more than 5% of a trial's samples at the actuator's limit: saturates
}
#: the verdict words, in every finding, report and summary; "undetermined": the tool cannot tell
#: from what it has (a cause that no experiment, or more than one, confirmed)
VERDICTS = ("yes", "partly", "no", "n/a", "undetermined")


@dataclass(frozen=True)
class Finding:
    """One verdict: ``key`` names the check, ``verdict`` one of :data:`VERDICTS`, ``text`` says it
    in plain words, ``numbers`` holds what it rests on (JSON-able), ``rule`` how the verdict word
    follows from those numbers (its :class:`Rule`'s statement)."""

    key: str
    verdict: str
    text: str
    numbers: dict = field(default_factory=dict)
    rule: str = ""

    def __post_init__(self):
        if self.verdict not in VERDICTS:
            raise ValueError(f"verdict must be one of {VERDICTS}, got {self.verdict!r}")

    @property
    def ok(self) -> bool:
        return self.verdict == "yes"

    def to_json(self) -> dict:
        return {
            "key": self.key,
            "ok": self.ok,
            "verdict": self.verdict,
            "text": self.text,
            "numbers": self.numbers,
            "rule": self.rule,
        }

    @classmethod
    def from_json(cls, d: dict) -> "Finding":
        """The finding :meth:`to_json` wrote (a summary.json's)."""
        return cls(d["key"], d["verdict"], d["text"], dict(d.get("numbers") or {}), d.get("rule", ""))


@dataclass(frozen=True)
class Rule:
    """How a finding's verdict word follows from its numbers: ``verdict(numbers)`` (a pure function
    of the finding's own numbers, nothing else) and ``statement``, the rule in words. A check
    computes its numbers, then :meth:`judge` gives the finding, its words written for the verdict
    the rule gave; so the words and the verdict cannot disagree, and a finding read back from a
    summary can be judged again (:data:`RULES`)."""

    key: str
    statement: str
    verdict: Callable[[dict], str]

    def judge(self, numbers: dict, words: Callable[[str], str]) -> Finding:
        """The finding on ``numbers``: the rule's verdict, and ``words(verdict)`` as its text."""
        v = self.verdict(numbers)
        return Finding(self.key, v, words(v), numbers, self.statement)


#: every rule by its finding's key (each module that judges registers its own: :func:`rule`)
RULES: dict[str, Rule] = {}


def rule(key: str, statement: str):
    """Decorator: ``verdict(numbers) -> word`` is the rule of finding ``key``; returns the
    :class:`Rule` (registered in :data:`RULES`)."""

    def register(verdict: Callable[[dict], str]) -> Rule:
        r = Rule(key, statement, verdict)
        RULES[key] = r
        return r

    return register


def yes_no(ok: bool) -> str:
    """The verdict word of a check that either holds or does not."""
    return "yes" if ok else "no"


@dataclass(frozen=True)
class LearningBar:
    """What a campaign on a plant must reach to count as learning; None: not asked."""

    text: str
    z1_ratio: float  # last max|z1| / trial 1's <=
    rms_ratio: float | None = None  # last rms z1 / trial 1's <=
    u_growth: float | None = None  # max|u| end/start of the u window <=
    max_abs_dV: float | None = None  # |V_T - V_T trim| in every trial <= (m/s)
    min_trials: int | None = None  # at least this many trials
    all_planned: bool = False  # every planned trial run

    def unmet(self, numbers: dict, trials_run: int, trials_planned: int) -> list[str]:
        """The parts of the bar a campaign with these numbers misses, each with what it measured
        (empty: the bar is met). A number the campaign lacks misses its part."""
        out = []
        for key, limit, what in (
            ("z1_ratio", self.z1_ratio, "last max|z1| / trial 1's"),
            ("rms_ratio", self.rms_ratio, "last rms z1 / trial 1's"),
            ("u_growth", self.u_growth, "max|u| growth over the u window"),
            ("max_abs_dV", self.max_abs_dV, "largest |V_T - V_T trim| (m/s)"),
        ):
            value = numbers.get(key)
            if limit is not None and not (value is not None and value <= limit):
                out.append(f"{what} <= {limit:g} (got {'none' if value is None else f'{value:.3g}'})")
        if numbers.get("diverged_trial") is not None:
            out.append(f"nothing diverged (trial {numbers['diverged_trial']} did)")
        if self.min_trials is not None and trials_run < self.min_trials:
            out.append(f"at least {self.min_trials} trials ({trials_run} run)")
        if self.all_planned and trials_run != trials_planned:
            out.append(f"every planned trial run ({trials_run} of {trials_planned})")
        return out

    def met(self, numbers: dict, trials_run: int, trials_planned: int) -> bool:
        return not self.unmet(numbers, trials_run, trials_planned)


@dataclass
class Diagnosis:
    """All findings on a campaign, every number they rest on, the learning bar and the parts of it
    the campaign misses (``bar_unmet``, each with what it measured)."""

    findings: list[Finding]
    numbers: dict
    bar_met: bool
    bar: str
    headline: str = ""
    bar_unmet: list[str] = field(default_factory=list)

    def __getitem__(self, key: str) -> Finding:
        for f in self.findings:
            if f.key == key:
                return f
        raise KeyError(key)

    def to_json(self) -> dict:
        return {
            "findings": [f.to_json() for f in self.findings],
            "numbers": self.numbers,
            "bar_met": self.bar_met,
            "bar": self.bar,
            "bar_unmet": self.bar_unmet,
            "headline": self.headline,
        }

    @classmethod
    def from_json(cls, d: dict) -> "Diagnosis":
        """The diagnosis :meth:`to_json` wrote (a summary.json's ``diagnosis``)."""
        return cls(
            [Finding.from_json(f) for f in d["findings"]],
            dict(d.get("numbers") or {}),
            bool(d["bar_met"]),
            d.get("bar", ""),
            d.get("headline", ""),
            list(d.get("bar_unmet") or []),
        )

    def bar_words(self) -> str:
        """ "met", or "not met" with the parts it misses, each with what it measured."""
        if self.bar_met:
            return "met"
        return "not met (" + "; ".join(self.bar_unmet) + ")" if self.bar_unmet else "not met"


@dataclass(frozen=True)
class Experiment:
    """One suspected cause of a failing trial removed, for a re-flight (:mod:`ailc.explain`): its
    name, what it removes, the scenario's dotted keys to set and to drop, or the reduced twin in
    place of the plant (``clipped``: within its elevator limits); ``why_not`` says why it cannot
    be flown (then it is listed, not flown)."""

    name: str
    removes: str
    overrides: dict = field(default_factory=dict)
    drop: tuple[str, ...] = ()
    twin: bool = False
    why_not: str = ""
    #: the twin within the aircraft's elevator limits (u clipped to its range from trim)
    clipped: bool = False
    #: a broad change (it lowers the demand, or swaps a whole part of the loop), not one cause:
    #: counted only when no narrow removal saves the trial (:data:`ailc.commands.explain.reflights.CAUSE`)
    broad: bool = False
    #: flown from trial 1 to trial k with the change (a learned state does not carry over to it)
    from_start: bool = False


def le(a, b: float) -> bool:
    """``a <= b`` for a number ``a``; False when ``a`` is None or NaN (a summary read back from JSON
    holds None where the campaign had NaN), so that a rule reads its numbers alike either way."""
    return a is not None and a <= b


def complete_rows(rows: list[dict]) -> list[dict]:
    """The trials that ran to the end (not diverged)."""
    return [r for r in rows if not r["diverged"]]


def first_diverged(rows: list[dict]) -> dict | None:
    """The row of the trial that diverged (a campaign stops there), or None."""
    return next((r for r in rows if r["diverged"]), None)


def tail(values: np.ndarray) -> np.ndarray:
    """The last :data:`THRESHOLDS` ``tail_fraction`` of ``values`` (at least 2 entries if there are)."""
    n = len(values)
    w = min(n, max(2, math.ceil(THRESHOLDS["tail_fraction"] * n)))
    return values[n - w :]


def growth(values: np.ndarray) -> float | None:
    """end/start of a series, None when undefined."""
    if len(values) < 2 or not values[0] > 0 or not np.all(np.isfinite(values)):
        return None
    return float(values[-1] / values[0])
