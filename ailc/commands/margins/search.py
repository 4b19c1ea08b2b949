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
(:mod:`ailc.plants.disturbances`) with its delay added to and its gain multiplied by these.

A trial can pass while its loop is unstable (it grows, but not past the bounds within T), so
each stated margin is checked at its ``pass_at`` (:class:`Check`): for a linear law
(:meth:`ailc.controllers.base.Controller.linear_feedback`) on the plant's linearised closed loop
(the spectral radius of the sampled loop with the delay, lag and gain, :func:`linear_radius`;
< 1 stable), and where that loop is unstable the margin is the loop's own (bisected on the
radius); for any other law by a flight :data:`LONGER` times as long (the perturbed trial
flown LONGER x T must stay within the bounds and ``error_ratio`` x the nominal trial flown as
long; when that nominal flight fails itself, the check cannot tell).

Each search is one job on the one runner (:mod:`ailc.batch.runner`): plain data in, a dict out.
Units: samples and s for delays, a factor and dB for gains, rad for z1.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import overload

import numpy as np

from ailc.controllers.base import LinearFeedback
from ailc.controllers.linear_design import linear_radius, state_space
from ailc.core.errors import AILCError
from ailc.core.progress import phase
from ailc.core.registry import controller_class
from ailc.flying.assembly import build_controller, build_plant
from ailc.flying.campaign import run_campaign
from ailc.flying.results import CampaignResult
from ailc.flying.store import Resumed
from ailc.plants.disturbed import wrap
from ailc.scenario.file import Scenario, parse_scenario

__all__ = [
    "NoMargins",
    "MarginSettings",
    "Check",
    "LONGER",
    "linear_radius",
    "check_job",
    "Bracket",
    "TrialMargins",
    "ControllerMargins",
    "default_trials",
    "nominal_states",
    "fly_perturbed",
    "search_job",
    "run_margins",
    "to_db",
    "fastest_mode_s",
]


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
        return (
            f"a trial fails when it diverges or its max|z1| exceeds {self.error_ratio:g} x the nominal "
            f"trial's; delays searched up to {self.max_delay_s:g} s, gains within "
            f"[1/{self.max_gain:g}, {self.max_gain:g}] to {100 * self.gain_tol:g}%"
        )


#: the longer flight's length, in trials (the check of a nonlinear law's stated margin)
LONGER = 3


@dataclass(frozen=True)
class Check:
    """Whether the loop at a stated margin (a bracket's ``pass_at``) is stable, and how that was
    checked (``method``): True, False, None (cannot tell), in words (``detail``); ``margin``: the
    margin the check finds inside the stated one (the linearised loop's; None: none found)."""

    method: str
    stable: bool | None
    detail: str
    margin: float | None = None


@dataclass(frozen=True)
class Bracket:
    """One search: the largest value flown that passes and the smallest that fails (None: no
    failure within the search range), how many trials it flew, and why the failing one failed."""

    kind: str  # "delay" (samples), "gain_up", "gain_down" (factors)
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
    #: the check of each stated margin, by the bracket's kind
    checks: dict[str, Check] = field(default_factory=dict)

    def margin(self, kind: str) -> float | None:
        """The margin of ``kind`` as stated: the bracket's ``fail_at``, or, where its check found the
        loop unstable at ``pass_at``, the check's margin (else ``pass_at``: it is no larger)."""
        b, c = getattr(self, kind), self.checks.get(kind)
        if c is None or c.stable is not False:
            return b.fail_at
        return c.margin if c.margin is not None else b.pass_at

    def delay_margin_s(self, dt: float) -> float | None:
        """The smallest added delay at which the trial fails, s (None: none found)."""
        d = self.margin("delay")
        return None if d is None else d * dt


@dataclass
class ControllerMargins:
    """Margins of a scenario's campaign (one controller's) at its selected trials: the plant's
    label, the sample period ``dt`` (s), the search's settings, each trial's margins, the time
    constant of the plant's fastest mode (s; None without a model) and the nominal campaign's rows."""

    scenario_name: str
    controller_kind: str
    plant_label: str
    dt: float
    settings: MarginSettings
    trials: list[TrialMargins]
    fastest_mode_s: float | None
    nominal_rows: list[dict] = field(default_factory=list)

    def to_json(self) -> dict:
        return {
            "scenario": self.scenario_name,
            "controller": self.controller_kind,
            "plant": self.plant_label,
            "dt": self.dt,
            "settings": asdict(self.settings),
            "fastest_mode_s": self.fastest_mode_s,
            "trials": [
                {
                    **asdict(t),
                    "delay_margin_s": t.delay_margin_s(self.dt),
                    "gain_up_db": to_db(t.margin("gain_up")),
                    "gain_down_db": to_db(t.margin("gain_down")),
                }
                for t in self.trials
            ],
        }


