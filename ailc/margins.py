"""Stability margins of a learning loop, trial by trial, measured in simulation.

A learning law has no transfer function to read margins from, so they are measured, as the
practice for adaptive flight control does: for a selected trial k, start from the learned
state the nominal campaign had at the start of trial k and fly that one trial (the same
trial k: Delta_k and every estimate as the campaign had them) with

- an added actuator delay of d samples: the **time-delay margin** is the smallest d at which
  the trial fails, resolved to one sample period (found by doubling, then bisection);
- a gain g on the applied u: the **gain margins** are the factors g > 1 and g < 1 at which
  it fails, to a relative tolerance (doubling or halving, then bisection in log g).

A trial *fails* when it diverges (the scenario's divergence bounds, or the plant's envelope)
or when its max|z1| exceeds ``error_ratio`` times the nominal trial's. Both ends of every
bracket are flown (``pass_at``, ``fail_at``), so a reported margin is honest: the trial
fails there and passes just inside. The perturbation is the scenario's own actuator model
(:mod:`ailc.disturbances`) with its delay added to and its gain multiplied by these.

Each search is one job on the one runner (:mod:`ailc.runner`): plain data in, a dict out.
Units: samples and s for delays, a factor and dB for gains, rad for z1.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from .assembly import build_controller, build_plant
from .control.linear_design import state_space
from .campaign import run_campaign
from .errors import AILCError
from .plants.disturbed import wrap
from .progress import phase
from .results import CampaignResult
from .scenario import Scenario, parse_scenario
from .store import Resumed

__all__ = ["NoMargins", "MarginSettings", "Bracket", "TrialMargins", "MarginsResult", "default_trials",
           "nominal_states", "fly_perturbed", "search_job", "run_margins", "to_db", "fastest_mode_s"]


class NoMargins(AILCError):
    """The nominal campaign diverged before the first selected trial: nothing to measure."""


@dataclass(frozen=True)
class MarginSettings:
    """How margins are searched: a trial fails beyond ``error_ratio`` x the nominal max|z1|;
    delays up to ``max_delay_s`` (s); gains within [1/``max_gain``, ``max_gain``], to a
    relative tolerance ``gain_tol``."""

    error_ratio: float = 2.0
    max_delay_s: float = 1.0
    max_gain: float = 100.0
    gain_tol: float = 0.01

    def text(self) -> str:
        return (f"a trial fails when it diverges or its max|z1| exceeds {self.error_ratio:g} x the nominal "
                f"trial's; delays searched up to {self.max_delay_s:g} s, gains within "
                f"[1/{self.max_gain:g}, {self.max_gain:g}] to {100 * self.gain_tol:g}%")


@dataclass(frozen=True)
class Bracket:
    """One search: the largest value flown that passes and the smallest that fails (None: no
    failure within the search range), how many trials it flew, and why the failing one failed."""

    kind: str                      # "delay" (samples), "gain_up", "gain_down" (factors)
    pass_at: float
    fail_at: float | None
    evaluations: int
    why: str = ""


@dataclass
class TrialMargins:
    """The margins of trial k: its nominal max|z1| (rad), 1/Delta_k where the controller has
    it, and the three brackets."""

    trial: int
    nominal_max_abs_z1: float
    inv_delta: float | None
    delay: Bracket
    gain_up: Bracket
    gain_down: Bracket

    def delay_margin_s(self, dt: float) -> float | None:
        """The smallest added delay at which the trial fails, s (None: none found)."""
        return None if self.delay.fail_at is None else self.delay.fail_at * dt


@dataclass
class MarginsResult:
    """Margins of a scenario's campaign at its selected trials."""

    scenario_name: str
    controller_kind: str
    plant_label: str
    dt: float
    settings: MarginSettings
    trials: list[TrialMargins]
    fastest_mode_s: float | None
    nominal_rows: list[dict] = field(default_factory=list)

    def to_json(self) -> dict:
        return {"scenario": self.scenario_name, "controller": self.controller_kind, "plant": self.plant_label,
                "dt": self.dt, "settings": asdict(self.settings), "fastest_mode_s": self.fastest_mode_s,
                "trials": [{**asdict(t), "delay_margin_s": t.delay_margin_s(self.dt),
                            "gain_up_db": to_db(t.gain_up.fail_at),
                            "gain_down_db": to_db(t.gain_down.fail_at)}
                           for t in self.trials]}


