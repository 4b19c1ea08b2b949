"""The vocabulary of judgement: :class:`Finding`, the verdict words, the one table of
thresholds, :class:`LearningBar`, :class:`Diagnosis` and the helpers every check reads trial
rows with. The checks themselves and :func:`ailc.verdicts.diagnose` sit above the scenario and
the results; this module sits below everything that judges (the controllers' and plants' own
findings, the verdict engine, the reports) and imports nothing of the project.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

__all__ = ["Finding", "VERDICTS", "yes_no", "LearningBar", "Diagnosis", "THRESHOLDS", "complete_rows",
           "first_diverged", "tail", "growth"]

#: every threshold a verdict uses, in one place
THRESHOLDS = {
    "learns": 0.2,                 # last max|z1| <= 20% of trial 1's: the controller learns
    "error_to_zero": 0.05,         # <= 5%: the tracking error tends to zero (the paper's claim)
    "partly": 0.5,                 # <= 50%: learns (or tends to zero) only partly
    "u_window": 100,               # trials in the window over which max|u| must not grow (at most)
    "u_growth": 1.01,              # max|u| end/start of that window
    "tail_fraction": 0.2,          # "the last 20% of the trials"
    "estimates_growth": 1.05,      # norm of all estimates, end/start of the tail
    "physical_elevator_rad": 0.6,  # a generous physical bound on a pitch-control deflection
    "estimate_factor": 10.0,       # an estimate of 1/a within this factor of it is "near"
    "floor_settled": 0.1,          # rms z1 changed by at most 10% over the last 20% of the trials
    "twin_good": 0.10,             # open-loop rms gamma error / signal <= 10%: a good stand-in
    "twin_poor": 0.30,             # > 30%: not a stand-in
}
#: the verdict words, in every finding, report and summary
VERDICTS = ("yes", "partly", "no", "n/a")


@dataclass(frozen=True)
class Finding:
    """One verdict: ``key`` names the check, ``verdict`` is yes / partly / no / n/a, ``text``
    says it in plain words, ``numbers`` holds what it rests on (JSON-able)."""

    key: str
    verdict: str
    text: str
    numbers: dict = field(default_factory=dict)

    def __post_init__(self):
        if self.verdict not in VERDICTS:
            raise ValueError(f"verdict must be one of {VERDICTS}, got {self.verdict!r}")

    @property
    def ok(self) -> bool:
        return self.verdict == "yes"

    def to_json(self) -> dict:
        return {"key": self.key, "ok": self.ok, "verdict": self.verdict, "text": self.text,
                "numbers": self.numbers}


def yes_no(ok: bool) -> str:
    """The verdict word of a check that either holds or does not."""
    return "yes" if ok else "no"


@dataclass(frozen=True)
class LearningBar:
    """What a campaign on a plant must reach to count as learning; None: not asked."""

    text: str
    z1_ratio: float                 # last max|z1| / trial 1's <=
    rms_ratio: float | None = None  # last rms z1 / trial 1's <=
    u_growth: float | None = None   # max|u| end/start of the u window <=
    max_abs_dV: float | None = None  # |V_T - V_T trim| in every trial <= (m/s)
    min_trials: int | None = None   # at least this many trials
    all_planned: bool = False       # every planned trial run

    def met(self, numbers: dict, trials_run: int, trials_planned: int) -> bool:
        def within(key, limit):
            return limit is None or numbers.get(key, math.inf) <= limit
        return bool(within("z1_ratio", self.z1_ratio) and within("rms_ratio", self.rms_ratio)
                    and within("u_growth", self.u_growth) and within("max_abs_dV", self.max_abs_dV)
                    and numbers.get("diverged_trial") is None
                    and (self.min_trials is None or trials_run >= self.min_trials)
                    and (not self.all_planned or trials_run == trials_planned))


@dataclass
class Diagnosis:
    """All findings on a campaign, every number they rest on, and the learning bar."""

    findings: list[Finding]
    numbers: dict
    bar_met: bool
    bar: str
    headline: str = ""

    def __getitem__(self, key: str) -> Finding:
        for f in self.findings:
            if f.key == key:
                return f
        raise KeyError(key)

    def to_json(self) -> dict:
        return {"findings": [f.to_json() for f in self.findings], "numbers": self.numbers,
                "bar_met": self.bar_met, "bar": self.bar, "headline": self.headline}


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
    return values[n - w:]


def growth(values: np.ndarray) -> float | None:
    """end/start of a series, None when undefined."""
    if len(values) < 2 or not values[0] > 0 or not np.all(np.isfinite(values)):
        return None
    return float(values[-1] / values[0])