@overload
def to_db(g: float) -> float: ...
@overload
def to_db(g: None) -> None: ...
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
    return scenario.with_overrides(
        {"disturbances.actuator": {"delay_samples": d0 + int(delay), "gain": g0 * float(gain), "lag_s": lag}}
    )


def fly_perturbed(scenario: Scenario, inner, k: int, state: np.ndarray, delay: int, gain: float) -> dict:
    """Trial k from learned ``state`` with ``delay`` samples added and ``gain`` on the applied u,
    on the undisturbed plant ``inner`` (reused); returns its row."""
    s = _perturbed(scenario, delay, gain).with_overrides({"trials": k})
    plant = wrap(inner, s.disturbances, s.n_samples)
    return run_campaign(s, plant=plant, start=Resumed(k_done=k - 1, state=state.copy())).rows[-1]


def search_job(
    raw: dict,
    source: str,
    base_dir: str | None,
    k: int,
    state: np.ndarray,
    kind: str,
    nominal_max_z1: float,
    settings: MarginSettings,
) -> Bracket:
    """One margin search (``kind`` delay, gain_up or gain_down) of trial k: a job."""
    scenario = parse_scenario(raw, source, Path(base_dir) if base_dir else None)
    scenario.source = source
    inner = build_plant(scenario, None, disturbed=False)
    limit = settings.error_ratio * nominal_max_z1
    flown = []

    def fails(v) -> tuple[bool, str]:
        row = fly_perturbed(
            scenario, inner, k, state, v if kind == "delay" else 0, 1.0 if kind == "delay" else v
        )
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
        return _search_log(
            fails, settings.max_gain if up else 1.0 / settings.max_gain, settings.gain_tol, kind, flown
        )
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
    if hi is None and lo != g_end:  # the doubling stepped over the end: try the end itself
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


# --- the checks of the stated margins -------------------------------------------------------


def _linear_checks(
    scenario: Scenario, model, fb: LinearFeedback, t: "TrialMargins", settings: MarginSettings
) -> dict[str, Check]:
    """Each stated margin of ``t`` on the linearised closed loop (module docstring)."""
    a = scenario.disturbances.actuator
    d0, g0, lag = (a.delay_samples, a.gain, a.lag_pole(scenario.dt)) if a else (0, 1.0, 0.0)

    def rho(delay: int, gain: float) -> float:
        return linear_radius(model, fb, scenario.dt, d0 + delay, g0 * gain, lag)

    method = "linearised closed loop"
    nominal = rho(0, 1.0)
    if nominal >= 1.0:
        why = (
            f"the linearised nominal loop is itself unstable (spectral radius {nominal:.4g}): the "
            "linearisation cannot check the margins"
        )
        return {k: Check(method, None, why) for k in ("delay", "gain_up", "gain_down")}
    out = {}
    for kind in ("delay", "gain_up", "gain_down"):
        b = getattr(t, kind)
        at = rho(int(b.pass_at), 1.0) if kind == "delay" else rho(0, b.pass_at)
        if at < 1.0:
            out[kind] = Check(method, True, f"stable at the stated margin (spectral radius {at:.4g})")
            continue
        margin = (
            _search_int(lambda d: (rho(d, 1.0) >= 1.0, ""), int(b.pass_at), []).fail_at
            if kind == "delay"
            else _search_log(lambda g: (rho(0, g) >= 1.0, ""), b.pass_at, settings.gain_tol, kind, []).fail_at
        )
        out[kind] = Check(
            method,
            False,
            f"unstable at the stated margin's passing value {b.pass_at:.4g} "
            f"(spectral radius {at:.4g}): the loop grows, but not past the bounds within the "
            "trial",
            margin,
        )
    return out