def to_db(g: float | None) -> float | None:
    """20 log10 g (None stays None)."""
    return None if g is None else 20.0 * math.log10(g)


def fastest_mode_s(model) -> float | None:
    """The time constant (s) of the fastest mode of the model's linearisation (1/max|Re lambda|
    of the reduced model's A at gamma = 0); None without a model."""
    if model is None:
        return None
    re = np.abs(np.linalg.eigvals(state_space(model)[0]).real)
    re = re[re > 1e-12]
    return float(1.0 / re.max()) if len(re) else None


def default_trials(K: int) -> list[int]:
    """1 and a few trials spread up to K: 1, K/4, K/2, 3K/4, K (rounded, distinct)."""
    return sorted({1, *(max(1, round(K * f)) for f in (0.25, 0.5, 0.75, 1.0))})


def nominal_states(scenario: Scenario, trials: list[int]) -> tuple[CampaignResult, dict[int, np.ndarray]]:
    """Fly the nominal campaign up to max(trials); return its result (rows, and the plant's
    facts with its linearised model) and the learned state at the start of each selected
    trial (trial 1: the initial estimates)."""
    s = scenario.with_overrides({"trials": max(trials)})
    wanted = set(trials)
    plant = build_plant(s, None)
    try:
        states = {1: build_controller(s, plant.facts()).state()} if 1 in wanted else {}

        def record(k: int, row: dict, state: np.ndarray) -> None:
            if k + 1 in wanted:
                states[k + 1] = state.copy()
        result = run_campaign(s, plant=plant, on_trial=record)
    finally:
        plant.close()
    return result, states


def _perturbed(scenario: Scenario, delay: int, gain: float) -> Scenario:
    a = scenario.disturbances.actuator
    d0, g0, lag = (a.delay_samples, a.gain, a.lag_s) if a else (0, 1.0, 0.0)
    return scenario.with_overrides({"disturbances.actuator": {"delay_samples": d0 + int(delay),
                                                              "gain": g0 * float(gain), "lag_s": lag}})


def fly_perturbed(scenario: Scenario, inner, k: int, state: np.ndarray, delay: int, gain: float
                  ) -> dict:
    """Trial k from learned ``state`` with ``delay`` samples added and ``gain`` on the applied u,
    on the undisturbed plant ``inner`` (reused); returns its row."""
    s = _perturbed(scenario, delay, gain).with_overrides({"trials": k})
    plant = wrap(inner, s.disturbances, s.n_samples)
    return run_campaign(s, plant=plant, start=Resumed(k_done=k - 1, state=state.copy())).rows[-1]


def search_job(raw: dict, source: str, base_dir: str | None, k: int, state: np.ndarray, kind: str,
               nominal_max_z1: float, settings: MarginSettings) -> Bracket:
    """One margin search (``kind`` delay, gain_up or gain_down) of trial k: a job."""
    scenario = parse_scenario(raw, source, Path(base_dir) if base_dir else None)
    scenario.source = source
    inner = build_plant(scenario, None, disturbed=False)
    limit = settings.error_ratio * nominal_max_z1
    flown = []

    def fails(v) -> tuple[bool, str]:
        row = fly_perturbed(scenario, inner, k, state, v if kind == "delay" else 0,
                            1.0 if kind == "delay" else v)
        flown.append(v)
        if row["diverged"]:
            return True, row["reason"]
        if not row["max_abs_z1"] <= limit:
            return True, f"max|z1| {row['max_abs_z1']:.4g} rad > {settings.error_ratio:g} x nominal"
        return False, ""

    try:
        if kind == "delay":
            return _search_int(fails, int(round(settings.max_delay_s / scenario.dt)), flown)
        up = kind == "gain_up"
        return _search_log(fails, settings.max_gain if up else 1.0 / settings.max_gain, settings.gain_tol,
                           kind, flown)
    finally:
        inner.close()


def _search_int(fails, d_max: int, flown: list) -> Bracket:
    lo, hi, why, d = 0, None, "", 1
    while d <= d_max:
        bad, why_d = fails(d)
        if bad:
            hi, why = d, why_d
            break
        lo, d = d, 2 * d
    if hi is None and lo < d_max:
        bad, why_d = fails(d_max)
        if not bad:
            return Bracket("delay", float(d_max), None, len(flown))
        hi, why = d_max, why_d
    if hi is None:
        return Bracket("delay", float(lo), None, len(flown))
    while hi - lo > 1:
        mid = (lo + hi) // 2
        bad, why_m = fails(mid)
        if bad:
            hi, why = mid, why_m
        else:
            lo = mid
    return Bracket("delay", float(lo), float(hi), len(flown), why)


def _search_log(fails, g_end: float, tol: float, kind: str, flown: list) -> Bracket:
    step = 2.0 if g_end > 1.0 else 0.5
    lo, hi, why, g = 1.0, None, "", step
    while (g <= g_end) if step > 1 else (g >= g_end):
        bad, why_g = fails(g)
        if bad:
            hi, why = g, why_g
            break
        lo, g = g, g * step
    if hi is None and lo != g_end:          # the doubling stepped over the end: try the end itself
        bad, why_g = fails(g_end)
        if not bad:
            return Bracket(kind, g_end, None, len(flown))
        hi, why = g_end, why_g
    if hi is None:
        return Bracket(kind, lo, None, len(flown))
    while abs(math.log(hi / lo)) > math.log1p(tol):
        mid = math.sqrt(lo * hi)
        bad, why_m = fails(mid)
        if bad:
            hi, why = mid, why_m
        else:
            lo = mid
    return Bracket(kind, lo, hi, len(flown), why)


def run_margins(scenario: Scenario, trials: list[int], runner, settings: MarginSettings = MarginSettings(),
                progress=None) -> MarginsResult:
    """Margins of ``scenario`` at ``trials``: the nominal campaign here, then the 3 searches of
    every trial as jobs on ``runner``."""
    bad = [k for k in trials if not 1 <= k <= scenario.trials]
    if bad:
        raise AILCError(f"--trials: {bad} outside the scenario's trials 1..{scenario.trials}")
    phase(f"flying the nominal campaign ({scenario.controller_type}) to trial {max(trials)}, then searching")
    nominal, states = nominal_states(scenario, trials)
    rows, facts = nominal.rows, nominal.facts
    flown = {r["trial"]: r for r in rows}
    done = [k for k in trials if k in flown and not flown[k]["diverged"] and k in states]
    if not done:
        raise NoMargins(f"{scenario.source}: the nominal campaign ({scenario.controller_type}) diverged in "
                        f"trial {rows[-1]['trial'] if rows else 1}, before the first selected trial "
                        f"({rows[-1]['reason'] if rows else 'no trial flown'}): it has no margins")
    base_dir = str(scenario.base_dir) if scenario.base_dir else None
    jobs = {}
    for k in done:
        for kind in ("delay", "gain_up", "gain_down"):
            job = runner.submit(search_job, scenario.raw, scenario.source or "<scenario>", base_dir, k,
                                states[k], kind, float(flown[k]["max_abs_z1"]), settings)
            jobs[job] = (k, kind)
    found: dict[tuple[int, str], Bracket] = {}
    for f in runner.as_completed(list(jobs)):
        found[jobs[f]] = f.result()
        if progress:
            progress(len(found), len(jobs))
    out = []
    for k in done:
        r = flown[k]
        inv = 1.0 / r["delta_k"] if "delta_k" in r and r["delta_k"] else None
        out.append(TrialMargins(k, float(r["max_abs_z1"]), inv, found[(k, "delay")], found[(k, "gain_up")],
                                found[(k, "gain_down")]))
    return MarginsResult(scenario.name, scenario.controller_type, facts.label, scenario.dt, settings, out,
                         fastest_mode_s(facts.model), rows)