def check_job(
    raw: dict,
    source: str,
    base_dir: str | None,
    k: int,
    state: np.ndarray,
    brackets: dict[str, Bracket],
    settings: MarginSettings,
) -> dict[str, Check]:
    """The longer flight's check of trial k's stated margins (module docstring): a job."""
    scenario = parse_scenario(raw, source, Path(base_dir) if base_dir else None)
    scenario.source = source
    T = scenario.T
    section = controller_class(scenario.controller_type).longer_trial(dict(raw["controller"]), T)
    long = scenario.with_overrides({"time.T": LONGER * T, "controller": section})
    method = f"flight {LONGER} x T long"
    inner = build_plant(long, None, disturbed=False)
    try:
        nominal = fly_perturbed(long, inner, k, state, 0, 1.0)
        if nominal["diverged"]:
            why = (
                f"the nominal trial flown {LONGER} x T fails itself ({nominal['reason']}): the longer "
                "flight cannot tell"
            )
            return {kind: Check(method, None, why) for kind in brackets}
        limit = settings.error_ratio * nominal["max_abs_z1"]
        out = {}
        for kind, b in brackets.items():
            row = fly_perturbed(
                long,
                inner,
                k,
                state,
                int(b.pass_at) if kind == "delay" else 0,
                1.0 if kind == "delay" else b.pass_at,
            )
            if row["diverged"] or not row["max_abs_z1"] <= limit:
                why = (
                    row["reason"]
                    or f"max|z1| {row['max_abs_z1']:.4g} rad > {settings.error_ratio:g} x nominal"
                )
                out[kind] = Check(
                    method,
                    False,
                    f"fails at the stated margin's passing value "
                    f"{b.pass_at:.4g} "
                    f"({why}): the margin is no larger than that",
                )
            else:
                out[kind] = Check(
                    method,
                    True,
                    f"stays within the bounds and {settings.error_ratio:g} x the "
                    f"nominal's max|z1| at the stated margin",
                )
        return out
    finally:
        inner.close()


def run_margins(
    scenario: Scenario, trials: list[int], runner, settings: MarginSettings = MarginSettings(), progress=None
) -> ControllerMargins:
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
        raise NoMargins(
            f"{scenario.source}: the nominal campaign ({scenario.controller_type}) diverged in "
            f"trial {rows[-1]['trial'] if rows else 1}, before the first selected trial "
            f"({rows[-1]['reason'] if rows else 'no trial flown'}): it has no margins"
        )
    base_dir = str(scenario.base_dir) if scenario.base_dir else None
    jobs = {}
    for k in done:
        for kind in ("delay", "gain_up", "gain_down"):
            job = runner.submit(
                search_job,
                scenario.raw,
                scenario.source or "<scenario>",
                base_dir,
                k,
                states[k],
                kind,
                float(flown[k]["max_abs_z1"]),
                settings,
            )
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
        out.append(
            TrialMargins(
                k,
                float(r["max_abs_z1"]),
                inv,
                found[(k, "delay")],
                found[(k, "gain_up")],
                found[(k, "gain_down")],
            )
        )
    _check(scenario, facts, out, states, runner, settings, progress)
    return ControllerMargins(
        scenario.name,
        scenario.controller_type,
        facts.label,
        scenario.dt,
        settings,
        out,
        fastest_mode_s(facts.model),
        rows,
    )


def _check(
    scenario: Scenario,
    facts,
    trials: list[TrialMargins],
    states: dict[int, np.ndarray],
    runner,
    settings: MarginSettings,
    progress=None,
) -> None:
    """Check every stated margin of ``trials`` (module docstring), filling their ``checks``."""
    fb = build_controller(scenario, facts).linear_feedback()
    if fb is not None and facts.model is not None:
        for t in trials:
            t.checks.update(_linear_checks(scenario, facts.model, fb, t, settings))
        return
    base_dir = str(scenario.base_dir) if scenario.base_dir else None
    jobs = {
        runner.submit(
            check_job,
            scenario.raw,
            scenario.source or "<scenario>",
            base_dir,
            t.trial,
            states[t.trial],
            {kind: getattr(t, kind) for kind in ("delay", "gain_up", "gain_down")},
            settings,
        ): t
        for t in trials
    }
    for i, f in enumerate(runner.as_completed(list(jobs)), 1):
        jobs[f].checks.update(f.result())
        if progress:
            progress(i, len(jobs))
